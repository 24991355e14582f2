"""The geometry drawn over a field plot: the body's outline, holes, pre-cracks and notches as
thin black lines, the fixed and loaded particles as light markers, and the crack path.

A :class:`Scene` is read from the case (its ``geometry``, ``name`` and ``discretization``) and,
for the markers, from the conditions' arrays; it holds no matplotlib object. In 3D, a field is
shown on slices (:class:`Slice`): a plane normal to one axis at a named position, where a
sphere is a circle, a cylinder along the normal a circle, and a pre-crack a segment.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from perifrac.geometry.files import read_body
from perifrac.geometry.imported import spacing
from perifrac.geometry.shapes import body_shape, boundary_segments
from perifrac.output import crack_path, style

#: the damage at which a particle counts as cracked, for the crack-path line of a damage map:
#: the threshold of the crack paths (perifrac.output.crack_path.CRACK_DAMAGE, whose docstring
#: says why 0.35)
CRACK_DAMAGE = crack_path.CRACK_DAMAGE
#: how the overlay looks: geometry lines (black, thin), the crack path, the set markers
LINE = {"color": "black", "linewidth": 0.8}
CRACK_PATH = {"colors": "tab:cyan", "linewidths": 0.9}
MARKERS = {
    "fixed": {"marker": "x", "color": "0.45", "s": 6, "linewidths": 0.4},
    "loaded": {"marker": "+", "color": "tab:red", "s": 6, "linewidths": 0.4, "alpha": 0.6},
}
#: particles marked per set at most: a clamp of 10^5 particles marked one in a few
MAX_MARKERS = 400
AXES = "xyz"


@dataclass
class Slice:
    """The plane ``AXES[normal] = position`` (m) of a 3D body; ``shown`` the two in-plane
    axes, in drawing order."""

    normal: int
    position: float

    @property
    def shown(self) -> tuple[int, int]:
        return tuple(a for a in range(3) if a != self.normal)

    def label(self) -> str:
        a, b = (AXES[k] for k in self.shown)
        return f"{a}{b}-plane at {AXES[self.normal]} = {style.si(self.position, 'm')}"


@dataclass
class Scene:
    """What is drawn beside a field.

    Attributes
    ----------
    name
        Case name.
    dx, m
        Grid spacing (m) and horizon factor.
    lower, upper
        The body's box, shape (d,), m.
    holes
        (centre (d,), radius, axis or None) per hole, m.
    cracks
        Pre-crack points per crack, shape (2, 2) in 2D, (3, 3) in 3D (p0, p1, p2), m.
    roles
        Per particle of the plotted body: 0 free, 1 fixed, 2 loaded, shape (n,); or None.
    outline
        The boundary of a 2D region body as segments, shape (k, 2, 2), m
        (:func:`perifrac.geometry.shapes.boundary_segments`); None draws the box
        ``lower``-``upper`` (the ``size`` box; a 3D region's bounding box).
    pixel
        For a body read from a mesh or a point file, the side of a damage map's pixel, m:
        the particles' median nearest-neighbour distance; None on a lattice (a pixel per
        particle).
    traced
        The outline is traced on a field's image, round the pixels the particles fill
        (:func:`trace`), where no exact outline is known: a body read from a mesh or a point
        file, and a 3D region's slices; elsewhere, and where no image is drawn, the box.
    """

    name: str
    dx: float
    m: float
    lower: np.ndarray
    upper: np.ndarray
    holes: list = field(default_factory=list)
    cracks: list = field(default_factory=list)
    roles: np.ndarray | None = None
    outline: np.ndarray | None = None
    pixel: float | None = None
    traced: bool = False

    @property
    def dim(self) -> int:
        return self.lower.size

    def label(self) -> str:
        """Case name, dx and m, for a title."""
        return style.run_label(self.name, self.dx, self.m)


def scene(case, roles: np.ndarray | None = None) -> Scene:
    """The Scene of a case; ``roles`` per particle as :func:`roles` gives them."""
    disc = case.discretization
    return _scene(case.name, (disc.dx, disc.horizon_factor), case.geometry, case.dim, roles)


def model_scene(model, roles: np.ndarray | None = None) -> Scene:
    """The Scene of a built model, from its settings' geometry (the lattice's box, and no
    holes or pre-cracks, for a model built without a case)."""
    lat = model.lattice
    m = model.horizon / lat.dx
    geometry = model.settings.geometry
    if geometry is not None:
        return _scene(model.settings.name, (lat.dx, m), geometry, lat.dim, roles)
    return Scene(name=model.settings.name, dx=lat.dx, m=m, lower=np.asarray(lat.lower),
                 upper=np.asarray(lat.upper), holes=[], cracks=[], roles=roles)  # fmt: skip


def _scene(name: str, grid: tuple[float, float], g, dim: int, roles) -> Scene:
    """The Scene of geometry ``g`` in ``dim`` dimensions; ``grid`` is (dx m, horizon factor)."""
    dx, m = grid
    shape = body_shape(g, dim)
    outline = None
    imported = read_body(g, dim)
    pixel = None
    if imported is not None:  # a mesh or point file: its box, pixels of its spacing
        lower, upper = imported.bounds()
        pixel = spacing(imported.points)[1]
    elif shape is None:
        size = np.asarray(g.size, dtype=float)
        lower = np.zeros(size.size) if g.origin is None else np.asarray(g.origin, dtype=float)
        upper = lower + size
    else:
        lower, upper = shape.bounds()
        if dim == 2:
            outline = boundary_segments(shape, dx)
    return Scene(
        name=name,
        dx=dx,
        m=m,
        lower=lower,
        upper=upper,
        outline=outline,
        traced=imported is not None or (shape is not None and dim == 3),
        holes=[(np.asarray(h.center, dtype=float), h.radius, h.axis) for h in g.holes],
        cracks=[np.asarray(c.points, dtype=float) for c in g.cracks],
        roles=roles,
        pixel=pixel,
    )


def roles(conditions) -> np.ndarray:
    """Per particle of ``conditions``: 1 where a degree of freedom is held at zero, 2 where a
    load acts (a body force, or a prescribed displacement or velocity that is not zero), else 0;
    shape (n,), int8."""
    c = conditions
    out = np.zeros(c.fixed.shape[0], dtype=np.int8)
    out[np.any(c.fixed != 0, axis=1)] = 1
    driven = (
        (c.b_load != 0.0)
        | (c.b_const != 0.0)
        | (c.u_fix_load != 0.0)
        | (c.u_fix_const != 0.0)
        | (c.u_fix_rate != 0.0)
    )
    out[np.any(driven, axis=1)] = 2
    return out


def slices(scene: Scene) -> list[Slice]:
    """The mid-planes of a 3D body normal to z and to y: the two views of a slab or bar."""
    mid = 0.5 * (scene.lower + scene.upper)
    return [Slice(2, float(mid[2])), Slice(1, float(mid[1]))]


def on_slice(points: np.ndarray, sl: Slice | None, dx: float) -> np.ndarray:
    """Mask of the particles in the layer nearest the slice's plane (all in 2D), shape (n,)."""
    if sl is None:
        return np.ones(points.shape[0], dtype=bool)
    coord = points[:, sl.normal]
    nearest = coord[np.argmin(np.abs(coord - sl.position))]
    return np.abs(coord - nearest) < 0.25 * dx


