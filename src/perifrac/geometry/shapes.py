"""Bodies built from primitives (constructive solid geometry): the region a lattice is clipped to.

Primitives: a box, a polygon (2D), a circle (2D) or sphere (3D), a cylinder (3D) and a polygon
extruded along z (3D); operations: union, intersection and difference (the first region minus
the others).

**Points on a boundary.** Every region is a closed set: a point within ``tol`` of its
boundary belongs to it; ``contains(x, tol, closed=False)`` is the interior, the points
farther than ``tol`` inside. The operations are regularised (a region is the closure of its
interior): the face two united boxes share is inside the union, two boxes that only touch
have an empty intersection, and a difference removes only the interior of what it subtracts
(its rim where it cuts through the body stays, as ``geometry.holes`` keep the particles on a
hole's rim) but drops a face it leaves with no body on either side. So the L-shaped polygon,
the union of its two boxes and the square less its notch hold the same points. Lattice
points sit at cell centres, half a spacing from any face of the lattice's box, so a polygon
or a box region equal to the ``size`` box selects the same particles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the axes a cylinder may have, in coordinate order
AXES = "xyz"


def _band(distance: np.ndarray, tol: float, closed: bool) -> np.ndarray:
    """Inside from a signed distance (negative inside): within ``tol`` of the boundary counts
    as inside for the closed set, as outside for the interior."""
    return distance <= tol if closed else distance < -tol


@dataclass(frozen=True)
class BoxShape:
    """The axis-aligned box [lower, upper], each shape (d,), m."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, d) m in the box (closed) or its interior, shape (n,)."""
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        # signed distance per axis of the box's slab, the largest over the axes (Chebyshev)
        return _band(np.max(np.maximum(lo - x, x - hi), axis=1), tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (d,) each, m."""
        return np.asarray(self.lower, dtype=float), np.asarray(self.upper, dtype=float)


def segment_distance(x: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance of each point ``x`` (n, d) to the closed segment p-q (each (d,)), shape (n,),
    m."""
    s = q - p
    t = np.clip((x - p) @ s / (s @ s), 0.0, 1.0)
    return np.linalg.norm(x - p - t[:, None] * s, axis=1)


@dataclass(frozen=True)
class PolygonShape:
    """A simple polygon in the xy plane (either orientation), vertices shape (k, 2), m.

    The inside test is matplotlib's ``Path.contains_points``; the boundary band is the
    distance to the nearest edge.
    """

    vertices: tuple[tuple[float, float], ...]

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, 2) m in the polygon (closed) or its interior, (n,)."""
        from matplotlib.path import Path

        v = np.asarray(self.vertices, dtype=float)
        xy = np.ascontiguousarray(x[:, :2])
        inside = Path(v, closed=False).contains_points(xy)
        near = np.zeros(xy.shape[0], dtype=bool)
        for p, q in zip(v, np.roll(v, -1, axis=0), strict=True):
            near |= segment_distance(xy, p, q) <= tol
        return (inside | near) if closed else (inside & ~near)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (2,) each, m."""
        v = np.asarray(self.vertices, dtype=float)
        return v.min(axis=0), v.max(axis=0)


@dataclass(frozen=True)
class BallShape:
    """A circle (2D) or sphere (3D): centre shape (d,) m, radius m."""

    center: tuple[float, ...]
    radius: float

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, d) m in the ball (closed) or its interior, (n,)."""
        return _band(
            np.linalg.norm(x - np.asarray(self.center), axis=1) - self.radius, tol, closed
        )

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (d,) each, m."""
        c = np.asarray(self.center, dtype=float)
        return c - self.radius, c + self.radius


@dataclass(frozen=True)
class CylinderShape:
    """A finite circular cylinder in 3D: centre (3,) m at mid-length, radius m, axis ``x``,
    ``y`` or ``z``, length m along the axis."""

    center: tuple[float, float, float]
    radius: float
    axis: str
    length: float

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, 3) m in the cylinder (closed) or its interior, (n,)."""
        a = AXES.index(self.axis)
        d = x - np.asarray(self.center)
        along = np.abs(d[:, a]) - 0.5 * self.length
        d[:, a] = 0.0
        radial = np.linalg.norm(d, axis=1) - self.radius
        return _band(np.maximum(along, radial), tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (3,) each, m."""
        c = np.asarray(self.center, dtype=float)
        half = np.full(3, self.radius)
        half[AXES.index(self.axis)] = 0.5 * self.length
        return c - half, c + half


