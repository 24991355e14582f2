"""Named particle sets: by box, by boundary layer, by distance to a point or to a segment.

Each selector returns a boolean mask over the lattice's particles, shape (n,).
"""

from __future__ import annotations

import numpy as np

from perifrac.geometry.lattice import SIDES, Lattice
from perifrac.geometry.shapes import segment_distance


def select_box(lattice: Lattice, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Particles with lower <= x <= upper in every coordinate (bounds in m, shape (d,))."""
    x = lattice.points
    return np.all((x >= np.asarray(lower)) & (x <= np.asarray(upper)), axis=1)


def select_boundary(lattice: Lattice, side: str, layers: int = 1) -> np.ndarray:
    """The ``layers`` outermost layers of the physical body on ``side``: the particles within
    ``layers * dx`` inside that face of the body's bounding box (for a region, only the
    particles near that face: the top of an L's tall arm, not of its short one).

    Fictitious particles outside the body are never part of a boundary layer. A body whose
    box is its particles' own (a point file's) has its outermost particles on the face; each
    stands for a cell of width dx about itself, so the face is taken dx / 2 further out:
    ``layers`` columns of spacing dx are then cut halfway between columns, clear of round-off.
    """
    axis, end = SIDES[side]
    x = lattice.points[:, axis]
    depth = layers * lattice.dx
    physical = lattice.physical_mask()
    lower, upper = lattice.lower[axis], lattice.upper[axis]
    # exact comparisons: a point file's box is the min / max of these very coordinates, while
    # a lattice's particles (perturbed by less than dx / 2) and a mesh's centroids lie inside
    if end and physical.any() and x[physical].max() >= upper:
        upper = upper + 0.5 * lattice.dx
    if not end and physical.any() and x[physical].min() <= lower:
        lower = lower - 0.5 * lattice.dx
    if end:
        mask = (x < upper) & (x > upper - depth)
    else:
        mask = (x > lower) & (x < lower + depth)
    return mask & physical


def select_sphere(lattice: Lattice, center: np.ndarray, radius: float) -> np.ndarray:
    """Particles within ``radius`` (m) of ``center`` (shape (d,), m)."""
    d = lattice.points - np.asarray(center)
    return np.einsum("ij,ij->i", d, d) <= radius**2


def select_segment(lattice: Lattice, ends: np.ndarray, distance: float) -> np.ndarray:
    """Particles within ``distance`` (m) of the closed segment between ``ends`` (2, d), m."""
    return segment_distance(lattice.points, ends[0], ends[1]) <= distance


def nearest_particles(lattice: Lattice, point: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """Indices of the particles nearest to ``point``: all within ``tolerance * dx`` of the
    smallest distance (a point midway between particles gets all of them).

    Returns
    -------
    np.ndarray
        Indices, shape (k,).
    """
    d = np.linalg.norm(lattice.points - np.asarray(point), axis=1)
    return np.flatnonzero(d <= d.min() + tolerance * lattice.dx)
