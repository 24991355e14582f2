"""Recursive coordinate bisection (RCB) of the particles, balanced by their bond counts.

Each cut splits a group of particles across the longest side of its bounding box, at the
point where the bond counts on either side stand in the ratio of the ranks given to each
side, moved to the nearest lattice plane so no plane is split where that can be avoided.
The result depends only on the positions and weights, never on the rank that computes it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def bond_counts(points: np.ndarray, radius: float, lo: int, hi: int) -> np.ndarray:
    """Neighbours within ``radius`` of particles lo .. hi - 1 (pre-cracks ignored: these are
    load-balance weights only), shape (hi - lo,), int64."""
    tree = cKDTree(points)
    return tree.query_ball_point(points[lo:hi], radius, return_length=True).astype(np.int64) - 1


def rcb(points: np.ndarray, weights: np.ndarray, parts: int) -> np.ndarray:
    """The part (rank) of every particle.

    Parameters
    ----------
    points
        Reference positions, shape (n, d), m.
    weights
        Work per particle (its bond count), shape (n,).
    parts
        Number of parts P >= 1.

    Returns
    -------
    np.ndarray
        Part of each particle, 0 .. P - 1, shape (n,), int32.
    """
    owner = np.zeros(points.shape[0], dtype=np.int32)
    _split(points, weights.astype(np.float64) + 1.0, np.arange(points.shape[0]), 0, parts, owner)
    return owner


def _split(points, weights, idx, first, parts, owner) -> None:
    if parts == 1:
        owner[idx] = first
        return
    x = points[idx]
    axis = int(np.argmax(x.max(axis=0) - x.min(axis=0)))
    order = np.lexsort((idx, x[:, axis]))  # by coordinate, ties by global index
    idx = idx[order]
    coord = x[order, axis]
    cum = np.cumsum(weights[idx])
    left = parts // 2
    cut = int(np.searchsorted(cum, cum[-1] * left / parts))
    cut = min(max(cut, 1), idx.size - 1)
    planes = np.flatnonzero(np.diff(coord) > 0) + 1  # indices where a new plane starts
    if planes.size:
        best = planes[np.argmin(np.abs(planes - cut))]
        if 0 < best < idx.size:
            cut = int(best)
    _split(points, weights, idx[:cut], first, left, owner)
    _split(points, weights, idx[cut:], first + left, parts - left, owner)
