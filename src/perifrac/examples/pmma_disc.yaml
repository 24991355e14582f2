# PMMA Brazilian disc with an inclined central crack, held and loaded by two platens alone.
# Wing cracks grow from the crack's tips towards the platens (the centrally cracked Brazilian
# disc, CCBD, of Atkinson, Smelser and Sanchez 1982, Int. J. Fract. 18, 279-291). D = 100 mm,
# t = 10 mm, a crack of 2a = 30 mm at beta = 30 deg to the loaded diameter. The disc is
# flattened at the poles (flats of 2 x 9.95 mm at y = +-49 mm) so that the platens meet a
# face, not a point.
#
# LEFM, to first order in a / R (Atkinson et al. 1982; a crack in the centre's stress, sigma_x =
# sigma0, sigma_y = -3 sigma0, sigma0 = P / (pi R t)): K_I = sigma0 sqrt(pi a) (1 - 4 sin^2 beta)
# and K_II = 2 sigma0 sqrt(pi a) sin 2 beta, so beta = 30 deg is pure mode II (the crack's faces
# press on each other: contact.short_range keeps them apart). With K_Ic = sqrt(E G0) = 1.0 MPa
# m^0.5 the maximum tangential stress criterion (Erdogan and Sih 1963) puts initiation at
# K_II = 0.866 K_Ic, P = 3.62 kN, with a kink of 70.5 deg from the crack's plane.
#
# Measured here (static solver, 2 threads): first bonds break at the tips, wing cracks grow
# stably along y from their start (a kink of 30-40 deg, `perifrac crack`, against the 70.5
# of LEFM: the first horizon of a wing is not resolved) until they run towards the platens:
#   dx = 1 mm (7832 particles, 50 s): first damage at 2.47 kN, peak force 4.35 kN at 513 um
#   dx = 0.5 mm (31320 particles, 390 s): first damage 2.60 kN, peak 5.48 kN at 548 um
# so the first damage is within 5 % between the two, 28 % below LEFM's initiation (the cut
# tip starts early, 1.142 against 1.312 K_ref on the K-field problem), and the peak, set by
# the wings' growth in compression, is not converged in dx (+26 %). The platens' forces
# balance to 1e-11: the disc is held by them alone (the static solver's soft pins,
# docs/solvers.md).
name: pmma_disc
dimension: plane_stress
geometry:
  region:
    intersection:                # the disc, D = 100 mm, less two flats at y = +-49 mm
      - {circle: {center: [0.0, 0.0], radius: 0.05}}
      - {box: {lower: [-0.05, -0.049], upper: [0.05, 0.049]}}
  thickness: 0.01                # t = 10 mm
  cracks:
    # 2a = 30 mm through the centre, at 30 deg to the loaded (y) diameter
    - points: [[-0.0075, -0.012990381], [0.0075, 0.012990381]]
discretization:
  dx: 0.001                      # the top and bottom rows of particles at y = +-48.5 mm
  horizon_factor: 3
material:
  youngs_modulus: 3.0e9          # PMMA, round handbook values: E = 3 GPa,
  density: 1190.0                # rho = 1190 kg/m^3,
  kernel: quartic
  fracture_energy: 333.0         # G0 = K_Ic^2 / E with K_Ic = 1.0 MPa m^0.5
  critical_stretch:
    source: calibrated           # Eq. 14 over the K-field problem's toughness factor
contact:
  short_range: true              # the crack's faces press on each other (K_I <= 0)
impactors:
  # flat platens touching the flats' rows of particles; the top one moves down 1 mm per unit
  # load factor (travel = v lambda, the static solver's pseudo-period of 1 s), the bottom one
  # stands still. No displacement condition holds the disc: the platens do.
  - {name: top, shape: punch, center: [0.0, 0.0485], normal: [0.0, -1.0], radius: 0.03,
     velocity: [0.0, -1.0e-3]}
  - {name: bottom, shape: punch, center: [0.0, -0.0485], normal: [0.0, 1.0], radius: 0.03,
     velocity: [0.0, 0.0]}
solver:
  type: static
  # the top platen's travel in steps of 20 um, then 1 um past the first damage, up to 1 mm
  load_control: {coarse: 0.02, fine: 0.001, max: 1.0}
output:
  vtk_frames: 2
  frames: {broken_bonds: 20}     # a frame per 20 more broken bonds: the wings as they grow
