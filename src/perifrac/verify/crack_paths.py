"""Crack paths measured from a peridynamic damage field on a 2D particle lattice.

Every function takes particle positions ``points`` of shape (n, 2), m, on a regular square
lattice of spacing ``dx`` (cell centres), and a damage field ``damage`` of shape (n,), the
fraction of each particle's bonds that are broken, in [0, 1]. A crack is a band of particles
whose damage reaches ``DAMAGE_THRESHOLD``.

The threshold, the clusters and the angle seen from a tip are those of the public crack-path
module, :mod:`perifrac.output.crack_path` (its docstring says why 0.35); this module adds the
measures of the paper's examples on a lattice: crack fronts, branchings, symmetry, speeds.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from perifrac.output.crack_path import (  # noqa: F401  (the public names, used here too)
    CRACK_DAMAGE,
    LINK_FACTOR,
    clusters,
    crack_angle,
    cracked,
)

#: damage at which a particle counts as cracked (perifrac.output.crack_path.CRACK_DAMAGE)
DAMAGE_THRESHOLD = CRACK_DAMAGE

#: a crack touches the notch tip when one of its particles lies this close to it, in dx: the
#: nearest cell centres to a tip on a cell corner are at sqrt(2) / 2 dx, and a crack may start
#: one row off
START_FACTOR = 2.0

#: the scan for a branching begins this far past the notch tip, in dx, to skip the ragged start
BRANCH_SCAN_OFFSET = 2.0

#: consecutive columns with two or more bands that make a branching: a ragged crack edge, one
#: particle split off the band, spans one or two columns; real branches keep apart
BRANCH_MIN_COLUMNS = 3

#: sides that ``branches_at_boundary`` can exclude (the one a notch starts from)
SIDES = ("left", "right", "bottom", "top")

#: tolerance of a mirror partner, in dx: a lattice point maps onto a lattice point, round-off
#: aside, and the next point is a whole dx away
MIRROR_TOLERANCE = 0.25

#: lower end of the bracket for the Rayleigh root k = c / c_s: the reduced Rayleigh function
#: tends to -2 (1 - c_s^2 / c_p^2) < 0 as k -> 0 (Taylor expansion), and at k = 1e-3 the
#: division by k^2 is still clear of round-off
_RAYLEIGH_K_LOW = 1e-3


def _start_clusters(
    points: np.ndarray, damage: np.ndarray, start: np.ndarray, dx: float, threshold: float
) -> np.ndarray:
    """Mask (n,) of the cracked clusters with a particle within START_FACTOR dx of start."""
    labels = clusters(points, cracked(damage, threshold), dx)
    near = np.hypot(*(np.asarray(points, dtype=float) - start).T) <= START_FACTOR * dx
    touching = np.unique(labels[near & (labels >= 0)])
    return np.isin(labels, touching) & (labels >= 0)


def crack_front(
    points: np.ndarray,
    damage: np.ndarray,
    start: np.ndarray,
    dx: float,
    threshold: float = DAMAGE_THRESHOLD,
) -> tuple[np.ndarray | None, float]:
    """The farthest point of the crack that starts at ``start``.

    The crack is the cracked cluster(s) with a particle within ``START_FACTOR * dx`` of
    ``start``; its front is its particle farthest from ``start``.

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    damage
        Damage, shape (n,).
    start
        Where the crack starts (the notch tip), shape (2,), m.
    dx
        Lattice spacing, m.
    threshold
        Damage at which a particle counts as cracked.

    Returns
    -------
    front : np.ndarray or None
        Position of the front particle, shape (2,), m; None when no cracked cluster touches
        ``start``.
    distance : float
        Its distance from ``start``, m; 0.0 when there is no front.
    """
    start = np.asarray(start, dtype=float)
    return _farthest(points, _start_clusters(points, damage, start, dx, threshold), start)


def _farthest(
    points: np.ndarray, crack: np.ndarray, start: np.ndarray
) -> tuple[np.ndarray | None, float]:
    """Particle of the mask ``crack`` (n,) farthest from ``start`` (2,), and its distance, m."""
    if not crack.any():
        return None, 0.0
    index = np.flatnonzero(crack)
    r = np.hypot(*(np.asarray(points, dtype=float)[index] - start).T)
    far = index[np.argmax(r)]
    return np.array(points[far], dtype=float), float(r.max())


def _column_bands(
    points: np.ndarray, damage: np.ndarray, x: float, dx: float, threshold: float
) -> list[np.ndarray]:
    """Ordinates, m, of the cracked particles of the column at ``x``, one array per band."""
    points = np.asarray(points, dtype=float)
    column = (np.abs(points[:, 0] - x) < 0.5 * dx) & cracked(damage, threshold)
    y = np.sort(points[column, 1])
    if y.size == 0:
        return []
    gaps = np.flatnonzero(np.diff(y) > LINK_FACTOR * dx)
    return np.split(y, gaps + 1)


def branch_count(
    points: np.ndarray,
    damage: np.ndarray,
    x: float,
    dx: float,
    threshold: float = DAMAGE_THRESHOLD,
) -> int:
    """Number of separate crack bands that cross the vertical line at abscissa ``x``.

    The cracked particles of the column |p_x - x| < dx / 2 are sorted by ordinate and split
    where two neighbours are more than ``LINK_FACTOR * dx`` apart. A crack along x, a band a
    few particles thick, is one run of touching particles and counts once; two branches are two
    runs with undamaged particles between them.

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    damage
        Damage, shape (n,).
    x
        Abscissa of the line, m; a column centre of the lattice.
    dx
        Lattice spacing, m.
    threshold
        Damage at which a particle counts as cracked.

    Returns
    -------
    int
        The number of bands; 0 when no cracked particle lies in the column.
    """
    return len(_column_bands(points, damage, x, dx, threshold))


def _columns(points: np.ndarray, dx: float) -> np.ndarray:
    """Column abscissae of the lattice, sorted, shape (c,), m."""
    px = np.asarray(points, dtype=float)[:, 0]
    origin = px.min()
    return origin + np.unique(np.rint((px - origin) / dx)) * dx


def first_branching(
    points: np.ndarray,
    frames: list[tuple[float, np.ndarray]],
    start: np.ndarray,
    dx: float,
    threshold: float = DAMAGE_THRESHOLD,
) -> dict | None:
    """Where and when the crack from ``start`` first branches.

    For each frame in time order, the crack is the cracked cluster(s) touching ``start`` (see
    ``crack_front``); the lattice columns from ``start[0] + BRANCH_SCAN_OFFSET * dx`` to the
    crack front are scanned in +x (the crack runs from a notch on the left), and the branching
    is the first column from which ``BRANCH_MIN_COLUMNS`` consecutive columns each cross two
    or more bands. Since the branches touch at the fork, they become separate bands a few dx
    past it, where their gap first exceeds ``LINK_FACTOR * dx``.

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    frames
        ``(time, damage)`` pairs: time in s, damage of shape (n,).
    start
        The notch tip, shape (2,), m.
    dx
        Lattice spacing, m.
    threshold
        Damage at which a particle counts as cracked.

    Returns
    -------
    dict or None
        ``{"time": s, "x": m, "y": m}`` of the first frame that has a branching: ``x`` is the
        first column of the run and ``y`` the mean of the centres of its bands; None when no
        frame branches.
    """
    start = np.asarray(start, dtype=float)
    columns = _columns(points, dx)
    for time, damage in sorted(frames, key=lambda frame: frame[0]):
        crack = _start_clusters(points, damage, start, dx, threshold)
        front, _ = _farthest(points, crack, start)
        if front is None:
            continue
        crack_damage = np.where(crack, damage, 0.0)
        scan = columns[(columns >= start[0] + BRANCH_SCAN_OFFSET * dx) & (columns <= front[0])]
        bands = [_column_bands(points, crack_damage, x, dx, threshold) for x in scan]
        run = 0
        for j, column_bands in enumerate(bands):
            run = run + 1 if len(column_bands) >= 2 else 0
            if run == BRANCH_MIN_COLUMNS:
                first = j - BRANCH_MIN_COLUMNS + 1
                centres = [band.mean() for band in bands[first]]
                return {"time": float(time), "x": float(scan[first]), "y": float(np.mean(centres))}
    return None


def branches_at_boundary(
    points: np.ndarray,
    damage: np.ndarray,
    start: np.ndarray,
    bounds: tuple[float, float, float, float],
    dx: float,
    sides: tuple[str, ...] = ("right", "bottom", "top"),
    threshold: float = DAMAGE_THRESHOLD,
    depth_layers: int = 3,
) -> int:
    """Number of branches of the crack from ``start`` that reach the plate's ``sides``.

    Counted as the crack bands (see ``branch_count``) that cross the lattice line
    ``depth_layers`` rows inside each side: the column at x = xmax - (depth_layers - 1/2) dx
    for ``right``, the rows at the same depth for ``bottom`` and ``top``, and so on. Only the
    cracked clusters touching ``start`` count (``crack_front``), so damage that does not belong
    to the crack, such as a loaded edge layer that tears along the edge, is left out; and a
    tear along an edge runs parallel to the inset line and does not cross it.

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    damage
        Damage, shape (n,).
    start
        The notch tip, shape (2,), m.
    bounds
        ``(xmin, ymin, xmax, ymax)`` of the plate, m.
    dx
        Lattice spacing, m.
    sides
        Any of ``left``, ``right``, ``bottom``, ``top``.
    threshold
        Damage at which a particle counts as cracked.
    depth_layers
        How many particle rows inside the edge the line lies.

    Returns
    -------
    int
        Crack bands crossing the inset lines of ``sides``, summed.
    """
    for side in sides:
        if side not in SIDES:
            raise ValueError(f"sides: {side!r} is not one of {SIDES}")
    points = np.asarray(points, dtype=float)
    crack = _start_clusters(points, damage, np.asarray(start, dtype=float), dx, threshold)
    crack_damage = np.where(crack, damage, 0.0)
    xmin, ymin, xmax, ymax = bounds
    inset = (depth_layers - 0.5) * dx
    swapped = points[:, ::-1]
    lines = {
        "left": (points, xmin + inset),
        "right": (points, xmax - inset),
        "bottom": (swapped, ymin + inset),
        "top": (swapped, ymax - inset),
    }
    return sum(
        len(_column_bands(pts, crack_damage, at, dx, threshold))
        for pts, at in (lines[side] for side in sides)
    )


def symmetry_error(points: np.ndarray, damage: np.ndarray, y0: float, dx: float) -> float:
    """Largest damage difference between mirror partners about the line y = y0.

    Each particle is mirrored about y = y0 and matched to the lattice particle within
    ``MIRROR_TOLERANCE * dx`` of its image (KD-tree); particles without a partner are skipped.

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    damage
        Damage, shape (n,).
    y0
        Ordinate of the mirror line, m.
    dx
        Lattice spacing, m.

    Returns
    -------
    float
        max |damage_i - damage_partner(i)|; 0.0 for a symmetric field or when no particle has a
        partner.
    """
    points = np.asarray(points, dtype=float)
    damage = np.asarray(damage, dtype=float)
    image = points * [1.0, -1.0] + [0.0, 2.0 * y0]
    dist, partner = cKDTree(points).query(image, distance_upper_bound=MIRROR_TOLERANCE * dx)
    found = np.isfinite(dist)
    if not found.any():
        return 0.0
    return float(np.abs(damage[found] - damage[partner[found]]).max())


def front_speeds(times: np.ndarray, distances: np.ndarray) -> np.ndarray:
    """Crack-front speed between consecutive frames.

    Parameters
    ----------
    times
        Frame times, shape (k,), s, increasing.
    distances
        Front distance from the notch tip at each frame, shape (k,), m.

    Returns
    -------
    np.ndarray
        Speeds, shape (k - 1,), m/s.
    """
    times = np.asarray(times, dtype=float)
    distances = np.asarray(distances, dtype=float)
    if times.shape != distances.shape or times.ndim != 1:
        raise ValueError(
            f"times {times.shape} and distances {distances.shape}: allowed are equal shapes (k,)"
        )
    return np.diff(distances) / np.diff(times)


def rayleigh_speed(
    youngs_modulus: float, poisson: float, density: float, plane_stress: bool = True
) -> float:
    """Rayleigh wave speed of an isotropic elastic plate, m/s.

    c_R = k c_s, where k in (0, 1) is the root of the Rayleigh equation
    (2 - k^2)^2 = 4 sqrt(1 - k^2 c_s^2 / c_p^2) sqrt(1 - k^2), found by ``brentq`` on the
    equation divided by k^2 (which removes the trivial root k = 0). c_s = sqrt(G / rho) with
    G = E / (2 (1 + nu)); c_p = sqrt(E / (rho (1 - nu^2))) in plane stress and
    sqrt(E (1 - nu) / (rho (1 + nu) (1 - 2 nu))) in plane strain. Plane stress with nu gives the
    same k as plane strain with nu / (1 + nu).

    Parameters
    ----------
    youngs_modulus
        E, Pa.
    poisson
        nu: in (-1, 1) in plane stress, (-1, 0.5) in plane strain.
    density
        rho, kg/m^3.
    plane_stress
        Plane stress (True) or plane strain (False).

    Returns
    -------
    float
        c_R, m/s.
    """
    upper = 1.0 if plane_stress else 0.5  # c_p stays real: 1 - nu^2 > 0, resp. 1 - 2 nu > 0
    if not -1.0 < poisson < upper:
        raise ValueError(f"poisson={poisson}: allowed is -1 < poisson < {upper}")
    if youngs_modulus <= 0.0 or density <= 0.0:
        raise ValueError(
            f"youngs_modulus={youngs_modulus}, density={density}: both must be positive"
        )
    shear = youngs_modulus / (2.0 * (1.0 + poisson))
    c_s = math.sqrt(shear / density)
    if plane_stress:
        c_p = math.sqrt(youngs_modulus / (density * (1.0 - poisson**2)))
    else:
        c_p = math.sqrt(
            youngs_modulus * (1.0 - poisson) / (density * (1.0 + poisson) * (1.0 - 2.0 * poisson))
        )
    ratio2 = (c_s / c_p) ** 2

    def reduced(k: float) -> float:
        k2 = k * k
        return ((2.0 - k2) ** 2 - 4.0 * math.sqrt(1.0 - k2 * ratio2) * math.sqrt(1.0 - k2)) / k2

    return brentq(reduced, _RAYLEIGH_K_LOW, 1.0) * c_s
