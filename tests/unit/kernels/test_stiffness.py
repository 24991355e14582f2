"""The assembled stiffness is the derivative of the force kernel."""

import numpy as np
import pytest

from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.static import stiffness_matrix
from tests.conftest import plate_case


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_stiffness_matches_force_kernel(build, dimension):
    data = plate_case(dimension, material__partial_volume="paper-reference")
    model = build(data)
    state = model.bonds.state0.copy()
    state[::7] = 0  # some broken bonds (both entries need not agree for this check)
    a = stiffness_matrix(model, state)
    rng = np.random.default_rng(3)
    u = 1e-9 * rng.standard_normal((model.n, model.dim))  # small: the force is ~linear
    f = evaluate_force(model, u, state).ravel()
    au = a @ u.ravel()
    # A = -dL/du; the remainder is the geometric nonlinearity, O(|u| / dx) ~ 1e-6
    assert np.linalg.norm(au + f) <= 1e-5 * np.linalg.norm(f)


def test_stiffness_symmetric_with_rigid_null_space(build):
    model = build(plate_case(material__partial_volume="paper-reference"))
    a = stiffness_matrix(model, model.bonds.state0)
    assert abs(a - a.T).max() <= 1e-12 * abs(a).max()
    x = model.lattice.points
    for mode in (
        np.column_stack([np.ones(model.n), np.zeros(model.n)]),
        np.column_stack([-x[:, 1], x[:, 0]]),
    ):
        assert np.abs(a @ mode.ravel()).max() <= 1e-9 * abs(a).max() * np.abs(mode).max()
