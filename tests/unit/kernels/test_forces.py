"""The vectorised force kernel against a plain numpy evaluation of paper Eq. (3), (4), (6), (21).

The kernel sums its terms in entry order, so it matches a serial loop bit for bit; numpy's
formula for the stretch differs in round-off only, hence the tolerances here.
"""

import numba
import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.bonds.volumes import reference_factors
from perifrac.kernels.forces import break_bonds
from perifrac.material.scratch import ROW_PADDING, TERMS_PER_ENTRY
from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case

S0 = 1e-3  # a critical stretch that the displacements below exceed on some bonds
#: relative round-off allowed between the kernel's s = dl2 / den and numpy's (l - |xi|) / |xi|
RTOL = 1e-9


def _model(build, dimension, rule):
    data = plate_case(
        dimension,
        material__partial_volume=rule,
        material__critical_stretch={"source": "value", "value": S0},
    )
    return build(data)


def _reference(model, u, state):
    """(force density (n, d), stretch (nb,)) of the intact entries in ``state``, numpy."""
    b = model.bonds
    rows = b.rows()
    x = model.lattice.points
    y = (x[b.indices] - x[rows]) + (u[b.indices] - u[rows])
    ell = np.linalg.norm(y, axis=1)
    s = (ell - b.lengths) / b.lengths  # paper Eq. (4)
    coef = model.bonds.cv * s / ell  # paper Eq. (3), c V_ij s y / l
    if model.material.current_rule:  # paper Eq. (21) on the current length
        coef *= reference_factors(ell, model.horizon, model.lattice.dx, "paper-current")
    coef[state == BROKEN] = 0.0
    out = np.zeros_like(u)
    np.add.at(out, rows, coef[:, None] * y)
    return out, s


def _displacement(model, seed=0):
    rng = np.random.default_rng(seed)
    # ~2 S0 dx per particle: some bonds stretch past S0, most do not
    return 2.0 * S0 * model.lattice.dx * rng.standard_normal((model.n, model.dim))


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
@pytest.mark.parametrize("rule", ["paper-current", "paper-reference"])
def test_force_matches_numpy(build, dimension, rule):
    model = _model(build, dimension, rule)
    u = _displacement(model)
    state = model.bonds.state0.copy()
    state[::5] = BROKEN  # some broken entries are skipped
    ref, _ = _reference(model, u, state)
    got = evaluate_force(model, u, state)
    assert np.allclose(got, ref, rtol=0.0, atol=RTOL * np.abs(ref).max())


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_breaking_matches_numpy_and_both_ends_agree(build, dimension):
    model = _model(build, dimension, "paper-current")
    u = _displacement(model, seed=1)
    state = model.bonds.state0.copy()
    b = model.bonds
    _, s = _reference(model, u, state)
    expect = (state == INTACT) & (s >= S0)
    assert 0 < expect.sum() < expect.size  # the case does break some, not all
    broke = break_bonds(
        model.lattice.points,
        u,
        model.bonds.arrays,
        state,
        model.material.law({}),
        np.zeros(model.n, dtype=np.int64),
        model.workspace(),
    )
    assert broke == expect.sum()
    assert np.array_equal(state == BROKEN, expect)
    assert np.array_equal(state, state[b.mirror()])  # paper Eq. (6): one judgement per bond


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_step_force_leaves_out_bonds_broken_in_that_step(build, dimension):
    model = _model(build, dimension, "paper-reference")
    state = initial_state(model, 1e-9)
    state.u[:] = _displacement(model, seed=2)
    state.u_prev[:] = state.u
    u0 = state.u.copy()
    broke = advance(model, state, 1, 0.0, 0.0, 0.0, 0.0)
    assert broke > 0
    assert broke == np.count_nonzero(state.bond_state == BROKEN)
    ref, _ = _reference(model, u0, state.bond_state)  # the states after the step
    assert np.allclose(state.force, ref, rtol=0.0, atol=RTOL * np.abs(ref).max())


def test_workspace_shape(build):
    model = _model(build, "plane_stress", "paper-current")
    ws = model.workspace()
    assert ws.shape[0] == numba.config.NUMBA_NUM_THREADS
    # one float per force component and entry of the longest row, then the padding
    degree = np.diff(model.bonds.indptr).max()
    assert ws.shape[1] == TERMS_PER_ENTRY * degree + ROW_PADDING
    assert ROW_PADDING * ws.itemsize >= 64  # a cache line: two rows never share one


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_entry_stretches_match_numpy(build, dimension):
    """The static path's stretches per bond entry (kernels.forces.entry_stretches) are numpy's
    |xi + eta| / |xi| - 1, bit for bit (the path's iterates before the kernel)."""
    from perifrac.kernels.forces import entry_stretches

    model = _model(build, dimension, "paper-current")
    u = _displacement(model, seed=2)
    b = model.bonds.arrays
    x = model.lattice.points + u
    rows = model.bonds.rows()
    expect = np.linalg.norm(x[b.indices] - x[rows], axis=1) / b.length - 1.0
    got = np.empty(b.indices.size)
    entry_stretches(model.lattice.points, u, b.indptr, b.indices, b.length, got)
    assert np.array_equal(got, expect)
