"""The report's PNG figures: PD beside FEM on one colour scale, damage maps, curves."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perifrac.output.plots import _marker_size, _pyplot

#: contour levels per panel: enough to read the field, few enough to compare PD and FEM
LEVELS = 15


def contour_pairs(
    path: Path, points: np.ndarray, fields: dict[str, tuple[np.ndarray, np.ndarray]], title: str
) -> None:
    """One column per field, PD above FEM, both on the same levels (paper Figs. 5, 6, 8).

    ``fields`` maps a label (e.g. "ux (m)") to (pd, fem) values at ``points`` (n, 2).
    """
    plt = _pyplot()
    span = np.ptp(points, axis=0)
    aspect = span[1] / span[0]
    ncol = len(fields)
    fig, axes = plt.subplots(2, ncol, figsize=(5.2 * ncol, 2 * 4.6 * aspect + 1.2), squeeze=False)
    for c, (label, (pd, fem)) in enumerate(fields.items()):
        lo = min(pd.min(), fem.min())
        hi = max(pd.max(), fem.max())
        levels = np.linspace(lo, hi, LEVELS + 1) if hi > lo else LEVELS
        for r, (name, values) in enumerate((("PD", pd), ("FEM", fem))):
            ax = axes[r, c]
            cs = ax.tricontourf(points[:, 0], points[:, 1], values, levels=levels, cmap="jet")
            ax.set_aspect("equal")
            ax.set_title(f"{name}: {label}", fontsize=9)
            ax.tick_params(labelsize=7)
        fig.colorbar(cs, ax=axes[:, c].tolist(), shrink=0.8)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def damage_maps(path: Path, points: np.ndarray, maps: list[tuple[str, np.ndarray]], title: str):
    """Damage maps side by side, one colour scale [0, 1] (paper Figs. 11, 13, 14, 15); of
    consecutive maps with the same label (a run's last snapshot and its final frame) the last
    is kept."""
    maps = [m for k, m in enumerate(maps) if k + 1 == len(maps) or maps[k + 1][0] != m[0]]
    plt = _pyplot()
    span = np.ptp(points, axis=0)
    aspect = span[1] / span[0]
    n = len(maps)
    ncol = min(n, 4)
    nrow = -(-n // ncol)
    width = 4.0 if aspect > 0.5 else 6.0
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(width * ncol, width * aspect * nrow + 1.0), squeeze=False
    )
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, (label, dmg) in zip(axes.flat, maps, strict=False):
        ax.set_aspect("equal")
        ax.set_xlim(points[:, 0].min(), points[:, 0].max())
        ax.set_ylim(points[:, 1].min(), points[:, 1].max())
        sc = ax.scatter(
            points[:, 0],
            points[:, 1],
            c=dmg,
            s=_marker_size(fig, ax, points),
            marker="s",
            linewidths=0,
            cmap="jet",
            vmin=0.0,
            vmax=1.0,
        )
        ax.set_title(label, fontsize=9)
        ax.tick_params(labelsize=7)
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label="damage")
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def curves(
    path: Path,
    series: list[tuple[str, np.ndarray, np.ndarray, str]],
    xlabel: str,
    ylabel: str,
    title: str,
) -> None:
    """Line plots; each series is (label, x, y, matplotlib format string) (Figs. 9, 10)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for label, x, y, fmt in series:
        ax.plot(x, y, fmt, label=label, markersize=4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
