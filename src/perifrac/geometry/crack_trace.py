"""Which particles are cracked, and their clusters: the first two steps of reading a crack
path from a damage field (:mod:`perifrac.output.crack_path`, whose module docstring gives
the threshold's derivation), low enough in the layers for the model's gauges
(:mod:`perifrac.gauges`) to use."""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

#: damage at which a particle counts as cracked: between 0.39 (the rows either side of a cut,
#: horizon 3 dx) and 0.19 (the rows beyond), see perifrac.output.crack_path's docstring
CRACK_DAMAGE = 0.35
#: link distance of a cluster, in particle spacings: above the diagonal spacing sqrt(2),
#: below 2
LINK_FACTOR = 1.5


def cracked(damage: np.ndarray, threshold: float = CRACK_DAMAGE) -> np.ndarray:
    """Which particles are cracked: boolean mask ``damage >= threshold``, shape (n,)."""
    return np.asarray(damage, dtype=float) >= threshold


def clusters(points: np.ndarray, mask: np.ndarray, dx: float) -> np.ndarray:
    """Connected clusters of the masked particles.

    Two masked particles are linked when they are closer than ``LINK_FACTOR * dx``; a cluster
    is a connected component of these links.

    Parameters
    ----------
    points
        Particle positions, shape (n, d), m.
    mask
        Particles to cluster, boolean, shape (n,).
    dx
        Particle spacing, m.

    Returns
    -------
    np.ndarray
        Cluster label of each particle, int, shape (n,): 0, 1, ... for masked particles, -1 for
        the others.
    """
    mask = np.asarray(mask, dtype=bool)
    labels = np.full(mask.shape[0], -1, dtype=int)
    index = np.flatnonzero(mask)
    if index.size == 0:
        return labels
    pairs = cKDTree(points[index]).query_pairs(LINK_FACTOR * dx, output_type="ndarray")
    m = index.size
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, labels[index] = connected_components(graph, directed=False)
    return labels
