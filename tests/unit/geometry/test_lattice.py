"""Lattices, sets, holes and fictitious layers."""

import numpy as np
import pytest

from perifrac.geometry.lattice import Hole, build_lattice, cells_along
from perifrac.geometry.regions import nearest_particles, select_boundary, select_box


def test_cell_centres_and_count():
    lat = build_lattice(np.zeros(2), np.array([0.01, 0.004]), 0.001)
    assert lat.n == 10 * 4
    assert lat.points[:, 0].min() == pytest.approx(0.0005)
    assert lat.points[:, 1].max() == pytest.approx(0.0035)
    # x varies fastest
    assert lat.points[1, 0] > lat.points[0, 0] and lat.points[1, 1] == lat.points[0, 1]


def test_whole_number_of_cells_required():
    assert cells_along(1.0, 0.004) == 250
    with pytest.raises(ValueError):
        cells_along(1.0, 0.003)


def test_fictitious_layer_outside_the_body():
    lat = build_lattice(
        np.zeros(2),
        np.array([0.01, 0.004]),
        0.001,
        fictitious_sides=("left",),
        fictitious_layers=3,
    )
    assert lat.n == 13 * 4
    fict = lat.fictitious["left"]
    assert fict.sum() == 3 * 4
    assert np.all(lat.points[fict, 0] < 0.0)
    # boundary layers belong to the body only
    left = select_boundary(lat, "left")
    assert left.sum() == 4 and np.all(lat.points[left, 0] == pytest.approx(0.0005))


def test_3d_box_and_spherical_hole():
    lat = build_lattice(
        np.zeros(3),
        np.array([0.01, 0.01, 0.01]),
        0.001,
        holes=(Hole((0.005, 0.005, 0.005), 0.002),),
    )
    r = np.linalg.norm(lat.points - 0.005, axis=1)
    assert r.min() >= 0.002
    assert lat.n < 1000


def test_cylindrical_hole_ignores_its_axis():
    hole = Hole((0.005, 0.005, 0.0), 0.002, axis="z")
    pts = np.array([[0.005, 0.005, 0.009], [0.009, 0.005, 0.0]])
    assert hole.contains(pts).tolist() == [True, False]


def test_sets_by_box_and_nearest():
    lat = build_lattice(np.zeros(2), np.array([0.01, 0.004]), 0.001)
    box = select_box(lat, np.array([0.0, 0.0]), np.array([0.002, 0.004]))
    assert box.sum() == 2 * 4
    # a point midway between two particles gets both
    mid = nearest_particles(lat, np.array([0.01, 0.002]))
    assert mid.size == 2
