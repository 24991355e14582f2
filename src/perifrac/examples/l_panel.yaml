# The L-shaped concrete panel of Winkler, Hofstetter and Niederwieser (2001, "Experimental
# verification of a constitutive model for concrete cracking", Proc. IMechE Part L 215,
# 75-86; B. Winkler, PhD thesis, Univ. Innsbruck, 2001) with softening bonds: a 500 x 500 mm
# panel, 100 mm thick, with the lower right 250 x 250 mm square cut away. The lower edge of
# the leg is held; the load point on the arm's lower face, 30 mm from its right end, is pushed
# up at a set speed (displacement control, as in the test), so the arm bends about the leg
# and a crack starts at the re-entrant corner (250, 250) mm and curves up into the arm.
#
# Material as the benchmark takes it: E = 25.85 GPa, ft = 2.7 MPa, Gf = 65 J/m^2 (bond-based
# plane stress fixes nu = 1/3; `material.model: lps` takes the benchmark's nu = 0.18). The
# bilinear softening law honours both ft and Gf (docs/theory.md section 7): s_y is calibrated
# so that the lattice's uniaxial stress-strain curve peaks at ft, s_c so that the bonds across
# a plane dissipate Gf. The brittle bond honours one or the other, and its peak is 12.0 kN
# (s0 from Gf) or 4.1 kN (s0 = ft / E): examples/l_panel_brittle.yaml.
#
# Experiment: test series A's mean curve peaks at 7.22 kN at 0.21 mm (the tests' peaks 6.0 to
# 8.2 kN); load_curve.png draws the mean curve (l_panel_winkler_series_a.csv) beside the run's.
# Explicit dynamics, loaded slowly: the load point reaches 0.02 m/s over a 2 ms ramp and moves
# 0.78 mm in 40 ms, twenty times the 2 ms the peak takes at the panel's lowest frequencies
# (a quasi-static test; the kinetic energy stays below 0.3 % of the work done).
# The grips are no-fail zones: a 20 mm band over the held edge and the 50 x 30 mm corner of the
# arm under the load, so no bond breaks under the concentrated reactions.
# Measured (tests/physics/test_l_panel_softening.py, perifrac verify l_panel):
#   dx = 10 mm: peak 7.59 kN at 0.15 mm;  dx = 5 mm (the file): 7.80 kN at 0.15 mm
name: l_panel
dimension: plane_stress          # a 100 mm panel loaded in its plane
geometry:
  polygon: [[0.0, 0.0], [0.25, 0.0], [0.25, 0.25], [0.5, 0.25], [0.5, 0.5], [0.0, 0.5]]
  thickness: 0.1                 # 100 mm
  fictitious_layers: [bottom]    # the held edge: the leg's lower edge, x in [0, 250] mm
discretization:
  dx: 0.005                      # 7.6k particles, about a minute on 2 cores
  horizon_factor: 3
material:
  youngs_modulus: 25.85e9
  density: 2400.0
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 65.0
  tensile_strength: 2.7e6
  damage: {law: bilinear}        # s_y from ft, s_c from Gf, both on the lattice
  no_fail: [grip_support, grip_load]
sets:
  clamp: {fictitious: bottom}
  # the load on the arm's lower face, 20 mm wide, centred 30 mm from the right end: the
  # particles within 6 mm of the face, its first row at dx = 5 and 10 mm
  load: {box: {lower: [0.46, 0.25], upper: [0.48, 0.256]}}
  grip_support: {box: {lower: [0.0, 0.0], upper: [0.25, 0.02]}}
  grip_load: {box: {lower: [0.45, 0.25], upper: [0.5, 0.28]}}
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: velocity, set: load, vx: 0.0, vy: 0.02}   # 20 mm/s upward once ramped
solver:
  type: explicit
  duration: 0.04                 # 40 ms: the load point at 0.78 mm
  load_factor: {type: ramp, duration: 0.002}
output:
  vtk_frames: 8
  history_every: 100
  reference_curve:
    file: l_panel_winkler_series_a.csv
    label: "Winkler et al. (2001), series A mean"
    x_scale: 1.0e-3              # mm -> m
