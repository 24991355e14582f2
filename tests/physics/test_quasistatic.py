"""The three quasi-static solvers reach the same equilibrium, and the critical-load search."""

import numba
import numpy as np
import pytest

from tests.conftest import EXAMPLE, run_example, two_threads

FAILURE = "examples/cantilever_failure.yaml"


@pytest.mark.parametrize("solver", ["adr", "static"])
def test_solvers_agree_with_damped(cantilever_damped, solver):
    damped, _ = cantilever_damped
    other = run_example(EXAMPLE, ["discretization.dx=0.01", f"solver={{type: {solver}}}"])
    assert other.summary["status"] == "completed"
    assert other.summary["residual"] <= 5e-7  # paper Eq. (19), beta = 5e-7
    tip = other.summary["probes"]["tip"]["uy"]
    ref = damped.summary["probes"]["tip"]["uy"]
    assert tip == pytest.approx(ref, rel=1e-3)  # quasi-static issue: within 0.1 %


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["damped", "adr"])
def test_solvers_agree_at_5mm(solver):
    ref = run_example(EXAMPLE, ["discretization.dx=0.005", "solver={type: static}"])
    other = run_example(EXAMPLE, ["discretization.dx=0.005", f"solver={{type: {solver}}}"])
    assert other.summary["probes"]["tip"]["uy"] == pytest.approx(
        ref.summary["probes"]["tip"]["uy"], rel=1e-3
    )  # quasi-static issue: within 0.1 %


def _failure(threads, solver="static", dx=0.02):
    top = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        return run_example(
            FAILURE,
            [f"discretization.dx={dx}", f"solver.type={solver}", "solver.post_failure=null"],
        )
    finally:
        numba.set_num_threads(top)


def test_critical_load_search_static():
    s = _failure(numba.get_num_threads()).summary  # as many threads as the suite runs with
    cl = s["critical_load"]
    assert cl["unit"] == "N"
    assert cl["value"] is not None
    assert cl["first_damage"] <= cl["value"]
    assert cl["last_stable"] < cl["value"]
    # fine increments of 0.1 kN after the first damage: the failing load is one step on
    assert cl["value"] - cl["last_stable"] == pytest.approx(100.0)
    assert cl["failure_rule"]
    # where the first bonds broke: the top of the clamp, where beam theory puts the largest
    # tension (paper section 4.1); within one horizon (3 dx = 60 mm) of (0, H)
    region = cl["first_damage_region"]
    assert region["particles"] >= 1
    assert region["centroid"][0] < 0.06 and region["centroid"][1] > 0.2 - 0.06


@two_threads
@pytest.mark.parametrize("solver", ["static", "adr"])
def test_critical_load_search_thread_independent(solver):
    one, two = (_failure(t, solver) for t in (1, 2))
    assert two.summary["critical_load"] == one.summary["critical_load"]
    assert np.array_equal(two.state.bond_state, one.state.bond_state)
