"""Load references and the runaway bound of the critical-load search."""

import re

import pytest

from perifrac.loading import load_reference, section_bonds
from tests.conftest import plate_case


def test_reference_traction_force_displacement(build):
    data = plate_case()
    data["sets"] = {"end": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": [0.0, 2.0e5]}
    ]
    assert load_reference(build(data)) == (2.0e5, "Pa")
    data["boundary_conditions"] = [{"type": "force", "set": "end", "total": [30.0, -40.0]}]
    assert load_reference(build(data)) == (pytest.approx(50.0), "N")
    data["boundary_conditions"] = [{"type": "displacement", "set": "end", "ux": -1e-4}]
    assert load_reference(build(data)) == (1e-4, "m")


def test_reference_override(build):
    data = plate_case()
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": [0.0, 1.0e6]}
    ]
    data["solver"] = {
        "type": "static",
        "load_control": {"coarse": 0.1, "fine": 0.01, "max": 2.0, "reference": 1.0, "unit": "MPa"},
    }
    assert load_reference(build(data)) == (1.0, "MPa")


def test_section_bonds_counts_a_cut(build):
    model = build(plate_case())
    # the 40 x 20 mm plate at dx = 2 mm is 20 x 10 particles; the cut x = 20 mm has 10
    # columns on each side. A bond of lattice offset (p, q), p >= 1, p^2 + q^2 <= m^2 = 9,
    # crosses it from p columns in each of the 10 - |q| rows where both ends are inside
    expected = sum(
        p * (10 - abs(q)) for p in range(1, 4) for q in range(-3, 4) if p * p + q * q <= 9
    )
    assert expected == 162  # 44 bonds of p = 1, 2 x 44 of p = 2, 3 x 10 of p = 3
    assert section_bonds(model) == expected


@pytest.mark.parametrize(
    "solver",
    [
        {"type": "static", "load_control": {"coarse": 0.5, "fine": 0.1, "max": 1.2}},
        {
            "type": "damped",
            # near-critical damping of the 0.1 m bar (tests/robustness/conftest.py)
            "damping": 2.0e8,
            "beta": 1e-4,
            "check_interval": 50,
            "load_control": {"coarse": 0.5, "fine": 0.1, "max": 1.2},
        },
    ],
    ids=["static", "damped"],
)
def test_search_shows_load_broken_bonds_and_work(solver, monkeypatch, capsys):
    """Issue 20: a critical-load search shows, within a load, the current load, the broken
    bonds and the solver's work (solves or steps) on its progress bar."""
    from perifrac.case import Case
    from perifrac.run import progress, run_case
    from tests.robustness.conftest import notched_bar

    monkeypatch.setattr(progress, "BAR_DELAY", 0.0)  # show at once, and every status
    monkeypatch.setattr(progress, "STATUS_INTERVAL", 0.0)
    monkeypatch.setattr(progress, "_terminal", lambda: True)  # the bar is a terminal's
    # the right end pulled by 5e-5 m per unit load factor: the notch cracks below 1.2
    result = run_case(Case.model_validate(notched_bar(solver, ux=5.0e-5)), quiet=False)
    err = capsys.readouterr().err
    broken = result.summary["broken_bonds"]
    assert broken > 0  # the bar cracks within the search
    work = "solves" if solver["type"] == "static" else "steps"
    statuses = re.findall(rf"load ([0-9.e+-]+) m, (\d+) broken bonds, (\d+) {work}", err)
    assert statuses, err[-2000:]
    loads = [float(s[0]) for s in statuses]
    counts = [int(s[1]) for s in statuses]
    # the load is the right end's displacement, up to load_control.max = 1.2 of 5e-5 m
    assert 0.0 < max(loads) <= 1.2 * 5.0e-5 * (1 + 1e-9)
    # statuses come within loads: some show bonds broken, none more than the run's final
    # count (the search's returns to a stable state can lower the count between them)
    assert 0 < max(counts) <= broken
