"""PNG plots of a run: damage map, deformed displacement view, load-probe curve (matplotlib).

Every figure takes its look from :mod:`perifrac.output.style` and its geometry from a
:class:`perifrac.output.overlay.Scene`. A 2D body is drawn whole; a 3D body on labelled
mid-plane slices, and its damage also as a 3D scatter of the damaged particles. matplotlib is
imported inside each function, with the non-interactive Agg backend.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from perifrac.output import overlay, style
from perifrac.output.overlay import Scene, Slice

#: the auto deformation scale draws the largest displacement at this fraction of the body's
#: largest extent (a cantilever's tip then drops by a tenth of its length: the bending reads,
#: the outline stays recognisable)
AUTO_DEFORMATION = 0.1
#: auto scales are rounded down to 1, 2 or 5 times a power of ten (a magnification a reader can
#: quote)
NICE = (1.0, 2.0, 5.0)
#: a triangle of the reference lattice with an edge longer than this many dx bridges a hole or
#: a notch's gap, and is not drawn (the lattice's diagonal is sqrt(2) dx in 2D)
MAX_EDGE = 1.5
#: damaged particles in the 3D scatter: damage above this (any broken bond shows)
SCATTER_DAMAGE = 0.0
COMPONENTS = "xyz"


def deformation_factor(points: np.ndarray, u: np.ndarray, requested: float | str) -> float:
    """The magnification of a deformed view: ``requested`` as given, or for ``"auto"`` the
    largest 1-2-5 number that draws max |u| within :data:`AUTO_DEFORMATION` of the body's
    largest extent (at least 1: a large displacement is drawn true to scale)."""
    if requested != "auto":
        return float(requested)
    top = float(np.max(np.linalg.norm(u, axis=1))) if u.size else 0.0
    extent = float(np.max(np.ptp(points, axis=0))) if points.size else 0.0
    if top == 0.0 or extent == 0.0:
        return 1.0
    target = AUTO_DEFORMATION * extent / top
    if target <= 1.0:
        return 1.0
    power = 10.0 ** np.floor(np.log10(target))
    return float(max(n * power for n in NICE if n * power <= target))


def lattice_image(xy: np.ndarray, values: np.ndarray, dx: float) -> tuple[np.ndarray, tuple]:
    """Values of lattice particles as an image, one pixel per particle: (rows, cols) with NaN
    where no particle sits, and its extent (left, right, bottom, top) in m, for imshow.
    ``xy`` (n, 2) m on a lattice of spacing ``dx``, or a perturbed one
    (``geometry.perturbation`` < 1/2): each particle gets the pixel of its own site.

    The sites are offset from the origin by the circular mean of the positions modulo dx per
    axis (exactly the common offset on a lattice; on a perturbed one the offsets, uniform and
    symmetric about the sites, average out), and a particle's site is its nearest one.
    Rounding from the lowest particle instead would shift every particle of a perturbed
    lattice by the lowest one's offset, and those beyond half a cell from it into their
    neighbour's pixel, leaving gaps.
    """
    phase = (2.0 * np.pi / dx) * xy
    offset = (
        dx / (2.0 * np.pi) * np.arctan2(np.sin(phase).mean(axis=0), np.cos(phase).mean(axis=0))
    )
    site = np.rint((xy - offset) / dx).astype(np.int64)
    first = site.min(axis=0)
    ij = site - first
    shape = ij.max(axis=0) + 1
    image = np.full((shape[1], shape[0]), np.nan)
    image[ij[:, 1], ij[:, 0]] = values
    left, bottom = offset + (first - 0.5) * dx
    right, top = offset + (first + shape - 0.5) * dx
    return image, (left, right, bottom, top)


def scattered_image(xy: np.ndarray, values: np.ndarray, pixel: float) -> tuple[np.ndarray, tuple]:
    """Values of particles off a lattice as an image of square pixels of side ``pixel`` (m):
    each pixel the value of the particle nearest its centre, NaN where none lies closer than
    the largest distance from a particle to its nearest neighbour (outside the body, in a
    hole or a notch); and its extent (left, right, bottom, top) in m, as
    :func:`lattice_image`."""
    from scipy.spatial import cKDTree

    tree = cKDTree(xy)
    reach = float(tree.query(xy, k=2)[0][:, 1].max()) if xy.shape[0] > 1 else pixel

    lo = xy.min(axis=0) - 0.5 * pixel
    count = np.maximum(np.ceil((xy.max(axis=0) + 0.5 * pixel - lo) / pixel), 1).astype(int)
    cx = lo[0] + (np.arange(count[0]) + 0.5) * pixel
    cy = lo[1] + (np.arange(count[1]) + 0.5) * pixel
    centres = np.stack(np.meshgrid(cx, cy), -1).reshape(-1, 2)  # rows along y
    dist, nearest = tree.query(centres)
    image = np.where(dist <= reach, values[nearest], np.nan).reshape(count[1], count[0])
    return image, (lo[0], lo[0] + count[0] * pixel, lo[1], lo[1] + count[1] * pixel)


def split_label(label: str) -> tuple[str, str]:
    """A label ``"name (unit)"`` as (name, unit); without a unit in brackets, (label, "")."""
    found = re.fullmatch(r"(.*?)\s*\(([^()]*)\)\s*", label)
    return (found.group(1), found.group(2)) if found else (label, "")


def scaled_axis(label: str, values: np.ndarray) -> tuple[float, str]:
    """The factor for ``values`` and the axis label with a prefixed unit: ``"tip uy (m)"``
    over micrometres -> (1e6, "tip uy (um)"). Units other than m, N, Pa, s, J are kept."""
    name, unit = split_label(label)
    if unit not in ("m", "N", "Pa", "s", "J"):
        return 1.0, label
    factor, prefixed = style.axis_unit(values, unit)
    return factor, f"{name} ({prefixed})"


def _views(scene: Scene) -> list[Slice | None]:
    """The 2D body whole, or a 3D body's labelled slices."""
    return [None] if scene.dim == 2 else overlay.slices(scene)


