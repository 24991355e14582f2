"""The event-by-event predictor of a softening path (perifrac.solvers.events, issue 30): its
condensed tangent against a direct solve of the assembled tangent, and its path against the
full iteration's on the same case.

- W and u' after a chain of Woodbury updates and a bordering equal those made anew from the
  weights, and u' equals the rate of the active unknowns from a sparse solve of the assembled
  tangent K0 + D on every free unknown (scipy's splu: no code of the predictor);
- the notched bar's path (tests.conftest.softening_notched_bar) under ``path_iteration:
  events`` at the case's steps and at a quarter of them lies within 3e-5 of the peak of the
  full path at an eighth of them (the full one judges the bonds' history at the steps' ends,
  the events follow it along the path, so their step hardly matters), and its energy
  balances to 1 %.
"""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from perifrac.case import from_mapping
from perifrac.run import prepare, run_case
from perifrac.solvers.static import StaticSolve
from tests.conftest import PATH_STEP, softening_notched_bar


def _bar(**solver) -> dict:
    case = softening_notched_bar()
    case["solver"] |= solver
    return case


def _predictor():
    model, dt = prepare(from_mapping(_bar(path_iteration="events")))
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    path, events = solver.condensed, solver.events
    assert events is not None
    path._rebase(state)
    return model, solver, state, path, events


def _middle(model, count: int) -> np.ndarray:
    """The ``count`` particles nearest the notch tip, sorted."""
    tip = np.array([0.075, 0.006])
    return np.sort(np.argsort(np.linalg.norm(model.lattice.points - tip, axis=1))[:count])


def _inner_entries(model, path) -> np.ndarray:
    """The bond entries with both ends active (the ones the predictor may change)."""
    rows = path.rows
    active = np.zeros(model.n, bool)
    active[path.order] = True
    return np.flatnonzero(active[rows] & active[model.bonds.indices])


def _direct_rate(model, solver, path, events) -> np.ndarray:
    """u' on the active unknowns from splu of K0 + D on every free unknown: K u' = the
    load's, the drive moved by its pattern."""
    change = events.weights - path.base
    k = solver._change_matrix(path.base) + solver._change_matrix(change)
    k = k.tocsr()
    free = solver.free
    c = model.conditions
    drive = np.where(c.fixed.astype(bool), c.u_fix_load, 0.0).reshape(-1)
    rhs = c.b_load.reshape(-1)[free] - k[free] @ drive
    u = spla.splu(k[free][:, free].tocsc()).solve(rhs)
    return u[path.act]


def test_woodbury_updates_and_a_bordering_give_the_tangent_of_the_weights():
    model, solver, state, path, events = _predictor()
    path._extend(_middle(model, 40))
    path.space = path._space(np.zeros(0, dtype=np.int64))
    events.sync()
    rng = np.random.default_rng(7)
    inner = _inner_entries(model, path)
    # softening (negative), secant and broken weights, in groups as events come
    for group in np.array_split(rng.permutation(inner)[:40], 20):
        events._update(group, rng.choice([-0.3, 0.4, 0.0], size=group.size))
    assert events.r > 0  # pending updates beside W
    # the set grows: W bordered, then more updates on the grown set
    path._extend(_middle(model, 52))
    path.space = path._space(np.zeros(0, dtype=np.int64))
    events.sync()
    assert events.q == path.act.size
    inner = _inner_entries(model, path)
    group = rng.permutation(inner)[:2]
    events._update(group, np.full(group.size, -0.2))
    w = events._w_times(np.eye(events.q))
    up = events.up.copy()
    np.testing.assert_allclose(up, _direct_rate(model, solver, path, events), rtol=1e-8,
                               atol=1e-12 * np.abs(up).max())  # fmt: skip
    events._rebuild()
    np.testing.assert_allclose(w, events.W, rtol=1e-7, atol=1e-9 * np.abs(w).max())
    np.testing.assert_allclose(up, events.up, rtol=1e-7, atol=1e-12 * np.abs(up).max())


@pytest.fixture(scope="module")
def paths():
    """The bar's history under the events at the case's step and a quarter of it, and the
    full iteration's at both and at an eighth (the reference)."""

    def run(kind, fraction):
        control = softening_notched_bar()["solver"]["control"] | {
            "increment": PATH_STEP * fraction
        }
        return run_case(from_mapping(_bar(path_iteration=kind, control=control)), None)

    out = {(kind, f): run(kind, f) for kind in ("events", "full") for f in (1.0, 0.25)}
    out[("full", 0.125)] = run("full", 0.125)
    return out


def test_the_events_path_lies_as_near_the_fine_path_as_the_full_one(paths):
    fine = paths[("full", 0.125)].history
    peak = np.max(np.abs(fine["drive_force"]))

    def gap(key):
        h = paths[key].history
        on = np.interp(h["gauge:cmod"], fine["gauge:cmod"], fine["drive_force"])
        return np.max(np.abs(h["drive_force"] - on)) / peak

    # measured: the events 2.1e-5 and 2.2e-5 of the peak at the case's step and a quarter
    # of it (they follow each bond's history along the path, so the step hardly matters);
    # the full iteration 7.8e-5 and 1.6e-5 (it judges the bonds at the steps' ends)
    assert gap(("events", 1.0)) < 3e-5 and gap(("events", 0.25)) < 3e-5
    assert gap(("events", 1.0)) < 0.5 * gap(("full", 1.0))


def test_the_events_path_balances_its_energy_and_keeps_its_damage(paths):
    res = paths[("events", 1.0)]
    h = res.history
    assert res.summary["status"] == "completed"
    assert np.all(np.diff(h["dissipated_energy"]) >= 0.0)
    stored = h["strain_energy"] + h["dissipated_energy"]
    np.testing.assert_allclose(stored[1:], h["external_work"][1:], rtol=0.01)
    assert np.all(np.diff(h["max_damage"]) >= 0.0)
    # every step in one: the predictor's steps never halve, and no corrector failed
    assert res.state.extra["path"]["steps"] == paths[("full", 1.0)].state.extra["path"]["steps"]
    info = res.summary["solver_info"]
    assert info["event_fallbacks"] == 0 and info["event_updates"] > 0
