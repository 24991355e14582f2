"""Small cases for the robustness tests: fast, with bonds breaking."""

import pytest

from tests.conftest import PAPER_MATERIAL


def notched_bar(solver: dict, dx: float = 0.002, ux: float | None = None) -> dict:
    """The notched bar of the breaking test: left end clamped, right end pulled by ``ux``
    (default: 3e-4 m for explicit dynamics, 2e-5 m per unit load factor for the others)."""
    if ux is None:
        ux = 3.0e-4 if solver["type"] == "explicit" else 2.0e-5
    return {
        "name": "bar",
        "geometry": {"size": [0.1, 0.02], "cracks": [{"points": [[0.05, 0.02], [0.05, 0.01]]}]},
        "discretization": {"dx": dx},
        "material": dict(PAPER_MATERIAL, critical_stretch={"source": "value", "value": 1.0e-3}),
        "sets": {
            "left_end": {"boundary": "left", "layers": 3},
            "right_end": {"boundary": "right", "layers": 3},
        },
        "boundary_conditions": [
            {"type": "displacement", "set": "left_end", "ux": 0.0, "uy": 0.0},
            {"type": "displacement", "set": "right_end", "ux": ux, "uy": 0.0},
        ],
        "solver": solver,
        "output": {"vtk_frames": 3, "plots": False},
    }


EXPLICIT = {
    "type": "explicit",
    "duration": 2.5e-3,
    "load_factor": {"type": "ramp", "duration": 2.0e-3},
}
# near-critical damping for the 0.1 m bar (2 rho pi c / (2 L), c = 3028 m/s): fast relaxation
DAMPED = {"type": "damped", "damping": 2.0e8, "beta": 1e-4, "increments": 4, "check_interval": 50}
ADR = {"type": "adr", "beta": 1e-4, "increments": 4, "check_interval": 50}
# displacement control: the crack grows stably, the search runs to max
SEARCH = {
    "type": "damped",
    "damping": 2.0e8,
    "beta": 1e-4,
    "check_interval": 50,
    "load_control": {"coarse": 0.5, "fine": 0.1, "max": 1.2},
}
# force control (a traction on the right end, below): the crack runs away, then dynamics
SEARCH_FORCE = {
    "type": "adr",
    "beta": 1e-4,
    "check_interval": 50,
    "load_control": {"coarse": 2.0, "fine": 0.5, "max": 40.0},
    "post_failure": {"duration": 2.0e-5, "snapshots": [1.0e-5]},
}


def pulled_bar(solver: dict) -> dict:
    """The notched bar under a traction of 1 MPa per unit load factor on its right end."""
    data = notched_bar(solver)
    data["boundary_conditions"][1] = {
        "type": "traction",
        "boundary": "right",
        "traction": [1.0e6, 0.0],
    }
    return data


@pytest.fixture
def bar():
    return notched_bar