def _length_unit(scene: Scene) -> tuple[float, str]:
    return style.axis_unit(scene.upper - scene.lower, "m")


def _frame(ax, sl: Slice | None, unit: str) -> None:
    """Axis labels with units, equal aspect, the view's title."""
    a, b = (0, 1) if sl is None else sl.shown
    ax.set_xlabel(f"{COMPONENTS[a]} ({unit})", fontsize=style.TICK_SIZE + 1)
    ax.set_ylabel(f"{COMPONENTS[b]} ({unit})", fontsize=style.TICK_SIZE + 1)
    ax.set_aspect("equal")
    style.tidy(ax)


def _figure(panels: int, aspect: float, extra: float = 0.9):
    """A figure of ``panels`` panels of height/width ``aspect`` on a grid sized to them, with
    ``extra`` inches of height for the titles; its axes, flat, the unused ones hidden."""
    plt = style.pyplot()
    nrow, ncol = style.panel_grid(panels, aspect)
    width, height = style.panel_size(aspect, ncol)
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(width * ncol + 0.9, height * nrow + extra),
        squeeze=False,
        layout="constrained",
    )
    for ax in axes.flat[panels:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:panels]), (nrow, ncol)


def _aspect(scene: Scene, sl: Slice | None) -> float:
    span = scene.upper - scene.lower
    a, b = (0, 1) if sl is None else sl.shown
    return float(span[b] / max(span[a], 1e-30))


