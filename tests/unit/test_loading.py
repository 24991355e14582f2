"""Load references and the runaway bound of the critical-load search."""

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