@dataclass(frozen=True)
class ExtrusionShape:
    """A polygon in the xy plane (vertices (k, 2) m) extruded along z over [z0, z1] m."""

    polygon: PolygonShape
    z: tuple[float, float]

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, 3) m in the prism (closed) or its interior, (n,)."""
        z0, z1 = self.z
        across = np.maximum(z0 - x[:, 2], x[:, 2] - z1)
        return self.polygon.contains(x, tol, closed) & _band(across, tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (3,) each, m."""
        lo, hi = self.polygon.bounds()
        return np.append(lo, self.z[0]), np.append(hi, self.z[1])


def _naive(shape, x: np.ndarray, tol: float, closed: bool) -> np.ndarray:
    """Pointwise membership: a primitive's own test, an operation's combination of its
    parts' pointwise tests (right except on lower-dimensional sets: the shared face of two
    united boxes is no part of this interior, a face that a difference leaves dangling is
    part of this closed set)."""
    if not isinstance(shape, UnionShape | IntersectionShape | DifferenceShape):
        return shape.contains(x, tol, closed)
    if isinstance(shape, UnionShape):
        return np.logical_or.reduce([_naive(p, x, tol, closed) for p in shape.parts])
    if isinstance(shape, IntersectionShape):
        return np.logical_and.reduce([_naive(p, x, tol, closed) for p in shape.parts])
    keep = _naive(shape.parts[0], x, tol, closed)
    for p in shape.parts[1:]:
        keep &= ~_naive(p, x, tol, not closed)
    return keep


#: the probe step of the regularised membership test, in units of ``tol``: beyond the band of
#: width tol on either side even where a boundary lies 35 degrees off the nearest probe
#: direction (3 cos 35 deg = 2.5 > 2)
PROBE_STEP = 3.0


def _regularized(shape, x: np.ndarray, tol: float, closed: bool) -> np.ndarray:
    """Membership in the regularised set (the closure of its interior) or in its interior.

    Points within the boundary band (in the pointwise closed set, not in its interior) are
    decided by probes at ``PROBE_STEP * tol`` along the 3^d - 1 lattice directions: a point
    belongs to the closed set when some probe lies in the pointwise interior, and to the
    interior when every probe lies in the pointwise closed set.
    """
    inner = _naive(shape, x, tol, False)
    band = _naive(shape, x, tol, True) & ~inner
    if not band.any():
        return inner | band
    d = x.shape[1]
    dirs = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * d, indexing="ij")).reshape(d, -1).T
    dirs = dirs[np.any(dirs != 0.0, axis=1)]
    dirs *= PROBE_STEP * tol / np.linalg.norm(dirs, axis=1)[:, None]
    xb = x[band]
    if closed:
        hit = np.zeros(xb.shape[0], dtype=bool)
        for u in dirs:
            hit |= _naive(shape, xb + u, tol, False)
    else:
        hit = np.ones(xb.shape[0], dtype=bool)
        for u in dirs:
            hit &= _naive(shape, xb + u, tol, True)
    out = inner.copy()
    out[band] = hit
    return out


@dataclass(frozen=True)
class UnionShape:
    """Points in any of ``parts`` (regularised: :func:`_regularized`)."""

    parts: tuple

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, d) m in the union (closed) or its interior, (n,)."""
        return _regularized(self, x, tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box, shape (d,) each, m."""
        lows, highs = zip(*(p.bounds() for p in self.parts), strict=True)
        return np.min(lows, axis=0), np.max(highs, axis=0)


@dataclass(frozen=True)
class IntersectionShape:
    """Points in every one of ``parts`` (regularised: two boxes that only touch have an
    empty intersection)."""

    parts: tuple

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, d) m in the intersection (closed) or its interior."""
        return _regularized(self, x, tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the bounding box (may be empty: lower > upper), m."""
        lows, highs = zip(*(p.bounds() for p in self.parts), strict=True)
        return np.max(lows, axis=0), np.min(highs, axis=0)


@dataclass(frozen=True)
class DifferenceShape:
    """Points of the first of ``parts`` not in any of the others (regularised).

    The closed difference keeps the subtracted parts' boundaries where they cut through the
    first part's interior (it removes their interiors), and drops a face that the subtraction
    leaves without any body on either side.
    """

    parts: tuple

    def contains(self, x: np.ndarray, tol: float, closed: bool = True) -> np.ndarray:
        """Mask of the points ``x`` (n, d) m in the difference (closed) or its interior."""
        return _regularized(self, x, tol, closed)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The first part's bounding box, shape (d,) each, m."""
        return self.parts[0].bounds()


