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
    # the 40 x 20 mm plate is longest along x: the cut is x = 20 mm; count it by brute force
    n = section_bonds(model)
    rows = model.bonds.rows()
    x = model.lattice.points[:, 0]
    brute = sum(1 for a, b in zip(rows, model.bonds.indices, strict=True) if x[a] < 0.02 < x[b])
    assert n == brute > 0