def plot_damage(
    path: Path, points: np.ndarray, damage: np.ndarray, scene: Scene, when: str, window=None
):
    """Damage map (paper Eq. 5) on the reference configuration, white where intact, with the
    geometry, the crack path and the fixed and loaded particles; a 3D body on its mid-plane
    slices and as a 3D scatter of the damaged particles. ``points`` (n, d) m, ``damage``
    (n,); ``when`` names the time or load ("load 10.9 kN"). ``window``: a zoom, the corners
    [[x0, y0], [x1, y1]] (m) of the part shown (``output.zoom``): of the xy view alone, a 3D
    body's mid-plane normal to z."""
    views = _views(scene)
    scale, unit = _length_unit(scene)
    cmap = style.damage_cmap()
    zoom = None if window is None else np.asarray(window, dtype=float)
    if zoom is not None:
        views = views[:1]
        scale, unit = style.axis_unit(zoom[1] - zoom[0], "m")
    n_panels = len(views) + (scene.dim == 3 and zoom is None)
    aspect = max(_aspect(scene, v) for v in views)
    if zoom is not None:
        aspect = float((zoom[1, 1] - zoom[0, 1]) / (zoom[1, 0] - zoom[0, 0]))
    fig, axes, grid = _figure(n_panels, aspect)
    image = None
    for ax, sl in zip(axes, views, strict=False):
        keep = overlay.on_slice(points, sl, scene.dx)
        if zoom is not None:  # the window's particles, and a margin of pixels round it
            margin = 2.0 * (scene.pixel or scene.dx)
            xy_all = overlay.shown(points, sl)
            keep &= np.all((xy_all >= zoom[0] - margin) & (xy_all <= zoom[1] + margin), axis=1)
            if not keep.any():
                continue
        xy = overlay.shown(points[keep], sl)
        if scene.pixel is None:
            img, extent = lattice_image(xy, damage[keep], scene.dx)
        else:
            img, extent = scattered_image(xy, damage[keep], scene.pixel)
        extent = tuple(e * scale for e in extent)
        image = ax.imshow(img, origin="lower", extent=extent, cmap=cmap, vmin=0.0, vmax=1.0,
                          interpolation="nearest")  # fmt: skip
        overlay.crack_path(ax, img, extent)
        overlay.draw(ax, scene, scale, sl, keep, points, image=(img, extent))
        _frame(ax, sl, unit)
        if zoom is not None:
            ax.set_xlim(zoom[0, 0] * scale, zoom[1, 0] * scale)
            ax.set_ylim(zoom[0, 1] * scale, zoom[1, 1] * scale)
        if sl is not None:
            ax.set_title(sl.label(), fontsize=style.TITLE_SIZE)
    if scene.dim == 3 and zoom is None:
        axes[-1].remove()
        _damage_scatter(fig, (*grid, n_panels), points, damage, scene, (scale, unit), cmap)
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        fig.legend(
            handles, labels, loc="outside lower left", fontsize=style.TICK_SIZE, frameon=False
        )
    if image is not None:
        fig.colorbar(image, ax=axes[: len(views)], label="damage", shrink=0.8)
    where = ""
    if zoom is not None:
        (x0, y0), (x1, y1) = zoom
        where = (f", zoom x {style.si(x0, 'm')} to {style.si(x1, 'm')}, "
                 f"y {style.si(y0, 'm')} to {style.si(y1, 'm')}")  # fmt: skip
        if image is None:
            axes[0].text(0.5, 0.5, "no particle in this window", ha="center",
                         transform=axes[0].transAxes)  # fmt: skip
    fig.suptitle(
        f"{scene.label()}: damage, {when}{where}\ncrack path: damage >= {overlay.CRACK_DAMAGE:g}",
        fontsize=style.SUPTITLE_SIZE,
    )
    style.save(fig, path)


def _damage_scatter(fig, where, points, damage, scene, length, cmap):
    """The last panel of a 3D damage figure, at ``where`` (rows, columns, index): the damaged
    particles in 3D, in the body's box; ``length`` is (factor, unit) of the axes."""
    scale, unit = length
    ax = fig.add_subplot(*where, projection="3d")
    hit = damage > SCATTER_DAMAGE
    p = points[hit] * scale
    ax.scatter(p[:, 0], p[:, 1], p[:, 2], c=damage[hit], cmap=cmap, vmin=0.0, vmax=1.0, s=2,
               depthshade=False)  # fmt: skip
    lo, hi = scene.lower * scale, scene.upper * scale
    for a in range(3):  # the box's twelve edges: along axis a at the four corners of the others
        b, c = (k for k in range(3) if k != a)
        for vb in (lo[b], hi[b]):
            for vc in (lo[c], hi[c]):
                ends = np.empty((2, 3))
                ends[:, a] = lo[a], hi[a]
                ends[:, b], ends[:, c] = vb, vc
                ax.plot(*ends.T, **overlay.LINE)
    ax.set_xlabel(f"x ({unit})", fontsize=style.TICK_SIZE)
    ax.set_ylabel(f"y ({unit})", fontsize=style.TICK_SIZE)
    ax.set_zlabel(f"z ({unit})", fontsize=style.TICK_SIZE)
    ax.tick_params(labelsize=style.TICK_SIZE - 1)
    ax.set_title(f"damaged particles ({int(hit.sum())})", fontsize=style.TITLE_SIZE)


def _triangulation(xy: np.ndarray, moved: np.ndarray, dx: float):
    """The reference lattice's Delaunay triangles drawn at the ``moved`` positions, those that
    bridge a hole or gap (an edge over :data:`MAX_EDGE` dx) masked. ``xy``, ``moved`` (n, 2)."""
    from matplotlib.tri import Triangulation

    ref = Triangulation(xy[:, 0], xy[:, 1])
    t = ref.triangles
    edges = np.stack([xy[t[:, k]] - xy[t[:, (k + 1) % 3]] for k in range(3)])
    long = np.max(np.linalg.norm(edges, axis=2), axis=0) > MAX_EDGE * dx
    return Triangulation(moved[:, 0], moved[:, 1], triangles=t, mask=long)


