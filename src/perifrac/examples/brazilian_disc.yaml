# Brazilian disc: a disc in diametral compression splits along the loaded diameter; the
# closed form is the tension across that diameter at the centre, sigma = 2 P / (pi D t)
# (Timoshenko and Goodier, Theory of Elasticity, section 41: two opposite point loads P).
# The disc is flattened at the poles (Wang et al. 2004, Int. J. Rock Mech. Min. Sci. 41,
# 245-253: flats of a loading angle 2 alpha >= 20 deg keep the crack off the loads; under a
# point load bond-based PD breaks its first bonds by the load, where the hoop strain
# nu sigma_r / E of Flamant's solution grows as 1/r). Here cos(alpha) = 49 / 50, 2 alpha =
# 23 deg; a pressure over arcs of 2 alpha (Hondros 1959, perifrac.reference.closed_forms.
# hondros_diameter) gives the centre 0.947 sigma of tension and -2.947 sigma of compression.
#
# Where PD breaks first: a bond breaks at s0 = ft / E, a maximum-strain criterion. Along the
# loaded diameter Hondros' hoop strain (sigma_theta - nu sigma_r) / E is 1.93 sigma / E at the
# centre and peaks at 2.21 sigma / E 0.31 D from it, so elasticity with this criterion breaks
# first on the loaded diameter at sigma = ft / 2.21 = 0.725 MPa, P = 5.69 kN, 31 mm from the
# centre. Measured (static solver, elastic solve, tests/physics/test_brazilian_disc.py):
#   dx = 2 mm: first bond at 20 mm from the centre, P = 7.32 kN, sigma = 0.932 MPa (+29 %)
#   dx = 1 mm: first bond at 25.5 mm from the centre, P = 6.87 kN, sigma = 0.875 MPa (+21 %)
# and this file's critical-load search at dx = 1 mm (11 s here): first damage at 6.9 kN, which
# is also the failing load (6.8 kN held): a split of 644 particles along the loaded diameter
# from y = -34.5 to 34.5 mm, centred on the disc's centre; sigma = 2 P / (pi D t) = 0.88 MPa
# = 0.55 ft. PD's disc strains less across
# the diameter than the continuum: its centre sigma_xx is 0.72 sigma at dx = 1 mm (0.69 at 2
# mm), against Hondros' 0.947; sigma_yy is -2.98 sigma (Hondros -2.947).
name: brazilian_disc
dimension: plane_stress
geometry:
  region:
    intersection:                # the disc, D = 100 mm, less two flats at y = +-49 mm
      - {circle: {center: [0.0, 0.0], radius: 0.05}}
      - {box: {lower: [-0.05, -0.049], upper: [0.05, 0.049]}}
  thickness: 0.05                # t = 50 mm
discretization:
  dx: 0.001                      # 98 particles between the flats
  horizon_factor: 3
material:
  youngs_modulus: 22.0e9         # the paper's concrete (section 4): E = 22 GPa
  density: 2400.0
  kernel: quartic
  fracture_energy: 110.0         # G0 = 110 J/m^2
  tensile_strength: 1.6e6        # ft = 1.6 MPa
  critical_stretch:
    source: strength             # s0 = ft / E: a bond breaks at the uniaxial strength strain
sets:
  # the flats lie on the bounding box's faces: top and bottom are the two flats' first layers
  upper: {boundary: top}
  lower: {boundary: bottom}
boundary_conditions:
  # a uniform pressure on each flat (a rigid platen would put the edge singularity of a flat
  # punch at the flats' corners): P = 100 kN at lambda = 1, self-equilibrated; the static
  # solver pins the rigid motions (docs/solvers.md, rigid-body pins)
  - {type: force, set: upper, total: [0.0, -1.0e5]}
  - {type: force, set: lower, total: [0.0, 1.0e5]}
probes:
  - {name: centre, point: [0.0, 0.0]}      # the mean of the four particles around it
solver:
  type: static
  load_control: {coarse: 0.05, fine: 0.001, max: 0.2}   # P in steps of 100 N up to 20 kN
output:
  vtk_frames: 2
