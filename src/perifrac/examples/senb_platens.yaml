# Single-edge-notched concrete beam on bearing strips, load-CMOD curve under platen control.
# The beam of senb.yaml as a laboratory tests it: resting on two bearing strips, pushed down by
# a third under the load strip's displacement control, with no unbreakable pads and no glued
# supports. W = 100 mm, span S = 400 mm, notch a = W / 2; the
# paper's concrete. The platens are frictionless flat strips 14.4 mm wide; nothing else holds
# the beam (the static solver's soft pins, docs/solvers.md). The crack mouth opening (CMOD) is
# a distance gauge across the notch's mouth; load_curve.png plots the platen's force against it.
#
# LEFM for point supports and load (ASTM E399, Annex A3): P_c = sqrt(E G0) B W^1.5 / (S f(a/W))
# = 46.2 kN per metre of thickness, f(0.5) = 2.66; the FEM of 2 mm wide strips gives 46.82 kN
# (perifrac.reference.fem.senb_energy_release, docs/verification.md).
#
# Measured here (static solver, step loading of the platen's travel, cut tip, calibrated s0):
#   dx = 4 mm: peak force 38.0 kN at 184 um, then the crack grows stably and the force falls
#   dx = 2 mm: see docs/verification.md ("Specimens on platens")
name: senb_platens
dimension: plane_stress
geometry:
  origin: [-0.224, 0.0]          # x = 0 at mid-span, between two lattice columns at 1, 2, 4 mm
  size: [0.448, 0.1]             # overhang 24 mm beyond each support; W = 100 mm
  thickness: 1.0
  cracks:
    - points: [[0.0, 0.0], [0.0, 0.05]]   # a / W = 0.5, from the bottom edge at mid-span
discretization:
  dx: 0.002                      # 11k particles; the bottom and top rows at y = 1 and 99 mm
  horizon_factor: 3
material:
  youngs_modulus: 22.0e9         # the paper's concrete, section 4
  density: 2400.0
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  critical_stretch:
    source: calibrated           # Eq. 14 over the K-field problem's toughness factor
impactors:
  # strips of half-width 7.2 mm (no particle of a 1, 2 or 4 mm lattice on their edges), each
  # touching its row of particles; the load strip moves down 0.4 mm per unit load factor
  - {name: left, shape: punch, center: [-0.2, 0.001], normal: [0.0, 1.0], radius: 0.0072,
     velocity: [0.0, 0.0]}
  - {name: right, shape: punch, center: [0.2, 0.001], normal: [0.0, 1.0], radius: 0.0072,
     velocity: [0.0, 0.0]}
  - {name: load, shape: punch, center: [0.0, 0.099], normal: [0.0, -1.0], radius: 0.0072,
     velocity: [0.0, -4.0e-4]}
gauges:
  # the crack mouth opening: two points on the bottom row, 6 mm either side of the notch
  - {name: cmod, type: distance, points: [[-0.006, 0.001], [0.006, 0.001]]}
solver:
  type: static
  control: {type: displacement, increments: 200}   # the load strip's travel in 2 um steps
output:
  vtk_frames: 4
  frames: {broken_bonds: 100}
  load_curve: {x: cmod, y: drive_force}
