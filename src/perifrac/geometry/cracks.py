"""Pre-cracks: segments in 2D, planar parallelograms in 3D.

A bond whose reference segment crosses a pre-crack is never created.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Crack:
    """A pre-crack.

    In 2D, ``points`` holds the two end points of a segment, shape (2, 2). In 3D it holds three
    corners p0, p1, p2 of a parallelogram spanned by p1 - p0 and p2 - p0, shape (3, 3). m.
    """

    points: tuple[tuple[float, ...], ...]

    @property
    def length(self) -> float:
        """|p1 - p0|, m: the length along which the crack grows toward its tip."""
        p = np.asarray(self.points, dtype=float)
        return float(np.linalg.norm(p[1] - p[0]))

    def along(self, start: float, stop: float) -> Crack:
        """The part of this crack between the fractions ``start`` and ``stop`` of p1 - p0 (a
        fraction past 1 extends it beyond its tip), over its whole width along p2 - p0 in
        3D."""
        p = np.asarray(self.points, dtype=float)
        e = p[1] - p[0]
        a, b = p[0] + start * e, p[0] + stop * e
        corners = (a, b) if len(p) == 2 else (a, b, a + p[2] - p[0])
        return Crack(tuple(tuple(float(v) for v in c) for c in corners))

    def cuts(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Mask of the segments a-b (each shape (n, d)) that cross this crack."""
        p = np.asarray(self.points, dtype=float)
        if a.shape[1] == 2:
            return _segments_cross(a, b, p[0], p[1])
        return _segment_crosses_parallelogram(a, b, p[0], p[1] - p[0], p[2] - p[0])


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _segments_cross(a: np.ndarray, b: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Segments a-b against the segment p-q: proper crossings and touching end points.

    A bond with an end on the crack line (touching) counts as cut only where it crosses
    to the other side; a bond lying along the crack line is kept.
    """
    r = b - a
    s = q - p
    denom = _cross2(r, s)
    ap = p - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross2(ap, s) / denom
        u = _cross2(ap, r) / denom
    return (denom != 0.0) & (t > 0.0) & (t < 1.0) & (u >= 0.0) & (u <= 1.0)


def _segment_crosses_parallelogram(
    a: np.ndarray, b: np.ndarray, p0: np.ndarray, e1: np.ndarray, e2: np.ndarray
) -> np.ndarray:
    normal = np.cross(e1, e2)
    da = (a - p0) @ normal
    db = (b - p0) @ normal
    crosses = da * db < 0.0
    # only segments that cross the plane are tested further; the others may give 0/0 here
    t = np.where(crosses, da / np.where(crosses, da - db, 1.0), 0.0)
    hit = a + t[:, None] * (b - a) - p0
    # coordinates of the hit point in the (e1, e2) basis
    g = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
    rhs = np.stack([hit @ e1, hit @ e2], axis=1)
    st = np.linalg.solve(g, rhs.T).T
    inside = (st[:, 0] >= 0.0) & (st[:, 0] <= 1.0) & (st[:, 1] >= 0.0) & (st[:, 1] <= 1.0)
    return crosses & inside
