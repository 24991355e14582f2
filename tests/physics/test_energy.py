"""Energy conservation of undamped explicit dynamics (engine issue: within 0.5 % over 2000
steps of a free vibrating plate)."""

import numpy as np
import pytest

from perifrac.material.bond_based import strain_energy_density
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case


def _energies(model, state, u_next):
    """Kinetic energy with the central velocity (u^{n+1} - u^{n-1}) / 2dt, and W(u^n)."""
    v = (u_next - state.u_prev) / (2.0 * state.dt)
    kinetic = 0.5 * model.density * model.volume * np.sum(v * v)
    w = np.empty(model.n)
    strain_energy_density(
        model.lattice.points,
        state.u,
        model.bonds.indptr,
        model.bonds.indices,
        model.bonds.lengths,
        model.bonds.cv,
        model.bonds.vfac,
        model.material.current_rule,
        state.bond_state,
        w,
    )
    return kinetic + w.sum() * model.volume


def _max_deviation(model, safety, steps, every):
    dt = safety * model.stable_dt()
    state = initial_state(model, dt)
    x = model.lattice.points
    # released from the shape of the free plate's first axial mode, u_x = A cos(pi x / L):
    # the plate rings freely
    length = model.lattice.upper[0] - model.lattice.lower[0]
    state.u[:, 0] = 1e-6 * np.cos(np.pi * x[:, 0] / length)
    state.u_prev[:] = state.u

    def total():
        probe = state.copy()
        advance(model, probe, 1, 0.0, 0.0, 0.0, np.inf)
        return _energies(model, state, probe.u)

    e0 = total()
    dev = 0.0
    for _ in range(steps // every):
        advance(model, state, every, 0.0, 0.0, 0.0, np.inf)
        dev = max(dev, abs(total() - e0) / e0)
    return dev


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
@pytest.mark.parametrize("kernel", ["constant", "quartic"])
def test_energy_conserved_free_vibration(build, dimension, kernel):
    # paper-reference volumes: the force is the gradient of W (paper-current has no potential)
    model = build(
        plate_case(dimension, material__partial_volume="paper-reference", material__kernel=kernel)
    )
    # 2000 steps at 0.4 dt_stable, and the same time span in 1000 steps at 0.8 dt_stable
    fine = _max_deviation(model, 0.4, 2000, 100)
    coarse = _max_deviation(model, 0.8, 1000, 50)
    assert fine < 5e-3  # engine issue: 0.5 % over 2000 steps
    # central differences: the energy error is bounded and of second order in dt
    assert 0.15 < fine / coarse < 0.35  # theory 1/4


def test_energy_conserved_on_a_perturbed_lattice(build):
    # geometry.perturbation near its bound 1/2: bonds may be as short as 0.1 dx (1 - 2 x 0.45;
    # measured 0.28 dx at this seed); the stable dt of the stability sum shrinks with them
    # (measured 0.80 of the regular lattice's), and the run conserves energy as the regular
    # lattice does (measured 0.13 % against 0.10 %)
    data = plate_case(material__partial_volume="paper-reference")
    data["geometry"].update(perturbation=0.45, seed=2)
    model = build(data)
    regular = build(plate_case(material__partial_volume="paper-reference"))
    assert model.stable_dt() < regular.stable_dt()
    assert _max_deviation(model, 0.4, 2000, 100) < 5e-3  # engine issue: 0.5 % over 2000 steps
