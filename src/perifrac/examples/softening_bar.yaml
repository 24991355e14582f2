# A concrete bar pulled apart in uniaxial tension, with softening bonds: the softening law's
# own test (docs/theory.md section 7). 100 x 50 mm, 100 mm thick, held in x at its left end and
# pulled at its right end at 10 mm/s (after a 0.5 ms ramp; the bar's first period is 0.06 ms,
# so the loading is quasi-static), to 55 um, past the peak and through the softening branch
# until the bar separates. Material: the L-panel's concrete (E = 25.85 GPa, ft = 2.7 MPa,
# Gf = 65 J/m^2; examples/l_panel.yaml).
# The surface correction makes the bonds near the free sides as stiff (and, stretch-based,
# as strong) as the bulk's, so the bar's section carries the uniaxial stress of the lattice's
# interior, whose curve peaks at ft by the calibration of s_y.
# Measured (tests/physics/test_softening_bar.py, perifrac verify softening_bar): the peak
# nominal stress (reaction over the section) 0.991 ft at dx = 2.5 mm, m = 3; the energy
# dissipated 1.29 G0 times the section: 0.84 by the bonds that broke (the crack) and 0.45 by
# bonds softened and not broken (0.21 before the peak, spread over the bar's volume).
name: softening_bar
dimension: plane_stress
geometry:
  size: [0.1, 0.05]
  thickness: 0.1
  fictitious_layers: [left, right]   # the grips, outside the bar
discretization:
  dx: 0.0025
  horizon_factor: 3
material:
  youngs_modulus: 25.85e9
  density: 2400.0
  kernel: quartic
  partial_volume: paper-current
  surface_correction: energy
  fracture_energy: 65.0
  tensile_strength: 2.7e6
  damage: {law: bilinear}
sets:
  left: {fictitious: left}
  right: {fictitious: right}
boundary_conditions:
  - {type: displacement, set: left, ux: 0.0, scale: none}
  - {type: velocity, set: right, vx: 0.01}
solver:
  type: explicit
  duration: 0.006
  load_factor: {type: ramp, duration: 0.0005}
output:
  vtk_frames: 6
  history_every: 50
