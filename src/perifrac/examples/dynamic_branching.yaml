# Dynamic crack branching: paper section 4.3, Fig. 15.
# The 400 x 400 mm plate with a 20 mm notch from the middle of its left edge, pulled on its top
# and bottom layers by a traction ramped at 1 GPa/s; explicit dynamics, no damping, no load
# steps. Paper: damage at 1.08 MPa (t = 1.08 ms; the figure captions say microseconds, but
# 1.08 MPa at 1 GPa/s is 1.08 ms, docs/theory.md section 4), then the crack runs and branches
# successively and symmetrically.
name: dynamic_branching
dimension: plane_stress
geometry:
  size: [0.4, 0.4]               # paper Fig. 12: 400 mm x 400 mm
  thickness: 1.0                 # paper section 4
  cracks:
    - points: [[0.0, 0.2], [0.02, 0.2]]   # 20 mm notch from the middle of the left edge
discretization:
  dx: 0.001                      # paper section 4: dx = 1 mm (160k particles)
  horizon_factor: 3              # not stated in the paper; perifrac's default
material:
  youngs_modulus: 22.0e9         # paper section 4
  density: 2400.0                # paper section 4
  kernel: quartic                # paper Eq. (9)
  partial_volume: paper-current  # paper Eq. (21)
  fracture_energy: 110.0         # paper section 4: G0 = 110 J/m^2
  tensile_strength: 1.6e6        # paper section 4: ft = 1.6 MPa
  critical_stretch:
    # Choice left open by the paper: which s0 governs the branching case. Measured here:
    # with `energy` (s0 = 1.79e-3 at dx = 1 mm) no bond breaks by 1.4 MPa, so nothing like
    # Fig. 15 happens; with `strength` (s0 = ft / E = 7.3e-5) the crack starts near 0.6 MPa at
    # dx = 4 mm and branches successively and symmetrically, as in Fig. 15.
    # Provisional, for the verification issue to settle: the loaded top and bottom layers
    # also tear at dx = 4 mm (no no-fail zone, as in the paper); making them no-fail moves
    # the tearing just inside them.
    source: strength
boundary_conditions:
  - {type: traction, boundary: top, traction: [0.0, 1.0e6]}       # 1 MPa per unit load factor
  - {type: traction, boundary: bottom, traction: [0.0, -1.0e6]}
solver:
  type: explicit
  duration: 1.4e-3               # to 1.4 MPa; the paper's Fig. 15 (d) ends near there
  load_factor: {type: ramp, rate: 1000.0}   # 1000 x 1 MPa per second = 1 GPa/s
  # dt: the paper uses 1e-8 s; left out: 0.8 x the stable step (Silling-Askari)
output:
  vtk_frames: 14
  history_every: 500
