"""Loads on named sets: a traction on part of a side or on a set, a force on any set, and
velocity conditions as arrays."""

import numpy as np
import pytest

from perifrac.errors import CaseError
from tests.conftest import plate_case

TRACTION = 2.0e6  # Pa: any value; the sums are linear in it
DX = 0.002  # m: plate_case's spacing


def _plate(bcs, sets):
    data = plate_case()
    data["sets"] = sets
    data["boundary_conditions"] = bcs
    return data


def _total(model):
    return model.conditions.b_load.sum(axis=0) * model.volume


def test_a_traction_on_part_of_a_side_loads_only_that_part(build):
    # the top side's particles with 9.5 mm <= x <= 20.5 mm: the five cell centres x = 11, 13,
    # ..., 19 mm of the 2 mm lattice
    patch = {"box": {"lower": [0.0095, 0.0], "upper": [0.0205, 0.02]}}
    bc = {"type": "traction", "boundary": "top", "set": "patch", "traction": [0.0, -TRACTION]}
    model = build(_plate([bc], {"patch": patch}))
    loaded = np.any(model.conditions.b_load != 0.0, axis=1)
    pts = model.lattice.points[loaded]
    assert loaded.sum() == 5 and np.allclose(pts[:, 1], 0.019)
    # each particle carries traction x dx x t (t = 1 m): the patch is 5 dx long
    assert np.allclose(_total(model), [0.0, -TRACTION * 5 * DX], rtol=1e-12)


def test_a_traction_on_a_set_alone_takes_the_set_as_the_layer(build):
    rim = {"box": {"lower": [0.0, 0.009], "upper": [0.0041, 0.011]}}  # one row, three columns
    bc = {"type": "traction", "set": "rim", "traction": [TRACTION, 0.0]}
    model = build(_plate([bc], {"rim": rim}))
    n = int(model.sets["rim"].sum())
    assert np.allclose(_total(model), [TRACTION * n * DX, 0.0], rtol=1e-12)


def test_a_traction_needs_a_place_and_a_side_and_set_that_meet():
    from perifrac.case import from_mapping

    with pytest.raises(CaseError, match="boundary, set"):
        from_mapping(_plate([{"type": "traction", "traction": [1.0, 0.0]}], {}))


def test_a_side_and_a_set_that_share_nothing_are_refused(build):
    low = {"box": {"lower": [0.0, 0.0], "upper": [0.04, 0.005]}}
    bc = {"type": "traction", "boundary": "top", "set": "low", "traction": [1.0, 0.0]}
    with pytest.raises(CaseError, match="shares no particle"):
        build(_plate([bc], {"low": low}))


def test_a_force_on_any_set_sums_to_its_total(build):
    spot = {"near": {"point": [0.02, 0.01], "radius": 0.003}}
    bc = {"type": "force", "set": "spot", "total": [0.0, 500.0]}
    model = build(_plate([bc], {"spot": spot}))
    assert np.allclose(_total(model), [0.0, 500.0], rtol=1e-12)


def test_velocity_conditions_are_rates_in_explicit_and_folded_in_quasi_static(build):
    end = {"boundary": "right"}
    bc = {"type": "velocity", "set": "end", "vy": 0.3}
    model = build(_plate([bc], {"end": end}))
    c = model.conditions
    assert np.all(c.u_fix_rate[model.sets["end"], 1] == 0.3) and not c.u_fix_load.any()
    assert np.all(c.fixed[model.sets["end"]] == [0, 1]) and "end" in c.supports
    data = _plate([bc], {"end": end})
    data["solver"] = {"type": "adr"}
    c = build(data).conditions
    assert not c.u_fix_rate.any() and np.all(c.u_fix_load[model.sets["end"], 1] == 0.3)
