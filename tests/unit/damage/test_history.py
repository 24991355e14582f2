"""A damage model's history (perifrac.damage.interface): its arrays as a state holds them,
copied and restored with the state (the critical-load search), written and put back by the
kept-field helpers (checkpoints), refused where a field is not per bond or per particle or not
float64, and the kernel parameters of a model that keeps one never built without it."""

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.damage.interface import (
    EMPTY_HISTORY,
    HistoryField,
    history_shapes,
    new_history,
    particle_fields,
)
from perifrac.damage.lammps import LIMITS, UNSET, LammpsRule
from perifrac.run import prepare
from perifrac.solvers.state import kept_arrays, put_kept, rest_fields
from perifrac.solvers.static import StaticState
from tests.conftest import plate_case


class _Params(NamedTuple):
    peak: np.ndarray


@dataclass(frozen=True)
class _Peak:
    """A damage model keeping one value per bond entry and one per particle."""

    name: str = "peak"
    fields: tuple = field(
        default=(
            HistoryField("peak_stretch", "bond", np.float64, 0.0),
            HistoryField("peak_particle", "particle", np.float64, -1.0),
        )
    )
    critical_stretch: float = np.inf
    after_step = None

    def kernel_params(self, history):
        return _Params(history["peak_stretch"])


def test_new_history_has_each_fields_shape_and_initial_value():
    history = new_history(_Peak(), n=5, entries=12)
    assert history["peak_stretch"].shape == (12,) and np.all(history["peak_stretch"] == 0.0)
    assert history["peak_particle"].shape == (5,) and np.all(history["peak_particle"] == -1.0)
    assert history_shapes(_Peak(), 5, 12) == {"peak_stretch": (12,), "peak_particle": (5,)}
    assert particle_fields(_Peak()) == ("peak_particle",)
    lammps = new_history(LammpsRule(5.0e-4), n=3, entries=8)
    assert list(lammps) == [LIMITS] and np.all(lammps[LIMITS] == UNSET)


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (HistoryField("x", "edge", np.float64, 0.0), "per must be one of"),
        (HistoryField("x", "bond", np.int32, 0), "dtype must be float64"),
    ],
)
def test_a_field_of_another_kind_is_refused(bad, message):
    with pytest.raises(ValueError, match=message):
        new_history(_Peak(fields=(bad,)), n=2, entries=2)


def test_a_model_with_history_needs_the_states():
    with pytest.raises(KeyError, match="come from a solver's state"):
        _Peak().kernel_params(EMPTY_HISTORY)


def _state(model):
    fields = rest_fields(model, 1.0e-7)
    fields["history"] = new_history(_Peak(), model.n, model.bonds.n_entries)
    return StaticState(**fields)


def test_the_state_copies_restores_and_keeps_its_history():
    model, _ = prepare(from_mapping(plate_case(solver={"type": "static"})))
    state = _state(model)
    saved = state.copy()
    state.history["peak_stretch"][:] = 2.0e-4
    state.history["peak_particle"][3] = 7.0
    assert np.all(saved.history["peak_stretch"] == 0.0)  # a copy, not a view
    arrays = {k: v.copy() for k, v in kept_arrays(state, prefix="saved_").items()}
    assert {"saved_peak_stretch", "saved_peak_particle"} <= set(arrays)
    state.restore(saved)  # the search's roll-back
    assert np.all(state.history["peak_stretch"] == 0.0) and state.history["peak_particle"][3] == -1
    put_kept(state, arrays, prefix="saved_")  # a checkpoint put back
    assert np.all(state.history["peak_stretch"] == 2.0e-4)
    assert state.history["peak_particle"][3] == 7.0