def plot_displacement(
    path: Path, points: np.ndarray, u: np.ndarray, scene: Scene, when: str, factor: float | str
) -> float:
    """Each displacement component on the deformed body, magnified ``factor`` times (``"auto"``:
    :func:`deformation_factor`), over the reference outline; a 3D body on its mid-plane
    normal to z. ``points``, ``u`` (n, d) m. Returns the magnification used."""
    factor = deformation_factor(points, u, factor)
    sl = None if scene.dim == 2 else overlay.slices(scene)[0]
    keep = overlay.on_slice(points, sl, scene.dx)
    xy, uv = overlay.shown(points[keep], sl), u[keep]
    scale, unit = _length_unit(scene)
    d = u.shape[1]
    fig, axes, _ = _figure(d, _aspect(scene, sl) * 1.15)
    tri = None
    if xy.shape[0] >= 3 and np.ptp(xy[:, 0]) > 0 and np.ptp(xy[:, 1]) > 0:
        tri = _triangulation(xy * scale, (xy + factor * overlay.shown(uv, sl)) * scale,
                             scene.dx * scale)  # fmt: skip
    for a, ax in enumerate(axes):
        values = uv[:, a]
        vscale, vunit = style.axis_unit(values, "m")
        if tri is not None and np.ptp(values) > 0:
            mesh = ax.tripcolor(tri, values * vscale, shading="gouraud", cmap=style.FIELD_CMAP)
            fig.colorbar(mesh, ax=ax, label=f"u{COMPONENTS[a]} ({vunit})", shrink=0.9)
        else:
            moved = (xy + factor * overlay.shown(uv, sl)) * scale
            ax.scatter(moved[:, 0], moved[:, 1], s=1, c="0.5", label="_particles")
            same = f"u{COMPONENTS[a]} = {style.si(float(values.mean()), 'm')} everywhere"
            ax.text(0.02, 0.95, same, transform=ax.transAxes, fontsize=style.TICK_SIZE, va="top")
        overlay.draw(ax, scene, scale, sl, keep, points + factor * u)
        _frame(ax, sl, unit)
        ax.autoscale_view()
        ax.set_title(f"u{COMPONENTS[a]}", fontsize=style.TITLE_SIZE)
    where = "" if sl is None else f", {sl.label()}"
    fig.suptitle(
        f"{scene.label()}: displacement, {when}{where}\ndeformed shape x {style.number(factor)}"
        " (black: undeformed outline)",
        fontsize=style.SUPTITLE_SIZE,
    )
    style.save(fig, path)
    return factor


def plot_load_curve(
    path: Path, load: np.ndarray, probe: np.ndarray, probe_label: str, load_label: str,
    title: str, reference: tuple[np.ndarray, np.ndarray, str] | None = None,
) -> None:  # fmt: skip
    """Applied load against a probe displacement, each axis in a prefixed SI unit; with
    ``reference`` (x, y in the same SI units, its label) that curve beside it."""
    plt = style.pyplot()
    fx, xlabel = scaled_axis(probe_label, probe)
    fy, ylabel = scaled_axis(load_label, load)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(probe * fx, load * fy, "o-", ms=3, label="perifrac")
    if reference is not None:
        rx, ry, rlabel = reference
        ax.plot(rx * fx, ry * fy, "k--", lw=1.5, label=rlabel)
    _finish_curve(fig, ax, (xlabel, ylabel), title, path)


def _finish_curve(fig, ax, labels: tuple[str, str], title: str, path: Path) -> None:
    """Axis labels, grid, legend and title of a one-panel curve plot, then save it."""
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=style.TICK_SIZE + 1)
    ax.set_title(title, fontsize=style.SUPTITLE_SIZE)
    fig.tight_layout()
    style.save(fig, path)


def plot_traction_separation(
    path: Path, opening: np.ndarray, traction: np.ndarray, title: str
) -> None:
    """A softening law's cohesive curve: the traction across a lattice plane against its
    opening (:func:`perifrac.material.softening.traction_separation`), its area (the
    fracture energy) in the legend; each axis in a prefixed SI unit."""
    plt = style.pyplot()
    fx, xlabel = scaled_axis("opening w (m)", opening)
    fy, ylabel = scaled_axis("traction (Pa)", traction)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    area = float(np.trapezoid(traction, opening))
    ax.plot(opening * fx, traction * fy, "-", lw=2,
            label=f"bonds across a plane: area {area:.4g} J/m^2")  # fmt: skip
    _finish_curve(fig, ax, (xlabel, ylabel), title, path)
