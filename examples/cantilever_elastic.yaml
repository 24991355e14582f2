# Cantilever beam under a 1 kN tip load: paper section 4.1, Fig. 7 and 8.
# Reference: Timoshenko, paper Eq. (26): uy(L) = 2.364e-5 m; the paper's PD gives 2.376e-5 m
# at dx = 1 mm. This file runs at dx = 10 mm so that `make run` takes seconds; the paper's
# resolution is `--set discretization.dx=0.001`.
name: cantilever_elastic
dimension: plane_stress          # paper: 2D, plane stress
geometry:
  size: [1.0, 0.2]               # L = 1.0 m, H = 0.2 m (paper Fig. 7)
  thickness: 1.0                 # paper section 4: thickness 1 m
  # Choice left open by the paper: the clamp. We add a fictitious layer of width ceil(m) dx
  # outside the left end and fix it (set `clamp`), so the free length stays L = 1.0 m.
  fictitious_layers: [left]
discretization:
  dx: 0.01                       # paper: 1 mm; coarse here for a quick run
  horizon_factor: 3              # not stated in the paper; perifrac's default m = 3
material:
  youngs_modulus: 22.0e9         # paper section 4: E = 22 GPa
  density: 2400.0                # paper section 4: rho = 2400 kg/m^3
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21) on the current configuration
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6        # paper section 4: ft = 1.6 MPa
  critical_stretch:
    source: strength             # the beam's failure is strength-governed (Eq. 27): s0 = ft/E
sets:
  clamp: {fictitious: left}
  tip_layer: {boundary: right}   # "the far right layer of particles" (paper section 4.1)
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: force, set: tip_layer, total: [0.0, -1000.0]}   # F = 1 kN downward
probes:
  - {name: tip, point: [1.0, 0.1]}   # mid-point of the free end
compare:
  - {probe: tip, component: uy, closed_form: timoshenko_cantilever}
solver:
  type: damped
  damping: 1.0e6                 # paper section 4: C = 1e6 kg/(m^3 s)
  beta: 5.0e-7                   # paper section 4: beta = 5e-7
  increments: 1                  # one step 0 -> 1 kN; Eq. (17) is checked
  # dt: paper 1e-8 s at dx = 1 mm; left out here: 0.8 x the stable step (Silling-Askari)
output:
  vtk_frames: 2
