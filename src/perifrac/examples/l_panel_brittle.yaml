# The L-shaped concrete panel of Winkler, Hofstetter and Niederwieser (2001, "Experimental
# verification of a constitutive model for concrete cracking", Proc. IMechE Part L 215,
# 75-86; B. Winkler, PhD thesis, Univ. Innsbruck, 2001): a 500 x 500 mm panel, 100 mm thick,
# with the lower right 250 x 250 mm square cut away. The lower edge of the leg is held; the
# load pushes the arm up on its lower face 30 mm from its right end, so the arm bends about
# the leg and a crack starts at the re-entrant corner (250, 250) mm and runs up into the arm.
#
# Material as the benchmark takes it: E = 25.85 GPa, nu = 0.18 (bond-based plane stress fixes
# nu = 1/3), ft = 2.7 MPa, Gf = 65 J/m^2. Experiment: peak loads of about 6.0 to 8.2 kN over
# the tests; test series A's mean curve peaks at 7.22 kN at 0.21 mm (Winkler's thesis,
# Abb. 7.12, as digitised in github.com/PSAAPGroupLinder/lShapedPanelBenchmark).
#
# The grips are no-fail blocks (breakable: false): a 20 mm band over the held edge and the
# 50 x 30 mm corner of the arm under the load, so no bond breaks under the concentrated
# reactions. The critical-load search of the static solver gives the peak of this
# force-controlled loading: the first load at which the crack runs. Measured (see
# docs/case-files.md#blocks and tests/physics/test_l_panel.py):
#   dx = 10 mm (the fast test)  : see the test's docstring
name: l_panel_brittle
dimension: plane_stress          # a 100 mm panel loaded in its plane
geometry:
  polygon: [[0.0, 0.0], [0.25, 0.0], [0.25, 0.25], [0.5, 0.25], [0.5, 0.5], [0.0, 0.5]]
  thickness: 0.1                 # 100 mm
  fictitious_layers: [bottom]    # the held edge: the leg's lower edge, x in [0, 250] mm
discretization:
  dx: 0.005                      # 7.5k particles; the fast test runs 10 mm
  horizon_factor: 3
material:
  youngs_modulus: 25.85e9
  density: 2400.0
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 65.0
  tensile_strength: 2.7e6
  critical_stretch:
    # the toughness-calibrated s0: the paper's Eq. (13) over the K-field factor
    # (docs/theory.md), which brings the bond-based model's crack-tip toughness to sqrt(E G0)
    source: calibrated
sets:
  clamp: {fictitious: bottom}
  # the load on the arm's lower face, 20 mm wide, centred 30 mm from the right end: the
  # particles within 6 mm of the face, its first row at dx = 5 and 10 mm
  load: {box: {lower: [0.46, 0.25], upper: [0.48, 0.256]}}
  grip_support: {box: {lower: [0.0, 0.0], upper: [0.25, 0.02]}}
  grip_load: {box: {lower: [0.45, 0.25], upper: [0.5, 0.28]}}
blocks:
  - {name: support, set: grip_support, breakable: false}
  - {name: loading, set: grip_load, breakable: false}
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: force, set: load, total: [0.0, 1000.0]}   # 1 kN upward per unit load factor
solver:
  type: static
  beta: 5.0e-7                   # paper section 4 (Eq. 19)
  max_breaking_solves: 30        # as the mode I plate: still breaking after 30 re-solves runs
  load_control:
    coarse: 1.0                  # x 1 kN
    fine: 0.1                    # x 1 kN
    max: 60.0
    unit: kN
    reference: 1.0
  post_failure:
    # the crack running at the failing load, explicit dynamics: 300 us take a crack at a
    # few hundred m/s across the 250 mm from the corner to the left edge
    duration: 3.0e-4
    snapshots: [1.0e-4, 3.0e-4]
output:
  vtk_frames: 4
