"""A velocity condition: explicit dynamics moves the set by v Lambda(t) within round-off
(issue 18's must-show), quasi-static solvers take it as a displacement rate."""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from tests.conftest import plate_case

V = 0.5  # m/s: the bar's end speed, about 2e-4 of the wave speed sqrt(E / rho) = 3028 m/s
STEPS = 400


def _bar(load_factor=None, **solver):
    data = plate_case(solver={"type": "explicit", "steps": STEPS, **solver})
    data["sets"] = {"end": {"boundary": "right"}}
    data["boundary_conditions"] = [{"type": "velocity", "set": "end", "vx": V}]
    data["probes"] = [{"name": "tip", "point": [0.04, 0.01]}]
    data["output"] = {"vtk": False, "plots": False, "history_every": 100}
    if load_factor is not None:
        data["solver"]["load_factor"] = load_factor
    return data


def _end(result):
    m = result.model
    return result.state.u[m.sets["end"]], result.state.time


def test_a_free_bars_end_moves_by_v_t_within_round_off():
    result = run_case(from_mapping(_bar()), None)
    u, t = _end(result)
    # u = v Lambda(t_n), Lambda = n dt exactly at lambda = 1: one rounding of the product
    assert np.all(np.abs(u[:, 0] - V * t) <= 2 * np.finfo(float).eps * V * t)
    assert result.model.conditions.fixed[result.model.sets["end"], 1].sum() == 0
    rows = result.history
    assert "reaction_end_x" in rows  # the driven set is a support
    # the rest of the bar follows: the wave has crossed it 400 steps in
    assert np.all(result.state.u[:, 0] >= -1e-12)


def test_a_ramped_velocity_integrates_the_ramp():
    # lambda = t / T: u = v t^2 / (2 T)
    result = run_case(from_mapping(_bar({"type": "ramp", "duration": 1.0e-4})), None)
    u, t = _end(result)
    want = V * min(t, 1.0e-4) ** 2 / (2 * 1.0e-4) + V * max(t - 1.0e-4, 0.0)
    assert np.allclose(u[:, 0], want, rtol=1e-13, atol=0.0)


def test_quasi_static_velocity_is_a_rate_over_the_pseudo_time():
    # pseudo-time 1 s per unit load factor: at lambda = 1 the end is at v x 1 s
    data = _bar()
    data["solver"] = {"type": "static", "increments": 2}
    data["sets"]["start"] = {"boundary": "left"}
    data["boundary_conditions"].append({"type": "displacement", "set": "start", "ux": 0.0,
                                        "uy": 0.0, "scale": "none"})  # fmt: skip
    data["boundary_conditions"][0]["vx"] = 1.0e-6  # m/s: 1 um at lambda = 1, elastic
    result = run_case(from_mapping(data), None)
    u, _ = _end(result)
    assert np.all(u[:, 0] == 1.0e-6)
    assert result.history["reaction_end_x"][-1] > 0.0  # the bar pulls back on its end


def test_a_velocity_needs_a_component_and_a_3d_vz():
    data = _bar()
    data["boundary_conditions"] = [{"type": "velocity", "set": "end"}]
    with pytest.raises(CaseError, match="vx, vy, vz"):
        from_mapping(data)
    data["boundary_conditions"] = [{"type": "velocity", "set": "end", "vz": 1.0}]
    from perifrac.build import build_model

    with pytest.raises(CaseError, match="vz"):
        build_model(from_mapping(data))
