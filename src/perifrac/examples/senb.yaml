# Single-edge-notched beam in three-point bending (not in the paper): the validation specimen
# of the calibrated critical stretch. W = 100 mm deep, span S = 4 W = 400 mm, notch a = W / 2
# from the middle of the bottom edge; the paper's concrete. LEFM (ASTM E399, Annex A3):
# K_I = P S / (B W^1.5) f(a/W), f(0.5) = 2.66, so P_c = sqrt(E G0) B W^1.5 / (S f) = 46.2 kN
# per metre of thickness.
name: senb
dimension: plane_stress          # as the paper's plates
geometry:
  origin: [-0.224, 0.0]          # x = 0 at mid-span, between two lattice columns at 1, 2, 4 mm
  size: [0.448, 0.1]             # overhang 24 mm beyond each support; W = 100 mm
  thickness: 1.0
  cracks:
    - points: [[0.0, 0.0], [0.0, 0.05]]   # a / W = 0.5, from the bottom edge at mid-span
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
  # supports and load on the outer rows within 6 mm of x = -200, 200 and 0 mm
  left_support: {box: {lower: [-0.206, 0.0], upper: [-0.194, 0.0041]}}
  right_support: {box: {lower: [0.194, 0.0], upper: [0.206, 0.0041]}}
  load_point: {box: {lower: [-0.006, 0.0959], upper: [0.006, 0.1]}}
  # no_fail pads: 20 mm around each (about 2 horizons at 4 mm); the crack tip is 50 mm away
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
