# The L-shaped concrete panel of examples/l_panel.yaml (Winkler et al. 2001; its comments
# give the test, the material and the softening law) under the implicit static solver with
# path following: the load point is driven by a displacement scaled by the load factor, and
# the load factor is an unknown found so that the gauge across the re-entrant corner grows by
# 4 um per step (solver.control: gauge control, an arc-length method constrained on a gauge).
# The path goes up to the peak and down the softening branch, where the load falls while the
# crack from the corner opens; displacement control of the same panel stops before the peak
# (docs/solvers.md, "Softening bonds and path following").
# Measured (2-core AMD EPYC, 2 threads; tests/physics/test_static_softening.py, slow):
#   dx = 10 mm (the file): peak 7.63 kN at a load-point displacement of 0.152 mm, explicit
#   dynamics of the same panel 7.59 kN at 0.15 mm (+0.5 %); 2.42 kN at 0.279 mm; 88 steps
#   (356 corrections, 1 factorisation) in 28 s (19 s with the condensed steps, the default
#   since 2026-12-25, peak 7.629 kN); the energy balance within 0.04 %. The finer
#   spacings of examples/l_panel.yaml are not measured on this path; the Petersson beam at
#   2.5 mm stalls before its peak (docs/solvers.md, "Still open").
name: l_panel_static
dimension: plane_stress          # a 100 mm panel loaded in its plane
geometry:
  polygon: [[0.0, 0.0], [0.25, 0.0], [0.25, 0.25], [0.5, 0.25], [0.5, 0.5], [0.0, 0.5]]
  thickness: 0.1                 # 100 mm
  fictitious_layers: [bottom]    # the held edge: the leg's lower edge, x in [0, 250] mm
discretization:
  dx: 0.01                       # 1.9k particles: 2 to 3 min on 2 cores (see above)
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
gauges:
  # the control gauge: across the re-entrant corner, from the leg's right face 50 mm below
  # the corner to the arm's lower face 50 mm right of it; the crack from the corner opens it
  - {name: corner, type: distance, points: [[0.245, 0.20], [0.30, 0.255]]}
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: displacement, set: load, ux: 0.0, uy: 0.001}   # 1 mm at lambda = 1
solver:
  type: static
  control: {type: gauge, gauge: corner, increment: 4.0e-6, max: 1.2e-4}
output:
  vtk_frames: 8
  reference_curve:
    file: l_panel_winkler_series_a.csv
    label: "Winkler et al. (2001), series A mean"
    x_scale: 1.0e-3              # mm -> m
