# Slab under uniaxial compression: paper section 4.1, Fig. 4(b), 6. The left side is fixed and the right
# side is moved by d = -0.1 mm along x (the paper's "given fixed displacement"). Paper: the
# contours match FEM (ANSYS) and the vertical displacement is within 1 % of it. perifrac's
# reference: its own P2 FEM (perifrac.reference.fem.slab), `perifrac verify slab_compression`.
name: slab_compression
dimension: plane_stress          # paper: 2D, plane stress
geometry:
  size: [0.2, 0.1]               # paper Fig. 4: 200 mm x 100 mm
  thickness: 1.0                 # paper section 4: thickness 1 m
  # Choice left open by the paper: how the ends are held. A fictitious layer of width
  # ceil(m) dx outside each end: the left one fixed, the right one moved along x and free
  # along y, so the slab's free length stays 200 mm (the FEM reference holds its ends the
  # same way: x = 0 clamped, x = L moved along x, free along y).
  fictitious_layers: [left, right]
discretization:
  dx: 0.001                      # paper section 4: dx = 1 mm
  horizon_factor: 3              # not stated in the paper; perifrac's default m = 3
material:
  youngs_modulus: 22.0e9         # paper section 4: E = 22 GPa
  density: 2400.0                # paper section 4: rho = 2400 kg/m^3
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21) on the current configuration
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6        # paper section 4: ft = 1.6 MPa
  critical_stretch:
    # Choice left open: s0. The slab is an elastic example. The mean strain d / L = 5e-4 is
    # past the strength stretch ft / E = 7.3e-5, so that source would crack it; the paper's
    # fracture-energy s0 (Eq. 13, 1.77e-3 at dx = 1 mm) keeps every bond intact.
    source: paper
sets:
  clamp: {fictitious: left}
  pull: {fictitious: right}
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: displacement, set: pull, ux: -1.0e-4}     # d = -0.1 mm, free along y
probes:
  - {name: corner, point: [0.2, 0.1]}      # top right corner: the largest |uy|
solver:
  type: static                   # implicit; the paper's damped solver reaches the same state
  beta: 5.0e-7                   # paper section 4: beta = 5e-7 (Eq. 19)
  increments: 1
output:
  vtk_frames: 2
