"""Regions built from primitives: points inside and outside, the boundary rule, operations,
the region lattice against the box lattice, and the polygon checks."""

import numpy as np
import pytest

from perifrac.geometry.lattice import BOUNDARY_TOLERANCE, build_lattice, build_region_lattice
from perifrac.geometry.shapes import (
    BallShape,
    BoxShape,
    CylinderShape,
    DifferenceShape,
    ExtrusionShape,
    IntersectionShape,
    PolygonShape,
    UnionShape,
    boundary_segments,
    polygon_crossing,
    segment_distance,
)

TOL = 1e-9  # a boundary band far below the spacing of the probe points, m
SQUARE = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))  # the unit square, m
# the L of the tests: [0, 2] x [0, 1] with [0, 1] x [1, 2] on top, counter-clockwise, m
L_VERTICES = ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0))


def _contains(shape, points, closed=True):
    return shape.contains(np.asarray(points, dtype=float), TOL, closed).tolist()


def test_box_inside_outside_and_its_boundary():
    box = BoxShape((0.0, 0.0), (1.0, 2.0))
    pts = [[0.5, 1.0], [1.5, 1.0], [1.0, 1.0], [0.0, 0.0], [0.5, -1e-12], [0.5, 2.0 + 1e-6]]
    # inside, outside, on a face, on a corner, within the band, beyond it
    assert _contains(box, pts) == [True, False, True, True, True, False]
    assert _contains(box, pts, closed=False) == [True, False, False, False, False, False]


@pytest.mark.parametrize("vertices", [SQUARE, SQUARE[::-1]], ids=["ccw", "cw"])
def test_polygon_inside_outside_and_its_boundary_in_either_orientation(vertices):
    poly = PolygonShape(vertices)
    pts = [[0.5, 0.5], [1.5, 0.5], [1.0, 0.3], [0.0, 0.0], [0.5, 1.0 + 1e-12], [-1e-6, 0.5]]
    assert _contains(poly, pts) == [True, False, True, True, True, False]
    assert _contains(poly, pts, closed=False) == [True, False, False, False, False, False]


def test_l_polygon_excludes_its_notch():
    poly = PolygonShape(L_VERTICES)
    assert _contains(poly, [[0.5, 1.5], [1.5, 0.5], [1.5, 1.5], [1.0, 1.5]]) == [
        True,
        True,
        False,
        True,  # on the re-entrant edge x = 1
    ]


def test_circle_sphere_and_their_boundary():
    circle = BallShape((0.0, 0.0), 1.0)
    assert _contains(circle, [[0.0, 0.99], [0.0, 1.0], [0.8, 0.8]]) == [True, True, False]
    assert _contains(circle, [[0.0, 1.0]], closed=False) == [False]
    sphere = BallShape((0.0, 0.0, 0.0), 1.0)
    assert _contains(sphere, [[0.5, 0.5, 0.5], [0.6, 0.6, 0.6]]) == [True, False]
    lo, hi = sphere.bounds()
    assert lo.tolist() == [-1.0] * 3 and hi.tolist() == [1.0] * 3


def test_cylinder_is_finite_along_its_axis():
    cyl = CylinderShape((0.0, 0.0, 0.0), 1.0, "y", 2.0)
    pts = [[0.5, 0.9, 0.5], [0.5, 1.1, 0.5], [0.8, 0.0, 0.8], [1.0, 1.0, 0.0]]
    assert _contains(cyl, pts) == [True, False, False, True]  # the last on the rim
    lo, hi = cyl.bounds()
    assert lo.tolist() == [-1.0, -1.0, -1.0] and hi.tolist() == [1.0, 1.0, 1.0]


def test_extrusion_is_the_polygon_times_its_z_range():
    prism = ExtrusionShape(PolygonShape(L_VERTICES), (0.0, 0.5))
    pts = [[0.5, 1.5, 0.25], [1.5, 1.5, 0.25], [0.5, 1.5, 0.6], [0.5, 1.5, 0.5]]
    assert _contains(prism, pts) == [True, False, False, True]
    assert prism.bounds()[1].tolist() == [2.0, 2.0, 0.5]


def test_union_intersection_difference():
    a = BoxShape((0.0, 0.0), (2.0, 1.0))
    b = BoxShape((1.0, 0.0), (3.0, 1.0))
    pts = [[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5]]
    assert _contains(UnionShape((a, b)), pts) == [True, True, True, False]
    assert _contains(IntersectionShape((a, b)), pts) == [False, True, False, False]
    assert _contains(DifferenceShape((a, b)), pts) == [True, False, False, False]
    assert UnionShape((a, b)).bounds()[1].tolist() == [3.0, 1.0]
    assert IntersectionShape((a, b)).bounds()[0].tolist() == [1.0, 0.0]