def polygon_crossing(vertices: np.ndarray) -> tuple[int, int] | None:
    """The first pair of edges (i, j) of a closed polygon, vertices shape (k, 2), that meet
    although they are not neighbours, or neighbours that overlap; None for a simple polygon.

    Edge i runs from vertex i to vertex i + 1 (mod k). Two edges meet when each one's end
    points are not strictly on one side of the other's line, and, where all four points are
    collinear, when their extents overlap.
    """
    v = np.asarray(vertices, dtype=float)
    k = v.shape[0]
    # in units of the largest coordinate, so that no product overflows (1e200 m squared
    # would; the test is scale-free)
    v = v / (float(np.abs(v).max()) or 1.0)
    a, b = v, np.roll(v, -1, axis=0)
    eps = 1e-12  # round-off of a cross product of two edge vectors, in those units squared

    def orient(p, q, r):
        """Sign of the cross product (q - p) x (r - p), with round-off as zero."""
        c = (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (
            r[..., 0] - p[..., 0]
        )
        return np.where(np.abs(c) <= eps, 0, np.sign(c))

    i, j = np.triu_indices(k, 1)
    adjacent = (j == i + 1) | ((i == 0) & (j == k - 1))
    o1, o2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    o3, o4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    lo_i, hi_i = np.minimum(a[i], b[i]), np.maximum(a[i], b[i])
    lo_j, hi_j = np.minimum(a[j], b[j]), np.maximum(a[j], b[j])
    overlap = np.all(np.minimum(hi_i, hi_j) - np.maximum(lo_i, lo_j) > eps, axis=1)
    # neighbours share a vertex: they cross only where they fold back along each other
    bad = np.where(adjacent, collinear & overlap, proper & (~collinear | overlap))
    hit = np.flatnonzero(bad)
    return None if hit.size == 0 else (int(i[hit[0]]), int(j[hit[0]]))


def region_from_spec(spec, dim: int, key: str):
    """The shape a region spec (:class:`perifrac.schema.RegionSpec`) describes, checked.

    Raises :class:`~perifrac.errors.CaseError` naming ``key`` (and the path below it) for a
    primitive of the wrong dimension, a point with the wrong number of components, or a
    polygon that has fewer than three vertices, zero area or crosses itself.
    """
    from perifrac.errors import CaseError

    def vec(values, n: int, where: str) -> tuple[float, ...]:
        if len(values) != n:
            raise CaseError(where, list(values), f"needs {n} components")
        return tuple(float(v) for v in values)

    name = spec.key()
    value = getattr(spec, name)
    here = f"{key}.{name}"
    if name in ("union", "intersection", "difference"):
        parts = tuple(region_from_spec(s, dim, f"{here}[{k}]") for k, s in enumerate(value))
        return {"union": UnionShape, "intersection": IntersectionShape}.get(name, DifferenceShape)(
            parts
        )
    need = {"polygon": 2, "circle": 2, "sphere": 3, "cylinder": 3, "extrusion": 3}.get(name)
    if need is not None and need != dim:
        allowed = {2: "polygon, circle", 3: "sphere, cylinder, extrusion"}[need]
        raise CaseError(here, _short(value), f"{allowed} are {need}D primitives")
    if name == "box":
        lo = vec(value.lower, dim, f"{here}.lower")
        hi = vec(value.upper, dim, f"{here}.upper")
        if not all(h > low for low, h in zip(lo, hi, strict=True)):
            raise CaseError(here, _short(value), "upper must exceed lower in every axis")
        return BoxShape(lo, hi)
    if name in ("circle", "sphere"):
        return BallShape(vec(value.center, dim, f"{here}.center"), value.radius)
    if name == "cylinder":
        c = vec(value.center, 3, f"{here}.center")
        return CylinderShape(c, value.radius, value.axis, value.length)
    if name == "polygon":
        return polygon_from_spec(value, here)
    z = vec(value.z, 2, f"{here}.z")
    if not z[1] > z[0]:
        raise CaseError(f"{here}.z", list(z), "needs z0 < z1")
    return ExtrusionShape(polygon_from_spec(value.polygon, f"{here}.polygon"), z)


def _short(value):
    """A spec's value as plain data, for an error line."""
    return value.model_dump() if hasattr(value, "model_dump") else value


def polygon_from_spec(vertices, key: str) -> PolygonShape:
    """A checked :class:`PolygonShape` from a list of [x, y] vertices (a repeated closing
    vertex is dropped); raises :class:`~perifrac.errors.CaseError` naming ``key``."""
    from perifrac.errors import CaseError

    for k, p in enumerate(vertices):
        if len(p) != 2:
            raise CaseError(f"{key}[{k}]", list(p), "a vertex needs 2 components [x, y]")
    v = np.asarray(vertices, dtype=float).reshape(-1, 2)
    if v.shape[0] > 1 and np.array_equal(v[0], v[-1]):
        v = v[:-1]
    if v.shape[0] < 3:
        raise CaseError(key, vertices, "a polygon needs at least 3 vertices")
    hit = polygon_crossing(v)
    if hit is not None:
        i, j = hit
        raise CaseError(
            key,
            vertices,
            f"the polygon crosses itself (edges {i} and {j} meet); give a simple one",
        )
    u = v / float(np.abs(v).max() or 1.0)  # scale-free, so that no product overflows
    x, y = u[:, 0], u[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))  # shoelace formula
    # zero up to the round-off of the shoelace sum, relative to the square of the extent
    if abs(area) <= 1e-12 * float(np.ptp(u, axis=0).max()) ** 2:
        raise CaseError(key, vertices, "the polygon has zero area")
    return PolygonShape(tuple(map(tuple, v.tolist())))