def shown(points: np.ndarray, sl: Slice | None) -> np.ndarray:
    """The two drawn coordinates of ``points`` (n, d), shape (n, 2)."""
    return points[:, :2] if sl is None else points[:, list(sl.shown)]


def draw(ax, scene: Scene, scale: float, sl: Slice | None = None, mask=None, points=None,
         image=None):  # fmt: skip
    """The outline, holes and pre-cracks of ``scene`` on ``ax``, coordinates times ``scale``
    (m to the axis unit); with ``points`` (n, d) m and ``mask`` (n,), the fixed and loaded
    particles among them as markers. ``image``: the field's (image, extent) as drawn (extent
    in the axis unit), on which a traced outline is drawn (:attr:`Scene.traced`)."""
    from matplotlib.patches import Circle, Rectangle

    axes = (0, 1) if sl is None else sl.shown
    lo, hi = scene.lower[list(axes)] * scale, scene.upper[list(axes)] * scale
    if scene.traced and image is not None:
        trace(ax, *image)
    elif scene.outline is None:
        ax.add_patch(Rectangle(lo, *(hi - lo), fill=False, **LINE))
    else:
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(scene.outline * scale, **LINE))
    for centre, radius, axis in scene.holes:
        c, r = _hole_section(centre, radius, axis, sl)
        if r > 0.0:
            ax.add_patch(Circle(c * scale, r * scale, fill=False, **LINE))
    for crack in scene.cracks:
        seg = crack if sl is None else _crack_section(crack, sl)
        if seg is not None:
            seg = seg[:, list(axes)] if seg.shape[1] == 3 else seg
            ax.plot(seg[:, 0] * scale, seg[:, 1] * scale, **LINE)
    if scene.roles is None or points is None:
        return
    for code, name in ((1, "fixed"), (2, "loaded")):
        pick = scene.roles == code if mask is None else (scene.roles == code) & mask
        idx = np.flatnonzero(pick)
        if idx.size == 0:
            continue
        idx = idx[:: max(1, idx.size // MAX_MARKERS)]
        xy = shown(points[idx], sl) * scale
        ax.scatter(xy[:, 0], xy[:, 1], label=f"{name} particles", zorder=3, **MARKERS[name])


def _hole_section(centre, radius, axis, sl):
    """Centre (2,) and radius of a hole's circle on the drawing plane; radius 0 where the
    plane misses it, or where a cylinder lies in the plane (not drawn)."""
    if sl is None:
        return centre[:2], radius
    shown_axes = list(sl.shown)
    if axis is not None and "xyz".index(axis) != sl.normal:
        return centre[shown_axes], 0.0
    if axis is not None:
        return centre[shown_axes], radius
    off = sl.position - centre[sl.normal]
    return centre[shown_axes], float(np.sqrt(max(radius**2 - off**2, 0.0)))


def _crack_section(crack: np.ndarray, sl: Slice) -> np.ndarray | None:
    """Where a 3D pre-crack (p0, p1, p2: a parallelogram) meets the slice's plane: its two
    end points, shape (2, 3), or None."""
    p0, p1, p2 = crack
    corners = [p0, p1, p1 + p2 - p0, p2]
    hits = []
    for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
        da, db = a[sl.normal] - sl.position, b[sl.normal] - sl.position
        if da == db == 0.0:  # an edge in the plane
            hits += [a, b]
        elif da * db <= 0.0 and da != db:
            hits.append(a + (b - a) * da / (da - db))
    if len(hits) < 2:
        return None
    hits = np.array(hits)
    span = np.ptp(hits, axis=0)
    order = np.argsort(hits[:, int(np.argmax(span))])
    return hits[[order[0], order[-1]]]


def trace(ax, image: np.ndarray, extent: tuple) -> None:
    """The outline of the pixels a body fills on a field's ``image`` (rows, cols; NaN
    outside the body), ``extent`` as for imshow: the line halfway between filled and empty
    pixel centres, holes and notches included."""
    filled = np.pad(np.isfinite(image).astype(float), 1)  # closed at the image's edges
    x0, x1, y0, y1 = extent
    rows, cols = image.shape
    dx, dy = (x1 - x0) / cols, (y1 - y0) / rows
    xs = x0 + (np.arange(cols + 2) - 0.5) * dx
    ys = y0 + (np.arange(rows + 2) - 0.5) * dy
    ax.contour(xs, ys, filled, levels=[0.5], colors=LINE["color"], linewidths=LINE["linewidth"])


def crack_path(ax, image: np.ndarray, extent: tuple) -> bool:
    """The crack path on a damage image: the line where damage reaches :data:`CRACK_DAMAGE`;
    whether there was one to draw. ``image`` (rows, cols), ``extent`` as for imshow."""
    values = np.nan_to_num(image, nan=0.0)
    if values.max() < CRACK_DAMAGE:
        return False
    x0, x1, y0, y1 = extent
    rows, cols = values.shape
    xs = np.linspace(x0, x1, 2 * cols + 1)[1::2]
    ys = np.linspace(y0, y1, 2 * rows + 1)[1::2]
    ax.contour(xs, ys, values, levels=[CRACK_DAMAGE], **CRACK_PATH)
    return True
