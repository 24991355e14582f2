"""The report's PNG figures, in the paper's layouts: PD above FEM on one colour scale per
column (Figs. 5, 6, 8), damage maps in a row of stages (Figs. 11, 13-15), and curves
(Figs. 9, 10), with the paper's numbers marked where it gives them.

The look (colormaps, SI labels, grids, saving) is :mod:`perifrac.output.style`'s, and the
geometry drawn on the fields :mod:`perifrac.output.overlay`'s, as for a run's own PNGs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perifrac.output import overlay, style
from perifrac.output.plots import lattice_image, scaled_axis, split_label

#: contour levels per panel: enough to read the field, few enough to compare PD and FEM
LEVELS = 15
#: how the paper's own numbers are drawn on a curve plot: points and levels
PAPER_MARK = {"marker": "*", "ms": 11, "color": "tab:red", "ls": "none", "zorder": 4}
PAPER_LEVEL = {"color": "tab:red", "ls": "-.", "lw": 1.0}
PAPER_BOX = {"facecolor": "white", "edgecolor": "tab:red", "alpha": 0.85, "pad": 2}


def _panel(k: int) -> str:
    """The paper's panel letter: (a), (b), ..."""
    return f"({chr(ord('a') + k)})"


def _spacing(points: np.ndarray) -> float:
    """The lattice spacing of ``points`` (n, 2): the smallest step between distinct x."""
    xs = np.unique(np.round(points[:, 0], 12))
    return float(np.min(np.diff(xs))) if xs.size > 1 else 1.0


def contour_pairs(
    path: Path,
    points: np.ndarray,
    fields: dict[str, tuple[np.ndarray, np.ndarray]],
    title: str,
    scene: overlay.Scene | None = None,
    paper: dict[str, str] | None = None,
) -> None:
    """One column per field, PD above FEM on the same levels and colour bar (paper Figs. 5, 6,
    8: "(a) horizontal, (b) vertical displacement; upper: PD, lower: FEM").

    ``fields`` maps a label with its unit (e.g. "ux (m)") to (pd, fem) values at ``points``
    (n, 2) m; ``scene`` draws the body's outline and sets; ``paper`` maps a label to the
    paper's number for it, written in the PD panel.
    """
    plt = style.pyplot()
    from matplotlib.ticker import MaxNLocator

    span = np.ptp(points, axis=0)
    aspect = span[1] / span[0]
    ncol = len(fields)
    length, unit = style.axis_unit(span, "m")
    fig, axes = plt.subplots(
        2,
        ncol,
        figsize=(style.PANEL_WIDTH * ncol + 1.0, 2 * style.PANEL_WIDTH * aspect + 1.2),
        squeeze=False,
        layout="constrained",
    )
    xy = points * length
    for c, (label, (pd, fem)) in enumerate(fields.items()):
        factor, cbar = scaled_axis(label, np.concatenate([pd, fem]))
        name, _ = split_label(label)
        lo = min(pd.min(), fem.min()) * factor
        hi = max(pd.max(), fem.max()) * factor
        levels = np.linspace(lo, hi, LEVELS + 1) if hi > lo else LEVELS
        for r, (source, values) in enumerate((("PD", pd), ("FEM", fem))):
            ax = axes[r, c]
            cs = ax.tricontourf(xy[:, 0], xy[:, 1], values * factor, levels=levels,
                                cmap=style.FIELD_CMAP)  # fmt: skip
            if scene is not None:  # the outline on the body's faces, beyond the particles
                overlay.draw(ax, scene, length)
                ax.set_xlim(scene.lower[0] * length, scene.upper[0] * length)
                ax.set_ylim(scene.lower[1] * length, scene.upper[1] * length)
            ax.set_aspect("equal")
            ax.set_title(f"{_panel(c)} {name}, {source}", fontsize=style.TITLE_SIZE)
            ax.set_xlabel(f"x ({unit})", fontsize=style.TICK_SIZE)
            ax.set_ylabel(f"y ({unit})", fontsize=style.TICK_SIZE)
            style.tidy(ax)
            if source == "PD" and paper and label in paper:
                ax.text(0.02, 0.06, f"paper: {paper[label]}", transform=ax.transAxes,
                        fontsize=style.TICK_SIZE, bbox=PAPER_BOX)  # fmt: skip
        fig.colorbar(cs, ax=axes[:, c].tolist(), shrink=0.8, label=cbar, ticks=MaxNLocator(6))
    fig.suptitle(title, fontsize=style.SUPTITLE_SIZE)
    style.save(fig, path)


