# Single-edge-notched beam in three-point bending (not in the paper): the validation specimen
# of the calibrated critical stretch. W = 100 mm deep, span S = 4 W = 400 mm, notch a = 48 mm
# from the middle of the bottom edge (a / W = 0.48, within ASTM E399's 0.45 to 0.55; its tip
# lies between particle rows at dx = 4, 2, 1 and 0.5 mm, where a tip at 50 mm would lie on a
# row at 4 mm); the paper's concrete. LEFM (ASTM E399, Annex A3, point supports and load):
# K_I = P S / (B W^1.5) f(a/W), f(0.48) = 2.50, so P_c = sqrt(E G0) B W^1.5 / (S f) = 49.2 kN
# per metre of thickness. The FEM of this file's 8 mm supports and load (P2,
# perifrac.reference.fem.senb_energy_release): 51.77 kN (docs/verification.md).
name: senb
dimension: plane_stress          # as the paper's plates
geometry:
  origin: [-0.224, 0.0]          # x = 0 at mid-span, between two lattice columns at 1, 2, 4 mm
  size: [0.448, 0.1]             # overhang 24 mm beyond each support; W = 100 mm
  thickness: 1.0
  cracks:
    - points: [[0.0, 0.0], [0.0, 0.048]]  # a / W = 0.48, from the bottom edge at mid-span
discretization:
  dx: 0.002                      # 11k particles; the issue's validation runs 4 and 2 mm
  horizon_factor: 3
material:
  youngs_modulus: 22.0e9         # the paper's concrete, section 4
  density: 2400.0
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6
  critical_stretch:
    source: paper                # Eq. (14); `calibrated` divides it by the toughness factor
  # the bonds at the supports and under the load carry their point loads, not the crack
  no_fail: [left_pad, right_pad, load_pad]
sets:
  # supports and load: the outer row of particles within 4 mm of x = -200, 200 and 0 mm, so
  # 8 mm wide at any dx that divides 4 mm (2, 4 and 8 particles at 4, 2 and 1 mm; boxes
  # reaching into the beam held 2 rows at 2 mm and 4 at 1 mm, and clamped it)
  left_support: {intersection: [{boundary: bottom}, {box: {lower: [-0.2039, 0.0], upper: [-0.1961, 0.01]}}]}
  right_support: {intersection: [{boundary: bottom}, {box: {lower: [0.1961, 0.0], upper: [0.2039, 0.01]}}]}
  load_point: {intersection: [{boundary: top}, {box: {lower: [-0.0039, 0.09], upper: [0.0039, 0.1]}}]}
  # no_fail pads: 20 mm around each (about 2 horizons at 4 mm); the load pad's lower edge
  # lies 32 mm above the crack's tip
  left_pad: {box: {lower: [-0.22, 0.0], upper: [-0.18, 0.02]}}
  right_pad: {box: {lower: [0.18, 0.0], upper: [0.22, 0.02]}}
  load_pad: {box: {lower: [-0.02, 0.08], upper: [0.02, 0.1]}}
boundary_conditions:
  - {type: displacement, set: left_support, ux: 0.0, uy: 0.0, scale: none}   # a pin
  - {type: displacement, set: right_support, uy: 0.0, scale: none}           # a roller
  - {type: force, set: load_point, total: [0.0, -1000.0]}   # 1 kN per unit load factor
solver:
  type: static
  beta: 5.0e-7                   # paper section 4 (Eq. 19)
  max_breaking_solves: 30        # as the mode I plate: still breaking after 30 re-solves runs
  load_control:
    coarse: 5.0                  # x 1 kN
    fine: 0.25                   # x 1 kN: 0.5 % of the LEFM load
    max: 150.0
    unit: kN
    reference: 1.0               # lambda reads in kN
output:
  vtk_frames: 4
