"""Perturbed lattices: reproducible for a seed, different for another, offsets bounded by
EPS dx per axis, particles and boundary layers kept."""

import numpy as np
import pytest

from perifrac.build import build_body
from perifrac.case import from_mapping
from perifrac.geometry.lattice import build_lattice, perturb
from tests.conftest import plate_case

EPS = 0.45  # near the bound 1/2 (schema.Geometry.perturbation), the hardest allowed case


def _points(seed: int, dimension: str = "plane_stress") -> np.ndarray:
    data = plate_case(dimension, geometry__perturbation=EPS, geometry__seed=seed)
    return build_body(from_mapping(data)).lattice.points


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_reproducible_for_a_seed_and_different_for_another(dimension):
    assert np.array_equal(_points(7, dimension), _points(7, dimension))
    assert not np.allclose(_points(7, dimension), _points(8, dimension))


def test_offsets_stay_below_eps_dx_per_axis_and_fill_the_range():
    dx = 0.002  # plate_case's spacing, m
    flat = build_lattice(np.zeros(2), np.array([0.04, 0.02]), dx)
    moved = perturb(flat, EPS, 11)
    offset = np.abs(moved.points - flat.points)
    assert offset.max() <= EPS * dx
    # uniform on [-EPS dx, EPS dx): of 400 values per axis the largest lies within 2 % of the
    # bound (the chance that all 400 fall short of 0.98 of it is 0.98^400 = 3e-4)
    assert np.all(offset.max(axis=0) > 0.98 * EPS * dx)
    assert perturb(flat, 0.0, 11) is flat


def test_no_two_particles_meet_and_boundary_layers_are_kept():
    dx = 0.002
    flat = build_lattice(np.zeros(2), np.array([0.04, 0.02]), dx, fictitious_sides=("left",),
                         fictitious_layers=3)  # fmt: skip
    moved = perturb(flat, EPS, 5)
    # each particle stays in its own cell: a cell index from the floor of its position
    cells = np.floor((moved.points - flat.lower) / dx)
    assert np.array_equal(cells, np.floor((flat.points - flat.lower) / dx))
    assert np.array_equal(moved.points[:, 0] < 0.0, flat.fictitious["left"])