def damage_maps(
    path: Path,
    points: np.ndarray,
    maps: list[tuple[str, np.ndarray]],
    title: str,
    scene: overlay.Scene | None = None,
) -> None:
    """Damage maps as the paper's stages (a), (b), ... on one scale [0, 1], white where intact,
    the crack path outlined, on a grid sized to the panel count (paper Figs. 11, 13, 14, 15);
    of consecutive maps with the same label (a run's last snapshot and its final frame) the
    last is kept. ``points`` (n, 2) m; ``scene`` draws the body's outline, notch and sets."""
    maps = [m for k, m in enumerate(maps) if k + 1 == len(maps) or maps[k + 1][0] != m[0]]
    plt = style.pyplot()
    span = np.ptp(points, axis=0)
    aspect = span[1] / span[0]
    n = len(maps)
    nrow, ncol = style.panel_grid(n, aspect)
    width, height = style.panel_size(aspect, ncol)
    length, unit = style.axis_unit(span, "m")
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(width * ncol + 1.0, height * nrow + 1.0), squeeze=False,
        layout="constrained",
    )  # fmt: skip
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    dx = scene.dx if scene is not None else _spacing(points)
    cmap = style.damage_cmap()
    for k, (ax, (label, dmg)) in enumerate(zip(axes.flat, maps, strict=False)):
        img, extent = lattice_image(points, dmg, dx)
        extent = tuple(e * length for e in extent)
        image = ax.imshow(img, origin="lower", extent=extent, cmap=cmap, vmin=0.0, vmax=1.0,
                          interpolation="nearest")  # fmt: skip
        overlay.crack_path(ax, img, extent)
        if scene is not None:
            overlay.draw(ax, scene, length)
        ax.set_aspect("equal")
        ax.set_title(f"{_panel(k)} {label}", fontsize=style.TITLE_SIZE)
        ax.set_xlabel(f"x ({unit})", fontsize=style.TICK_SIZE)
        ax.set_ylabel(f"y ({unit})", fontsize=style.TICK_SIZE)
        style.tidy(ax)
    fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.8, label="damage")
    fig.suptitle(
        f"{title}\ncrack path: damage >= {overlay.CRACK_DAMAGE:g}", fontsize=style.SUPTITLE_SIZE
    )
    style.save(fig, path)


def curves(
    path: Path,
    series: list[tuple[str, np.ndarray, np.ndarray, str]],
    xlabel: str,
    ylabel: str,
    title: str,
    paper: list[tuple[str, float | None, float]] | None = None,
) -> None:
    """Line plots; each series is (label, x, y, matplotlib format string) (Figs. 9, 10).

    ``paper`` marks the paper's numbers: (label, x, y) as a star at (x, y), or with x None as
    a level line at y, in the axes' units.
    """
    plt = style.pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for label, x, y, fmt in series:
        ax.plot(x, y, fmt, label=label, markersize=4)
    for label, x, y in paper or []:
        if x is None:
            ax.axhline(y, label=label, **PAPER_LEVEL)
        else:
            ax.plot([x], [y], label=label, **PAPER_MARK)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=style.TICK_SIZE + 1)
    ax.set_title(title, fontsize=style.SUPTITLE_SIZE)
    fig.tight_layout()
    style.save(fig, path)
