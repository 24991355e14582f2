"""Pre-cracks whose tip lies on a line of particles (perifrac.build.cracks): the cut takes the
bonds through the tip, so the crack acts dx / 2 longer; perifrac warns and names a tip between
the lines."""

import warnings

import pytest

from perifrac.build.body import build_body
from perifrac.case import from_mapping
from perifrac.errors import CaseWarning
from tests.conftest import plate_case

#: plate_case's particles sit at odd millimetres (dx = 2 mm): y = 10 mm and x = 20 mm lie
#: between rows and columns, x = 21 mm on a column
BETWEEN, ON = 0.02, 0.021


def _plate(tip_x: float, dimension: str = "plane_stress") -> dict:
    data = plate_case(dimension)
    if dimension == "3d":
        crack = [[0.0, 0.01, 0.0], [tip_x, 0.01, 0.0], [0.0, 0.01, 0.016]]
    else:
        crack = [[0.0, 0.01], [tip_x, 0.01]]
    data["geometry"]["cracks"] = [{"points": crack}]
    return data


def _warnings(data: dict) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        build_body(from_mapping(data))
    return [str(w.message) for w in caught if issubclass(w.category, CaseWarning)]


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_a_tip_on_a_line_of_particles_is_named_with_a_tip_between_the_lines(dimension):
    (line,) = _warnings(_plate(ON, dimension))
    tip, back = (
        ("(0.021, 0.01)", "(0.02, 0.01)")
        if dimension == "plane_stress"
        else (
            "(0.021, 0.01, 0)",
            "(0.02, 0.01, 0)",
        )
    )
    assert line.startswith(f"geometry.cracks[0].points: the end {tip} lies on a line of")
    assert line.endswith(f"; 0.5 dx back along it, {back} lies between the lines")


def test_an_inner_first_point_on_a_line_is_warned_of_too():
    # a crack inside the body has two tips: here p0 at x = 19 mm lies on a column
    data = plate_case()
    data["geometry"]["cracks"] = [{"points": [[0.019, 0.01], [0.03, 0.01]]}]
    (line,) = _warnings(data)
    assert "the end (0.019, 0.01) lies" in line and "(0.02, 0.01) lies between" in line


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_a_tip_at_a_cells_corner_is_not_warned_of(dimension):
    # only diagonal bonds pass through a cell's corner: the tip the lattice holds
    assert _warnings(_plate(BETWEEN, dimension)) == []


def test_a_grown_tip_on_a_line_is_warned_of_as_a_cut_one():
    data = _plate(ON)
    data["geometry"]["cracks"][0]["tip"] = "grown"
    assert len(_warnings(data)) == 1


def test_the_senb_example_s_notch_lies_between_rows_and_one_at_half_depth_does_not():
    # examples/senb.yaml: a = 48 mm lies between rows at 4 and 2 mm; 50 mm lies on the row
    # y = 50 mm at 4 mm (rows at 2 + 4 k mm) and between rows at 2 mm
    from perifrac.case import load_case

    for dx in (0.004, 0.002):
        assert _warnings(load_case("examples/senb.yaml", [f"discretization.dx={dx}"])) == []
    half = "geometry.cracks[0].points=[[0.0, 0.0], [0.0, 0.05]]"
    assert len(_warnings(load_case("examples/senb.yaml", ["discretization.dx=0.004", half]))) == 1
    assert _warnings(load_case("examples/senb.yaml", ["discretization.dx=0.002", half])) == []
