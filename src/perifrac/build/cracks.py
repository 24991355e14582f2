"""The pre-cracks of a case (``geometry.cracks``), checked against the body, and the parts of
those with a grown tip (:class:`GrownTip`) that :mod:`perifrac.build.growth` breaks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perifrac.build.lattice import check_len, inside
from perifrac.errors import CaseError
from perifrac.geometry.cracks import Crack
from perifrac.geometry.lattice import Lattice
from perifrac.geometry.shapes import body_shape
from perifrac.schema import Case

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
