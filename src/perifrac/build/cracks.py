"""The pre-cracks of a case (``geometry.cracks``), checked against the body, and the parts of
those with a grown tip (:class:`GrownTip`) that :mod:`perifrac.build.growth` breaks."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from perifrac.build.lattice import check_len, inside
from perifrac.errors import CaseError, CaseWarning
from perifrac.geometry.cracks import Crack
from perifrac.geometry.lattice import Lattice
from perifrac.geometry.shapes import body_shape
from perifrac.schema import Case

#: how near (in dx) a bond may pass a pre-crack's tip and count as passing through it: the
#: round-off of a tip placed on a lattice row, far below any spacing a case would mean
TIP_TOLERANCE = 1.0e-6

#: the default length of a grown tip, in horizons: the K-field problem's R-curve of a cut tip
#: reaches its plateau within one lattice period of growth (docs/verification.md, "The
#: R-curve"); two horizons leave the tip well clear of the cut's
GROWTH_HORIZONS = 2.0


@dataclass(frozen=True)
class GrownTip:
    """The grown part of pre-crack ``index``: ``segment``, the last ``length`` metres before
    its tip, whose bonds a cut would leave out; the bonds across ``region`` (the segment
    extended one horizon and one dx past the tip) may break while it grows."""

    index: int
    length: float
    segment: Crack
    region: Crack


def case_cracks(case: Case, lattice: Lattice) -> tuple[tuple[Crack, ...], tuple[GrownTip, ...]]:
    """The pre-cracks' cuts (a grown one's up to where its growth starts) and the grown tips."""
    d = case.dim
    origin, upper = lattice.lower, lattice.upper
    size = upper - origin
    tol = 1e-9 * float(size.max())  # round-off on points placed on the boundary
    shape = body_shape(case.geometry, d)
    out, tips = [], []
    for k, c in enumerate(case.geometry.cracks):
        key = f"geometry.cracks[{k}].points"
        if len(c.points) != d:
            raise CaseError(
                key,
                c.points,
                f"needs {d} points ({'segment ends' if d == 2 else 'corners p0, p1, p2'})",
            )
        for p in c.points:
            check_len(p, d, key)
            if not inside(np.asarray(p), origin, upper, tol) or (
                shape is not None and not shape.contains(np.asarray([p], dtype=float), tol)[0]
            ):
                raise CaseError(key, c.points, "every point must lie in the body")
        pts = np.asarray(c.points)
        if d == 2 and np.allclose(pts[0], pts[1]):
            raise CaseError(key, c.points, "the segment has zero length")
        if d == 3 and np.linalg.norm(np.cross(pts[1] - pts[0], pts[2] - pts[0])) == 0.0:
            raise CaseError(key, c.points, "the corners must span a plane")
        crack = Crack(tuple(tuple(p) for p in c.points))
        if c.tip == "cut":
            out.append(crack)
            continue
        horizon = case.discretization.horizon_factor * case.discretization.dx
        length = GROWTH_HORIZONS * horizon if c.growth is None else c.growth
        if length >= crack.length:
            raise CaseError(
                f"geometry.cracks[{k}].growth",
                length,
                f"must be shorter than the crack, {crack.length:.6g} m from its first point to "
                "its tip (the default is two horizons)",
            )
        start = 1.0 - length / crack.length
        beyond = 1.0 + (horizon + case.discretization.dx) / crack.length
        out.append(crack.along(0.0, start))
        tips.append(GrownTip(k, length, crack.along(start, 1.0), crack.along(start, beyond)))
    return tuple(out), tuple(tips)


def tip_on_particle_line(
    crack: Crack, points: np.ndarray, dx: float, end: int = 1, tree: cKDTree | None = None
) -> int:
    """How many nearest-neighbour bonds (length dx) pass through ``crack``'s end ``end`` (0 or
    1: p0 or p1 in 2D, the edge through it along p2 - p0 in 3D), within
    :data:`TIP_TOLERANCE` dx: those that the crack, a hair longer there, would cut and, a hair
    shorter, would keep. Not zero where that end lies on a line of particles.

    The cut takes them (:meth:`~perifrac.geometry.cracks.Crack.cuts`), so such a tip acts as
    one about dx / 2 further on: the SENB of examples/senb.yaml at dx = 4 mm, a tip at 50 mm
    on a row, broke at the load of a tip at 52 mm (45.75 kN both) and 12.6 % below one at
    48 mm (docs/verification.md). A tip at a cell's corner (the K-field problem's) is not
    counted: only diagonal bonds pass through it, and it lies between the lines.
    """
    p = np.asarray(crack.points, dtype=float)
    if len(p) == 2:
        centres = p[end : end + 1]
    else:  # along the edge, every dx
        count = max(2, int(np.ceil(np.linalg.norm(p[2] - p[0]) / dx)) + 1)
        centres = p[end] + np.linspace(0.0, 1.0, count)[:, None] * (p[2] - p[0])
    tree = cKDTree(points) if tree is None else tree  # ``tree``: one of ``points``, reused
    found = tree.query_ball_point(centres, 2.0 * dx)
    near = np.unique(np.concatenate([np.asarray(n, dtype=np.int64) for n in found]))
    if near.size < 2:
        return 0
    pairs = cKDTree(points[near]).query_pairs(dx * (1.0 + TIP_TOLERANCE), output_type="ndarray")
    if not pairs.size:
        return 0
    a, b = points[near[pairs[:, 0]]], points[near[pairs[:, 1]]]  # from the lower index
    eps = TIP_TOLERANCE * dx / crack.length
    longer, shorter = (
        (crack.along(0.0, 1.0 + eps), crack.along(0.0, 1.0 - eps))
        if end == 1
        else (crack.along(-eps, 1.0), crack.along(eps, 1.0))
    )
    return int(np.count_nonzero(longer.cuts(a, b) & ~shorter.cuts(a, b)))


#: how far back along the crack (in dx) a tip on a line of particles is tried between lines
TIP_SHIFTS = (0.5, 0.25, 0.75)


def warn_tips_on_particle_lines(case: Case, lattice: Lattice) -> None:
    """A :class:`~perifrac.errors.CaseWarning` for each end of a pre-crack on a lattice that
    lies on a line of particles (:func:`tip_on_particle_line`), naming a point back along the
    crack (:data:`TIP_SHIFTS`) that does not, where one of them does not."""
    if lattice.volumes is not None:  # a mesh's or a point file's particles: no lattice rows
        return
    if not case.geometry.cracks:
        return
    dx = case.discretization.dx
    tree = cKDTree(lattice.points)
    for k, c in enumerate(case.geometry.cracks):
        crack = Crack(tuple(tuple(float(v) for v in q) for q in c.points))
        for end in (1, 0):
            if not tip_on_particle_line(crack, lattice.points, dx, end, tree):
                continue
            text = (
                f"geometry.cracks[{k}].points: the end {_point(crack.points[end])} lies on a "
                f"line of particles (dx = {dx:g} m), whose bonds through it the cut takes, so "
                "the crack acts about dx/2 longer there"
            )
            for f in TIP_SHIFTS:
                back = f * dx / crack.length  # the end moved back along p1 - p0
                moved = crack.along(back, 1.0) if end == 0 else crack.along(0.0, 1.0 - back)
                if not tip_on_particle_line(moved, lattice.points, dx, end, tree):
                    where = _point(moved.points[end])
                    text += f"; {f:g} dx back along it, {where} lies between the lines"
                    break
            warnings.warn(text, CaseWarning, stacklevel=2)


def _point(x) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in x) + ")"