def test_a_difference_keeps_the_subtracted_boundary_and_its_interior_drops_it():
    # the closed difference removes only the interior of what it subtracts (as holes do)
    diff = DifferenceShape((BoxShape((0.0, 0.0), (2.0, 1.0)), BoxShape((1.0, 0.0), (3.0, 1.0))))
    assert _contains(diff, [[1.0, 0.5]]) == [True]
    assert _contains(diff, [[1.0, 0.5]], closed=False) == [False]


def test_l_from_polygon_union_and_difference_hold_the_same_points():
    poly = PolygonShape(L_VERTICES)
    union = UnionShape((BoxShape((0.0, 0.0), (2.0, 1.0)), BoxShape((0.0, 1.0), (1.0, 2.0))))
    diff = DifferenceShape((BoxShape((0.0, 0.0), (2.0, 2.0)), BoxShape((1.0, 1.0), (2.0, 2.0))))
    # a grid that hits the edges, the re-entrant corner and the notch (spacing 0.125 m)
    g = np.linspace(-0.25, 2.25, 21)
    pts = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    expected = poly.contains(pts, TOL)
    assert np.array_equal(union.contains(pts, TOL), expected)
    assert np.array_equal(diff.contains(pts, TOL), expected)


def test_region_lattice_of_a_box_is_the_box_lattice_bit_for_bit():
    dx = 0.001  # 40 x 20 cells
    origin, size = np.array([0.01, -0.02]), np.array([0.04, 0.02])
    options = {"fictitious_sides": ("left", "bottom"), "fictitious_layers": 3}
    box = build_lattice(origin, size, dx, **options)
    corners = origin + np.array([[0.0, 0.0], [size[0], 0.0], size, [0.0, size[1]]])
    for shape in (
        BoxShape(tuple(origin), tuple(origin + size)),
        PolygonShape(tuple(map(tuple, corners))),
    ):
        region = build_region_lattice(shape, dx, **options)
        assert np.array_equal(region.points, box.points)
        assert region.fictitious.keys() == box.fictitious.keys()
        for side, mask in box.fictitious.items():
            assert np.array_equal(region.fictitious[side], mask)


def test_region_lattice_of_a_circle_and_its_fictitious_layer():
    dx = 0.1  # 20 cells across the diameter of 2 m
    lat = build_region_lattice(
        BallShape((0.0, 0.0), 1.0), dx, fictitious_sides=("left",), fictitious_layers=3
    )
    body = lat.physical_mask()
    assert np.all(np.linalg.norm(lat.points[body], axis=1) <= 1.0 + BOUNDARY_TOLERANCE * dx)
    # the first column (x = -0.95) holds the sites with |y| <= sqrt(1 - 0.95^2) = 0.312: 6 of
    # them; the fictitious layer repeats that column three times outside x = -1
    first = np.isclose(lat.points[:, 0], -0.95)
    assert first.sum() == 6
    assert lat.fictitious["left"].sum() == 3 * 6
    assert np.all(lat.points[lat.fictitious["left"], 0] < -1.0)


def test_polygon_crossing_finds_a_bow_tie_and_passes_simple_polygons():
    assert polygon_crossing(np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)) == (0, 2)
    assert polygon_crossing(np.array(L_VERTICES)) is None
    assert polygon_crossing(np.array(SQUARE)) is None
    # a vertex touching a non-adjacent edge, and an edge folding back on its neighbour
    assert polygon_crossing(np.array([[0, 0], [2, 0], [1, 0], [1, 1]], float)) is not None
    assert polygon_crossing(np.array([[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]], float)) is not None


def test_segment_distance():
    x = np.array([[0.5, 1.0], [-1.0, 0.0], [3.0, 4.0 + 0.0]])
    d = segment_distance(x, np.array([0.0, 0.0]), np.array([1.0, 0.0]))
    assert d.tolist() == pytest.approx([1.0, 1.0, np.hypot(2.0, 4.0)])


def test_boundary_segments_of_the_l_leave_out_the_inner_edges():
    union = UnionShape((BoxShape((0.0, 0.0), (2.0, 1.0)), BoxShape((0.0, 1.0), (1.0, 2.0))))
    seg = boundary_segments(union, 0.25)
    length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum()
    assert length == pytest.approx(8.0)  # the L's perimeter: 2 + 1 + 1 + 1 + 1 + 2 m


def test_boxes_that_only_touch_have_an_empty_intersection():
    touch = IntersectionShape((BoxShape((0.0, 0.0), (1.0, 1.0)), BoxShape((1.0, 0.0), (2.0, 1.0))))
    assert _contains(touch, [[1.0, 0.5], [1.0, 0.0]]) == [False, False]
