"""Loads on named sets: a traction on part of a side or on a set, a force on any set, and
velocity conditions as arrays."""

import numpy as np

from tests.conftest import plate_case

DX = 0.002  # m: plate_case's spacing


def _plate(bcs, sets):
    data = plate_case()
    data["sets"] = sets
    data["boundary_conditions"] = bcs
    return data


def _total(model):
    return model.conditions.b_load.sum(axis=0) * model.volume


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
