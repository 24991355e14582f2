"""Patch test: an affine displacement gives zero internal force on interior particles."""

import numpy as np
import pytest

from perifrac.solvers.forcing import evaluate_force
from tests.conftest import plate_case


@pytest.mark.parametrize("dimension", ["plane_stress", "plane_strain", "3d"])
@pytest.mark.parametrize("rule", ["paper-current", "paper-reference", "none"])
@pytest.mark.parametrize("kernel", ["constant", "quartic"])
def test_affine_field_is_force_free_inside(build, dimension, rule, kernel):
    model = build(plate_case(dimension, material__partial_volume=rule, material__kernel=kernel))
    d = model.dim
    rng = np.random.default_rng(7)
    grad = 1e-3 * rng.standard_normal((d, d))  # a general small affine map
    x = model.lattice.points
    u = x @ grad.T + 1e-4  # plus a rigid translation
    f = np.linalg.norm(evaluate_force(model, u, model.bonds.state0), axis=1)
    lo, hi = model.lattice.lower, model.lattice.upper
    inner = np.all((x > lo + model.horizon) & (x < hi - model.horizon), axis=1)
    assert inner.any() and (~inner).any()
    # interior: exact cancellation of xi and -xi up to round-off; the surface is unbalanced
    assert f[inner].max() <= 1e-10 * f[~inner].max()
