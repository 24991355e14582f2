"""The pre-cracks of a case (``geometry.cracks``), checked against the body."""

from __future__ import annotations

import numpy as np

from perifrac.build.lattice import check_len, inside
from perifrac.errors import CaseError
from perifrac.geometry.cracks import Crack
from perifrac.geometry.lattice import Lattice
from perifrac.geometry.shapes import body_shape
from perifrac.schema import Case


def case_cracks(case: Case, lattice: Lattice) -> tuple[Crack, ...]:
    d = case.dim
    origin, upper = lattice.lower, lattice.upper
    size = upper - origin
    tol = 1e-9 * float(size.max())  # round-off on points placed on the boundary
    shape = body_shape(case.geometry, d)
    out = []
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
        out.append(Crack(tuple(tuple(p) for p in c.points)))
    return tuple(out)
