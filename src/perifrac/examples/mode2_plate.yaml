# Mode II crack in a plate: paper section 4.2, Fig. 12(b) and 14. The mode I plate (400 x 400 mm,
# 200 mm notch from the middle of the left edge) under shear. Shear in 0.1 MPa steps, 0.01 MPa
# after the first damage. Paper: damage at 1.8 MPa, the crack runs at 1.88 MPa at -70.2 deg.
# Maximum circumferential stress, Eq. (31): K_I sin(phi) + K_II (3 cos(phi) - 1) = 0, which
# gives -70.5 deg for pure mode II (K_I = 0, K_II > 0).
name: mode2_plate
dimension: plane_stress          # paper: 2D, plane stress
geometry:
  size: [0.4, 0.4]               # paper Fig. 12: 400 mm x 400 mm
  thickness: 1.0                 # paper section 4: thickness 1 m
  cracks:
    - points: [[0.0, 0.2], [0.2, 0.2]]   # paper Fig. 12: a = 200 mm from the left edge's middle
discretization:
  dx: 0.001                      # paper section 4: dx = 1 mm (160k particles)
  horizon_factor: 3              # not stated in the paper; perifrac's default m = 3
material:
  youngs_modulus: 22.0e9         # paper section 4: E = 22 GPa
  density: 2400.0                # paper section 4: rho = 2400 kg/m^3
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21) on the current configuration
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6        # paper section 4: ft = 1.6 MPa
  critical_stretch:
    # Choice left open: s0. As for the mode I plate, fracture-governed, so s0
    # comes from G0 by the paper's Eq. (13): 1.77e-3 at dx = 1 mm.
    source: paper
boundary_conditions:
  # Choice left open by the paper: how the plate is held. Shear on the top and bottom layers
  # alone is not in moment equilibrium, so the plate is loaded in pure shear on all four
  # sides (self-equilibrated; the static solver pins the rigid-body modes, 3-2-1). Top +x and
  # bottom -x slide the upper face of the notch in +x over the lower one: K_II > 0, and
  # Eq. (31) gives -70.5 deg. 1 MPa per unit load factor, so the load factor reads in MPa.
  - {type: traction, boundary: top, traction: [1.0e6, 0.0]}
  - {type: traction, boundary: bottom, traction: [-1.0e6, 0.0]}
  - {type: traction, boundary: right, traction: [0.0, 1.0e6]}
  - {type: traction, boundary: left, traction: [0.0, -1.0e6]}
solver:
  type: static                   # implicit; the paper's damped solver and adr run the same search
  beta: 5.0e-7                   # paper section 4: beta = 5e-7 (Eq. 19)
  # Choice left open: when a crack that keeps growing at one load counts as running. A stable
  # advance at a 0.01 MPa step arrests within a few re-solves; still breaking after 30 (some
  # 100 bonds, about 5 dx of crack: 18 bonds cross each dx of a straight crack at m = 3) is
  # taken as unstable, as LEFM predicts for this load-controlled plate once K reaches its
  # toughness. (The default, 200, costs hours at dx = 1 mm, where a re-solve of 320k
  # unknowns takes about a minute.)
  max_breaking_solves: 30
  load_control:
    coarse: 0.1                  # x 1 MPa: the paper's 0.1 MPa steps
    fine: 0.01                   # x 1 MPa: 0.01 MPa after the first damage
    max: 3.0                     # stop at 3 MPa if nothing fails
  post_failure:
    # Fig. 14 (b)-(d): the crack running after the failing load, explicit dynamics (C = 0)
    duration: 2.0e-5             # the paper's Fig. 14 (b)-(d) times after the failing load
    snapshots: [2.0e-6, 1.2e-5, 2.0e-5]
output:
  vtk_frames: 10