def body_shape(geometry, dim: int):
    """The region of a case's body (:class:`perifrac.schema.Geometry`), checked; None for
    the ``size`` box. Raises :class:`~perifrac.errors.CaseError` naming the key."""
    from perifrac.errors import CaseError

    if geometry.polygon is not None:
        if dim != 2:
            raise CaseError("geometry.polygon", geometry.polygon, "a polygon is 2D; use region")
        return polygon_from_spec(geometry.polygon, "geometry.polygon")
    if geometry.region is not None:
        return region_from_spec(geometry.region, dim, "geometry.region")
    return None


def body_extent(geometry, dim: int) -> list[float]:
    """Edge lengths of the body's bounding box, m: ``geometry.size``, the region's box, or
    the box of the particles a mesh or point file holds."""
    from perifrac.geometry.files import read_body

    imported = read_body(geometry, dim)
    if imported is not None:
        lower, upper = imported.bounds()
        return (upper - lower).tolist()
    shape = body_shape(geometry, dim)
    if shape is None:
        return list(geometry.size[:dim])
    lower, upper = shape.bounds()
    return (upper - lower).tolist()


#: sides of the polygon that outlines a circle in a figure: the chord's sagitta is
#: r (1 - cos(pi / 64)) = 1.2e-3 r, well under a line's width at any figure size
CIRCLE_SIDES = 64


def _outlines(shape) -> list[np.ndarray]:
    """The closed polylines, each shape (k, 2) m, of every primitive's boundary in a 2D
    region (operations: their parts' outlines)."""
    if isinstance(shape, UnionShape | IntersectionShape | DifferenceShape):
        return [o for p in shape.parts for o in _outlines(p)]
    if isinstance(shape, BoxShape):
        (x0, y0), (x1, y1) = shape.lower, shape.upper
        return [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])]
    if isinstance(shape, BallShape):
        t = np.linspace(0.0, 2.0 * np.pi, CIRCLE_SIDES, endpoint=False)
        return [np.asarray(shape.center) + shape.radius * np.stack([np.cos(t), np.sin(t)], 1)]
    return [np.asarray(shape.vertices, dtype=float)]


def boundary_segments(shape, step: float) -> np.ndarray:
    """The boundary of a 2D region as short segments, shape (m, 2, 2) m, for figures.

    Every primitive's outline is cut into pieces of at most ``step`` m; a piece is kept when
    its midpoint lies on the region's boundary (in the closed region, not in its interior,
    with a tolerance of 1e-6 ``step``), so the parts of a subtracted or united primitive's
    outline inside or outside the body are left out.
    """
    pieces = []
    for ring in _outlines(shape):
        a, b = ring, np.roll(ring, -1, axis=0)
        for p, q in zip(a, b, strict=True):
            k = max(1, int(np.ceil(np.linalg.norm(q - p) / step)))
            t = np.linspace(0.0, 1.0, k + 1)[:, None]
            pts = p + t * (q - p)
            pieces.append(np.stack([pts[:-1], pts[1:]], axis=1))
    seg = np.concatenate(pieces)
    mid = seg.mean(axis=1)
    tol = 1e-6 * step  # the round-off of a midpoint on a straight edge, with margin
    on = shape.contains(mid, tol) & ~shape.contains(mid, tol, closed=False)
    return seg[on]
