"""A body read from a file: a mesh (:mod:`perifrac.geometry.mesh`) or a point file
(:mod:`perifrac.geometry.points`), its particles with a volume each and its named sets.

The two readers return an :class:`ImportedBody`; :func:`perifrac.geometry.files.read_body`
picks the reader for a case's ``geometry``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from perifrac.errors import CaseError

#: two particles closer than this fraction of r_i + r_j (their volumes' equivalent radii,
#: :func:`equivalent_radius`) stand for volumes that overlap by more than 98 % (equal discs
#: at d = 0.01 (2 r) share (2 / pi)(acos(0.01) - 0.01) = 98.7 % of their area, balls
#: 1 - 1.5 (0.01) = 98.5 %): a particle given twice, or cells that overlap. Such a pair also
#: cuts the stable time step (dt ~ sqrt of the shortest bond). A lattice perturbed by p dx
#: keeps its particles (1 - 2 p) dx apart (perifrac.geometry.lattice.perturb), above this
#: for every p up to 0.49 (0.02 dx against 0.01 (2 r) = 0.0113 dx in 2D, 0.0124 dx in 3D)
NEAR = 1e-2
#: a point file's volumes are implausible where a particle's equivalent radius lies more than
#: this factor from the particles' median nearest-neighbour distance (a lattice's r / dx:
#: 1 / sqrt(pi) = 0.56 in 2D, (3 / (4 pi))^(1/3) = 0.62 in 3D): a factor 100 in length is
#: 1e4 in a 2D volume, 1e6 in a 3D one, beyond any graded point cloud's range, while a
#: volume in the wrong unit (mm^3 for m^3: 1e9) or a corrupt one (1e300, 1e-300) is outside
VOLUME_FACTOR = 100.0


@dataclass(frozen=True)
class ImportedBody:
    """Particles read from a file.

    Attributes
    ----------
    points
        Positions, shape (n, d), m.
    volumes
        Volumes, shape (n,), m^3 (2D: area times the thickness).
    sets
        Per name (a mesh's cell block or physical group, a point file's block id), the
        particles it holds, shape (n,), bool.
    extent
        The body's bounding box (lower, upper), each shape (d,), m: a mesh's cells' nodes';
        None for the particles' own (a point file).
    """

    points: np.ndarray
    volumes: np.ndarray
    sets: dict[str, np.ndarray]
    extent: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def n(self) -> int:
        return self.points.shape[0]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The body's bounding box (lower, upper), each shape (d,), m: :attr:`extent`, else
        the particles'."""
        if self.extent is not None:
            return self.extent
        return self.points.min(axis=0), self.points.max(axis=0)


def equivalent_radius(volumes: np.ndarray, dim: int, thickness: float) -> np.ndarray:
    """The radius of the disc (2D, of area V / t) or ball (3D) of each particle's volume,
    shape (n,), m: the r_j that takes the place of dx / 2 in paper Eq. (21) off a lattice
    (docs/theory.md, "Particles off a lattice")."""
    if dim == 2:
        return np.sqrt(volumes / thickness / math.pi)
    return np.cbrt(3.0 * volumes / (4.0 * math.pi))


def spacing(points: np.ndarray) -> tuple[float, float, float]:
    """(min, median, max) over the particles of the distance to the nearest other one, m."""
    from scipy.spatial import cKDTree

    if points.shape[0] < 2:
        return (math.nan, math.nan, math.nan)
    dist, _ = cKDTree(points).query(points, k=2)
    nearest = dist[:, 1]
    return float(nearest.min()), float(np.median(nearest)), float(nearest.max())


def check_particles(
    points: np.ndarray,
    volumes: np.ndarray,
    dim: int,
    thickness: float,
    key: str,
    path: str,
    label: Callable[[int], str],
    *,
    volumes_given: bool,
) -> None:
    """Refuse particles read from a file that stand for no body: volumes out of proportion
    to the spacing (:data:`VOLUME_FACTOR`; only where the file gives them, ``volumes_given``:
    a mesh's come from its cells) and two particles closer than :data:`NEAR` of r_i + r_j.

    Parameters
    ----------
    points
        Positions, shape (n, d), m.
    volumes
        Volumes, shape (n,), m^3 (2D: area times ``thickness``); finite and positive.
    key, path
        The case key naming the file, and the file, for the message.
    label
        Particle index -> how the message names it (a point file's line, a mesh's cell).

    Raises
    ------
    CaseError
        Naming ``key`` and the first offending particle or pair.
    """
    if points.shape[0] < 2:
        return  # nothing to compare with (a body of one particle has no bond, refused later)
    from scipy.spatial import cKDTree

    dist, near = cKDTree(points).query(points, k=2)
    own = np.arange(points.shape[0])
    # of two coincident particles the tree may list the other one first, at the same distance
    near = np.where(near[:, 1] == own, near[:, 0], near[:, 1])
    dist = dist[:, 1]
    radius = equivalent_radius(volumes, dim, thickness)
    spacing = float(np.median(dist))
    if volumes_given and spacing > 0.0:
        ratio = radius / spacing
        off = np.abs(np.log(ratio))
        i = int(np.argmax(off))
        if off[i] > math.log(VOLUME_FACTOR):
            raise CaseError(
                key, path, f"{label(i)} has volume {volumes[i]:.3g} m^3, whose equivalent radius "
                f"{radius[i]:.3g} m is {ratio[i]:.3g} times the particles' median spacing "
                f"{spacing:.3g} m; every particle's must lie within a factor {VOLUME_FACTOR:g} "
                "of it (volumes in m^3; in 2D the area times the thickness)",
            )  # fmt: skip
    close = dist < NEAR * (radius + radius[near])
    if close.any():
        i = int(np.flatnonzero(close)[0])
        a, b = sorted((i, int(near[i])))
        raise CaseError(
            key, path, f"{label(a)} and {label(b)} are {dist[i]:.3g} m apart, closer than "
            f"{NEAR:g} of their volumes' equivalent radii r_i + r_j = "
            f"{radius[a] + radius[b]:.3g} m: a particle given twice, or overlapping cells "
            "(they would count the mass twice and shrink the time step)",
        )  # fmt: skip
