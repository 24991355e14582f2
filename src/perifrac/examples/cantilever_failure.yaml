# Cantilever failure: paper section 4.1, Fig. 11. Tip load in 1 kN steps, 0.1 kN after the first
# damage. Paper: holds 10.8 kN, fails at 10.9 kN with damage at the top of the clamped end;
# Eq. (27): F = ft H^2 / (6 L) = 10.67 kN.
# At the paper's dx = 1 mm this is a long run (the static solver re-solves 400k unknowns at
# every 0.1 kN step once bonds break); a quick look: `--set discretization.dx=0.01`.
name: cantilever_failure
dimension: plane_stress          # paper: 2D, plane stress
geometry:
  size: [1.0, 0.2]               # L = 1.0 m, H = 0.2 m (paper Fig. 7)
  thickness: 1.0                 # paper section 4: thickness 1 m
  # Choice left open by the paper: the clamp. We add a fictitious layer of width ceil(m) dx
  # outside the left end and fix it (set `clamp`), so the free length stays L = 1.0 m.
  fictitious_layers: [left]
discretization:
  dx: 0.001                      # paper section 4: dx = 1 mm
  horizon_factor: 3              # not stated in the paper; perifrac's default m = 3
material:
  youngs_modulus: 22.0e9         # paper section 4: E = 22 GPa
  density: 2400.0                # paper section 4: rho = 2400 kg/m^3
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21) on the current configuration
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6        # paper section 4: ft = 1.6 MPa
  critical_stretch:
    source: strength             # the beam's failure is strength-governed (Eq. 27): s0 = ft/E
sets:
  clamp: {fictitious: left}
  tip_layer: {boundary: right}   # "the far right layer of particles" (paper section 4.1)
boundary_conditions:
  - {type: displacement, set: clamp, ux: 0.0, uy: 0.0, scale: none}
  - {type: force, set: tip_layer, total: [0.0, -1000.0]}   # F = 1 kN downward
probes:
  - {name: tip, point: [1.0, 0.1]}   # mid-point of the free end
solver:
  type: static                   # the implicit solver; damped (the paper's) and adr agree
  beta: 5.0e-7                   # paper section 4: beta = 5e-7
  load_control:
    coarse: 1.0                  # x 1 kN: the paper's 1 kN increments
    fine: 0.1                    # x 1 kN: 0.1 kN after the first damage
    max: 20.0                    # stop at 20 kN if nothing fails
  post_failure:
    # explicit dynamics (C = 0) after the failing increment: Fig. 11 (b)-(d) are 1, 30 and
    # 50 us after the failing load
    duration: 5.0e-5
    snapshots: [1.0e-6, 3.0e-5, 5.0e-5]
output:
  vtk_frames: 10
