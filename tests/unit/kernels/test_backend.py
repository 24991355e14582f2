"""The backend switch (issue 15): every solver calls its kernels through the model's backend,
so a model built with another backend runs on it, and the Numba one gives the same bits
through the switch as before (the regression pins)."""

import dataclasses

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.kernels.backend import NUMBA, Backend
from perifrac.run import prepare, run_case
from tests.conftest import end_loaded_plate


def counting(calls: dict) -> Backend:
    """The Numba backend with every call counted in ``calls`` by kernel name."""

    def wrap(name):
        kernel = getattr(NUMBA, name)

        def counted(*args):
            calls[name] = calls.get(name, 0) + 1
            return kernel(*args)

        return counted

    return NUMBA._replace(name="counting", **{k: wrap(k) for k in NUMBA._fields[1:]})


@pytest.mark.parametrize(
    ("solver", "used"),
    [
        ({"type": "explicit", "steps": 20}, {"central_difference_steps"}),
        ({"type": "damped", "max_steps_per_increment": 400}, {"central_difference_steps"}),
        ({"type": "adr", "max_steps_per_increment": 400}, {"adr_steps"}),
        ({"type": "static", "linear_solver": "splu"}, {"internal_force", "break_bonds"}),
    ],
)
def test_every_solver_runs_on_the_models_backend(solver, used):
    case = from_mapping(end_loaded_plate(solver))
    reference = run_case(case)
    model, dt = prepare(case)
    calls: dict = {}
    swapped = dataclasses.replace(model, kernels=counting(calls))
    result = run_case(case, prepared=(swapped, dt))
    assert used <= set(calls), calls  # the solver's kernels went through the backend
    # the same kernels behind the switch: the same bits
    np.testing.assert_array_equal(result.state.u, reference.state.u)
    np.testing.assert_array_equal(result.state.bond_state, reference.state.bond_state)
