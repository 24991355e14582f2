"""Newton's third law and momentum conservation in free explicit dynamics."""

import numpy as np
import pytest

from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case, with_hole_and_crack

RULES = ["paper-current", "paper-reference", "none"]


def _random_u(model, scale, seed):
    rng = np.random.default_rng(seed)
    return scale * model.lattice.dx * rng.standard_normal((model.n, model.dim))


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("surface", ["none", "energy"])
def test_internal_forces_sum_to_zero(build, dimension, rule, surface):
    data = plate_case(
        dimension, material__partial_volume=rule, material__surface_correction=surface
    )
    with_hole_and_crack(data, dimension)  # irregular neighbourhoods
    model = build(data)
    u = _random_u(model, 0.05, 1)
    f = evaluate_force(model, u, model.bonds.state0) * model.volume
    total = np.abs(f.sum(axis=0))
    scale = np.abs(f).sum(axis=0)
    assert np.all(total <= 1e-12 * scale)  # relative 1e-12, engine issue


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_momentum_conserved_free_dynamics(build, dimension):
    model = build(plate_case(dimension, material__partial_volume="paper-current"))
    dt = 0.5 * model.stable_dt()
    state = initial_state(model, dt)
    state.u[:] = _random_u(model, 1e-3, 2)
    state.u_prev[:] = state.u - dt * _random_u(model, 1e-3, 3) / dt * 1e-2

    def momenta(s):
        v = (s.u - s.u_prev) / dt  # velocity of the last half step
        pos = model.lattice.points + 0.5 * (s.u + s.u_prev)  # midpoint position
        p = v.sum(axis=0)
        if model.dim == 2:
            ang = np.sum(pos[:, 0] * v[:, 1] - pos[:, 1] * v[:, 0])
        else:
            ang = np.cross(pos, v).sum(axis=0)
        return p, ang, np.abs(v).sum(), np.abs(pos).max() * np.abs(v).sum()

    p0, l0, vs, ls = momenta(state)
    advance(model, state, 400, 0.0, 0.0, 0.0, np.inf)
    p1, l1, _, _ = momenta(state)
    assert np.all(np.abs(p1 - p0) <= 1e-12 * vs)
    # central differences conserve x^n x v^{n+1/2}-type angular momentum only to O(dt^2):
    # the midpoint form above drifts at round-off plus O(dt^2 |a|); bound it at 1e-9
    assert np.all(np.abs(np.asarray(l1) - np.asarray(l0)) <= 1e-9 * ls)
