"""PNG plots of a run: damage map, displacement contours, load-probe curve (matplotlib).

matplotlib is imported inside each function, with the non-interactive Agg backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perifrac.output.rundir import write_file


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> None:
    """Write a figure as PNG, atomically and never through a symlink, and close it."""
    try:
        write_file(path, lambda f: fig.savefig(f, format="png", dpi=120))
    finally:
        plt.close(fig)


def _plane(points: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """2D points as they are; 3D points on the layer nearest the mid-plane z."""
    if points.shape[1] == 2:
        return points, values
    z = points[:, 2]
    mid = z[np.argmin(np.abs(z - 0.5 * (z.min() + z.max())))]
    keep = np.isclose(z, mid)
    return points[keep, :2], values[keep]


def _marker_size(fig, ax, points: np.ndarray) -> float:
    """Marker area (pt^2) so that lattice particles about tile the axes."""
    span = np.ptp(points[:, 0]) or 1.0
    n_across = max(1, np.unique(np.round(points[:, 0], 12)).size)
    width_pt = fig.get_size_inches()[0] * 72 * ax.get_position().width
    return max(0.05, (width_pt / n_across) ** 2 * (1.0 if span else 1.0))


def plot_damage(path: Path, points: np.ndarray, damage: np.ndarray, title: str) -> None:
    """Damage map (paper Eq. 5) on the reference configuration."""
    plt = _pyplot()
    p, v = _plane(points, damage)
    aspect = np.ptp(p[:, 1]) / max(np.ptp(p[:, 0]), 1e-30)
    fig, ax = plt.subplots(figsize=(8, max(2.0, min(8.0, 8 * aspect)) + 0.8))
    sc = ax.scatter(
        p[:, 0],
        p[:, 1],
        c=v,
        s=_marker_size(fig, ax, p),
        marker="s",
        cmap="inferno_r",
        vmin=0.0,
        vmax=max(0.5, float(v.max())),
        linewidths=0,
    )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    fig.colorbar(sc, ax=ax, label="damage", shrink=0.8)
    fig.tight_layout()
    _save(plt, fig, path)


def plot_displacement(path: Path, points: np.ndarray, u: np.ndarray, title: str) -> None:
    """Filled contours of each displacement component (m)."""
    plt = _pyplot()
    d = min(u.shape[1], 2)
    p, _ = _plane(points, u[:, 0])
    aspect = np.ptp(p[:, 1]) / max(np.ptp(p[:, 0]), 1e-30)
    fig, axes = plt.subplots(d, 1, figsize=(8, d * (max(1.8, min(6.0, 7 * aspect)) + 0.9)))
    for a, ax in enumerate(np.atleast_1d(axes)):
        p, v = _plane(points, u[:, a])
        if np.ptp(v) > 0:
            cs = ax.tricontourf(p[:, 0], p[:, 1], v, levels=20, cmap="viridis")
            fig.colorbar(cs, ax=ax, label=f"u{'xyz'[a]} (m)", shrink=0.9)
        else:
            ax.scatter(p[:, 0], p[:, 1], s=1, c="0.5")
        ax.set_aspect("equal")
        ax.set_title(f"{title}: u{'xyz'[a]}")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.tight_layout()
    _save(plt, fig, path)


def plot_load_curve(
    path: Path,
    load: np.ndarray,
    probe: np.ndarray,
    probe_label: str,
    load_label: str,
    reference: tuple[np.ndarray, np.ndarray, str] | None = None,
) -> None:
    """Applied load against a probe displacement."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(probe, load, "o-", ms=3, label="perifrac")
    if reference is not None:
        ax.plot(reference[0], reference[1], "k--", label=reference[2])
    ax.set_xlabel(probe_label)
    ax.set_ylabel(load_label)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    _save(plt, fig, path)
