# Cantilever beam under a 1 kN tip load: paper section 4.1, Fig. 7 and 8.
# Reference: Timoshenko, paper Eq. (26): uy(L) = 2.364e-5 m; the paper's PD gives 2.376e-5 m
# at dx = 1 mm. This file runs at the paper's dx = 1 mm with the implicit static solver (about
# 40 s on 2 cores). The paper's own damped solver reaches the same equilibrium (within 0.1 %,
# tested) but needs millions of steps at this dx: try it at a coarse dx,
#   perifrac run examples/cantilever_elastic.yaml --set discretization.dx=0.01 \
#     --set "solver={type: damped}"
name: cantilever_elastic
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
compare:
  - {probe: tip, component: uy, closed_form: timoshenko_cantilever}
solver:
  type: static                   # implicit: linearised bond stiffness, sparse Cholesky
  beta: 5.0e-7                   # paper section 4: beta = 5e-7 (Eq. 19), checked with the
                                 # same force kernel the explicit solvers use
  increments: 1                  # one step 0 -> 1 kN
output:
  vtk_frames: 2
