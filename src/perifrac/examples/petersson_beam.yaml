# The notched three-point-bend beam of Petersson (1981, "Crack growth and development of
# fracture zones in plain concrete and similar materials", Lund, report TVBM-1006): span
# 2.0 m, depth 0.2 m, thickness 0.05 m, a notch of half the depth at midspan; concrete with
# E = 30 GPa, ft = 3.33 MPa, G0 = 124 J/m^2 (nu = 0.2 in the test; the bond-based model in
# plane stress fixes nu = 1/3, which the beam's bending hardly feels: the cohesive reference
# gives the same peak at both to 0.1 N). Bilinear softening bonds (docs/theory.md section 7).
# The beam lies on two single-particle supports at its lower corners and is pushed down at
# midspan (a displacement scaled by the load factor); the implicit static solver follows the
# path on the crack-mouth opening (CMOD, a gauge across the notch's mouth), through the peak
# and down the softening branch (solver.control, docs/case-files.md).
# Reference: perifrac.reference.cohesive (Hillerborg's fictitious crack on the symmetry plane,
# P2 elements), run with the traction-separation curve that these bonds carry across a plane
# (perifrac.material.softening.traction_separation, from its peak on).
# The load's particles may soften and break: kept whole (no_fail), their bonds across the
# symmetry plane held the crack shut at the top (75 N left at a CMOD of 1 mm, against the
# reference's 17.6 N).
# Measured (2-core AMD EPYC, 2 threads; tests/physics/test_static_softening.py, slow):
#   dx = 10 mm (the file): peak 831 N at a CMOD of 98 um; the cohesive reference 843.8 N at
#   100 um (h = W / 128): -1.5 %; the curve to a CMOD of 1 mm within 2.0 % of the
#   reference's peak (largest gap 17 N at 0.42 mm); 187 steps in 10.6 s (condensed steps,
#   solver.path_iteration, with the dissipation steps; 16 s with the full iteration, 22-37 s
#   before 2026-12-24). The same curve at increments of 5 and 2.5 um (to 0.03 N), so the path
#   is converged in its steps.
name: petersson_beam
dimension: plane_stress
geometry:
  size: [2.0, 0.2]
  thickness: 0.05
  cracks:
    - {points: [[1.0, 0.0], [1.0, 0.1]]}   # the notch: half the depth, at midspan
discretization:
  dx: 0.01                       # 4k particles
  horizon_factor: 3
material:
  youngs_modulus: 30.0e9
  density: 2400.0
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 124.0
  tensile_strength: 3.33e6
  damage: {law: bilinear}        # s_y from ft, s_c from G0, both on the lattice
  no_fail: [left, right]         # the point supports keep their bonds
sets:
  # the load: the top row's particles within 15 mm of midspan (three at dx = 10 mm); the
  # supports: the lower corners' particles, one each at any dx. Boxes of a fixed size took
  # 2 x 2 particles at dx = 5 mm and 4 x 4 at 2.5 mm, which hold the beam's ends against
  # rotation: at 5 mm the peak was +3.3 % and the curve 10.5 % off the reference, 104 N at a
  # CMOD of 1 mm against 17.5 N; with these sets -0.1 % and 3.0 %, 32 N (docs/solvers.md)
  load: {intersection: [{boundary: top}, {box: {lower: [0.985, 0.19], upper: [1.015, 0.2]}}]}
  left: {intersection: [{boundary: bottom}, {boundary: left}]}
  right: {intersection: [{boundary: bottom}, {boundary: right}]}
gauges:
  - {name: cmod, type: distance, points: [[0.995, 0.005], [1.005, 0.005]]}
boundary_conditions:
  - {type: displacement, set: left, ux: 0.0, uy: 0.0, scale: none}
  - {type: displacement, set: right, uy: 0.0, scale: none}
  - {type: displacement, set: load, uy: -1.0e-3}   # 1 mm down at lambda = 1
solver:
  type: static
  control: {type: gauge, gauge: cmod, increment: 1.0e-5, max: 1.0e-3}
output:
  vtk_frames: 8
