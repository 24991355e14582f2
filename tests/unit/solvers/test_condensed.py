"""The condensed path iteration (perifrac.solvers.condensed, issue 30): its pieces against
the full iteration's, and its path against the full path on the same case.

- the rows force kernel gives internal_force's numbers on its rows, and judges their entries
  as break_bonds does;
- Z's columns solve K0 Z = E: the base matrix times them is the identity's columns;
- the notched bar's path (tests.conftest.softening_notched_bar) under ``path_iteration:
  condensed`` and ``full``: both accept only states that meet Eq. (19) over every unknown, so
  their load-gauge curves agree to the tolerance's order (beta = 5e-7 of the load);
- a case it cannot take (AMG-CG, a Z too large) goes the full way and gives the full path.
"""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.damage.softening import MAX_STRETCH
from perifrac.run import prepare, run_case
from perifrac.solvers import condensed
from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.static import StaticSolve
from tests.conftest import softening_notched_bar


def _bar(**solver) -> dict:
    case = softening_notched_bar()
    case["solver"] |= solver
    return case


@pytest.fixture(scope="module")
def paths():
    """The bar's history under each iteration, and the condensed run's solver_info."""
    out = {}
    for kind in ("condensed", "full"):
        res = run_case(from_mapping(_bar(path_iteration=kind)), None)
        out[kind] = (res.history, res.summary["solver_info"])
    return out


def test_rows_force_is_internal_forces_rows_and_judges_them_alike():
    model, _ = prepare(from_mapping(softening_notched_bar()))
    state = StaticSolve.init(model, 1.0)
    rng = np.random.default_rng(3)  # a displacement that softens and breaks some bonds
    state.u[:] = rng.normal(scale=4e-7, size=state.u.shape)
    full = evaluate_force(model, state.u, state.bond_state, state.history)
    rows = np.array([3, 40, 41, 100, 150], dtype=np.int64)
    law = model.material.law(state.history)
    out = np.empty((rows.size, model.dim))
    model.kernels.rows_force(model.lattice.points, state.u, model.bonds.arrays,
                             state.bond_state, law, rows, 0, out, model.workspace())  # fmt: skip
    np.testing.assert_array_equal(out, full[rows])
    # judged: the rows' entries as break_bonds leaves them
    judged_state = state.bond_state.copy()
    judged_hist = {k: v.copy() for k, v in state.history.items()}
    model.kernels.break_bonds(model.lattice.points, state.u, model.bonds.arrays, judged_state,
                              model.material.law(judged_hist), np.zeros(model.n, np.int64),
                              model.workspace())  # fmt: skip
    mine_state = state.bond_state.copy()
    mine_hist = {k: v.copy() for k, v in state.history.items()}
    model.kernels.rows_force(model.lattice.points, state.u, model.bonds.arrays, mine_state,
                             model.material.law(mine_hist), rows, 1, out,
                             model.workspace())  # fmt: skip
    b = model.bonds.arrays
    entries = np.concatenate([np.arange(b.indptr[i], b.indptr[i + 1]) for i in rows])
    np.testing.assert_array_equal(mine_state[entries], judged_state[entries])
    for key in judged_hist:
        np.testing.assert_array_equal(mine_hist[key][entries], judged_hist[key][entries])
    assert np.count_nonzero(judged_hist[MAX_STRETCH][entries])  # the case judged something
    force = evaluate_force(model, state.u, judged_state, judged_hist)
    np.testing.assert_array_equal(out, force[rows])


def test_z_columns_solve_the_base_matrix():
    model, dt = prepare(from_mapping(softening_notched_bar()))
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    path = solver.condensed
    assert path is not None
    path._rebase(state)
    mid = np.argsort(np.linalg.norm(model.lattice.points - [0.07, 0.0125], axis=1))[:3]
    path._extend(np.sort(mid))
    a = solver.linear.matrix  # the base's, on the free unknowns
    z = path.pool[:, : path.act.size]
    e = np.zeros_like(z)
    e[path.act, np.arange(path.act.size)] = 1.0
    np.testing.assert_allclose(a @ z, e, atol=1e-9)
    assert path.act.size == 3 * model.dim  # three particles in the bar's middle, all free


def test_condensed_and_full_paths_agree(paths):
    (hc, info), (hf, _) = paths["condensed"], paths["full"]
    assert info["condensed_unknowns"] > 0 and info["condensed_rebases"] == 1
    np.testing.assert_allclose(
        hc["gauge:cmod"], hf["gauge:cmod"], rtol=1e-9
    )  # the same gauge steps
    peak = np.max(np.abs(hf["drive_force"]))
    # both meet Eq. (19) to beta = 5e-7 of the load (schema.QuasiStatic.beta)
    assert np.max(np.abs(hc["drive_force"] - hf["drive_force"])) < 1e-5 * peak


def test_the_full_iteration_reports_no_condensed_counts():
    res = run_case(from_mapping(_bar(path_iteration="full", control={
        "type": "gauge", "gauge": "cmod", "increment": 1e-6, "max": 2e-6})), None)  # fmt: skip
    assert not any(k.startswith("condensed") for k in res.summary["solver_info"])


def test_a_case_it_cannot_take_goes_the_full_way(monkeypatch, paths):
    model, _ = prepare(from_mapping(_bar(linear_solver="amg-cg")))
    assert StaticSolve(model).condensed is None
    # a Z that may hold no column: the first step near softening goes the full way, and
    # so does the rest of the path
    monkeypatch.setattr(condensed, "CONDENSED_BYTES", 1)
    res = run_case(from_mapping(_bar()), None)
    hf = paths["full"][0]
    np.testing.assert_allclose(res.history["gauge:cmod"], hf["gauge:cmod"], rtol=1e-9)
    assert np.max(np.abs(res.history["drive_force"] - hf["drive_force"])) < 1e-5 * np.max(
        np.abs(hf["drive_force"])
    )
    assert res.summary["solver_info"]["condensed_unknowns"] == 0
