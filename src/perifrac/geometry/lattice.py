"""Uniform lattices of particles at cell centres.

A body is an axis-aligned rectangle (2D) or box (3D) of spacing dx. Optional fictitious
layers of width ceil(m) * dx are added outside named sides (one way of modelling a clamp,
docs/theory.md section 4); circular holes (2D) or spherical / cylindrical holes (3D) are cut out.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: sides of a box, as (axis, end): end 0 is the lower face, 1 the upper
SIDES = {
    "left": (0, 0),
    "right": (0, 1),
    "bottom": (1, 0),
    "top": (1, 1),
    "back": (2, 0),
    "front": (2, 1),
}

#: relative round-off allowed when a length must be a whole number of dx
GRID_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Hole:
    """A hole: a circle in 2D, a sphere in 3D, or a cylinder in 3D when ``axis`` is given.

    Parameters
    ----------
    center
        Centre, shape (d,), m.
    radius
        Radius, m.
    axis
        For a cylinder in 3D: ``x``, ``y`` or ``z``.
    """

    center: tuple[float, ...]
    radius: float
    axis: str | None = None

    def contains(self, x: np.ndarray) -> np.ndarray:
        """Mask of the points (shape (n, d)) strictly inside the hole."""
        d = x - np.asarray(self.center)
        if self.axis is not None:
            d[:, "xyz".index(self.axis)] = 0.0
        return np.einsum("ij,ij->i", d, d) < self.radius**2


@dataclass(frozen=True)
class Lattice:
    """Particles of a box-shaped body.

    Attributes
    ----------
    points
        Reference positions, shape (n, d), m.
    dx
        Lattice spacing, m.
    lower, upper
        Bounds of the physical body (fictitious layers lie outside), shape (d,), m.
    fictitious
        Per side name, the mask of particles in that fictitious layer, shape (n,).
    """

    points: np.ndarray
    dx: float
    lower: np.ndarray
    upper: np.ndarray
    fictitious: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def dim(self) -> int:
        return self.points.shape[1]

    @property
    def n(self) -> int:
        return self.points.shape[0]

    def physical_mask(self) -> np.ndarray:
        """Particles of the body itself, shape (n,)."""
        mask = np.ones(self.n, dtype=bool)
        for m in self.fictitious.values():
            mask &= ~m
        return mask


def cells_along(length: float, dx: float) -> int:
    """Number of cells of size dx in ``length``; raises ValueError if not a whole number."""
    n = length / dx
    k = int(round(n))
    if k < 1 or abs(n - k) > GRID_TOLERANCE * max(1.0, n):
        raise ValueError(f"length {length} is not a whole number of dx = {dx} ({n:.6g} cells)")
    return k


def build_lattice(
    origin: np.ndarray,
    size: np.ndarray,
    dx: float,
    *,
    fictitious_sides: tuple[str, ...] = (),
    fictitious_layers: int = 0,
    holes: tuple[Hole, ...] = (),
) -> Lattice:
    """Particles at the cell centres of the box [origin, origin + size].

    Parameters
    ----------
    origin, size
        Lower corner and edge lengths, shape (d,), m.
    dx
        Spacing, m; every edge must be a whole number of dx.
    fictitious_sides
        Sides (``left``, ``right``, ...) that get ``fictitious_layers`` extra layers outside.
    holes
        Regions whose particles are removed.
    """
    origin = np.asarray(origin, dtype=float)
    size = np.asarray(size, dtype=float)
    dim = origin.size
    counts = [cells_along(size[a], dx) for a in range(dim)]
    lo_extra = np.zeros(dim, dtype=int)
    hi_extra = np.zeros(dim, dtype=int)
    for side in fictitious_sides:
        axis, end = SIDES[side]
        (hi_extra if end else lo_extra)[axis] = fictitious_layers
    axes = [
        origin[a] + (np.arange(-lo_extra[a], counts[a] + hi_extra[a]) + 0.5) * dx
        for a in range(dim)
    ]
    grids = np.meshgrid(*axes, indexing="ij")
    # x varies fastest: row-major along the last axis gives a cache-friendly ordering
    points = np.stack([g.transpose().ravel() for g in grids], axis=1)
    keep = np.ones(points.shape[0], dtype=bool)
    for hole in holes:
        keep &= ~hole.contains(points)
    points = np.ascontiguousarray(points[keep])
    upper = origin + size
    fict = {}
    for side in fictitious_sides:
        axis, end = SIDES[side]
        fict[side] = points[:, axis] > upper[axis] if end else points[:, axis] < origin[axis]
    return Lattice(points=points, dx=dx, lower=origin, upper=upper, fictitious=fict)
