"""Neighbour search: every pair within the horizon, minus those cut by a pre-crack, as CSR.

The pairs come from scipy's k-d tree; the CSR arrays are built by scipy.sparse, which sorts
each particle's neighbours by index.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from perifrac.bonds.volumes import HORIZON_TOLERANCE
from perifrac.geometry.cracks import Crack


@dataclass(frozen=True)
class BondFamily:
    """Bonds in CSR form: particle i's neighbours are ``indices[indptr[i]:indptr[i+1]]``.

    Each bond appears twice, once from each end (a "bond entry").

    Attributes
    ----------
    indptr
        Row pointers, shape (n + 1,), int64.
    indices
        Neighbour indices, shape (nb,), int32.
    lengths
        Reference bond lengths |xi|, shape (nb,), m.
    """

    indptr: np.ndarray
    indices: np.ndarray
    lengths: np.ndarray

    @property
    def n_entries(self) -> int:
        return self.indices.size

    @property
    def n_bonds(self) -> int:
        """Bonds counted once."""
        return self.indices.size // 2

    def rows(self) -> np.ndarray:
        """Owning particle of each entry, shape (nb,)."""
        return np.repeat(np.arange(self.indptr.size - 1), np.diff(self.indptr))

    def mirror(self) -> np.ndarray:
        """For each entry i->j, the index of the entry j->i, shape (nb,)."""
        rows = self.rows()
        key_ij = rows.astype(np.int64) * (self.indptr.size) + self.indices
        key_ji = self.indices.astype(np.int64) * (self.indptr.size) + rows
        order = np.argsort(key_ij)
        return order[np.searchsorted(key_ij[order], key_ji)]


def find_bonds(points: np.ndarray, horizon: float, cracks: tuple[Crack, ...] = ()) -> BondFamily:
    """All pairs with |x_j - x_i| <= horizon that no pre-crack cuts.

    Parameters
    ----------
    points
        Reference positions, shape (n, d), m.
    horizon
        delta, m.
    cracks
        Pre-cracks; a bond crossing one is not created.
    """
    n = points.shape[0]
    tree = cKDTree(points)
    pairs = tree.query_pairs(horizon * (1.0 + HORIZON_TOLERANCE), output_type="ndarray")
    if cracks and pairs.size:
        a = points[pairs[:, 0]]
        b = points[pairs[:, 1]]
        cut = np.zeros(pairs.shape[0], dtype=bool)
        for crack in cracks:
            cut |= crack.cuts(a, b)
        pairs = pairs[~cut]
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    mat = sp.csr_matrix((np.ones(i.size, dtype=np.int8), (i, j)), shape=(n, n))
    mat.sort_indices()
    indptr = mat.indptr.astype(np.int64)
    indices = mat.indices.astype(np.int32)
    rows = np.repeat(np.arange(n), np.diff(indptr))
    lengths = np.linalg.norm(points[indices] - points[rows], axis=1)
    return BondFamily(indptr=indptr, indices=indices, lengths=lengths)


def isolated(points: np.ndarray, horizon: float) -> np.ndarray:
    """Particles with no other within the horizon (those :func:`find_bonds` gives no bond,
    pre-cracks aside), shape (n,), bool; ``points`` shape (n, d), m."""
    if points.shape[0] < 2:
        return np.ones(points.shape[0], dtype=bool)
    dist, _ = cKDTree(points).query(points, k=2)
    return dist[:, 1] > horizon * (1.0 + HORIZON_TOLERANCE)


def find_bonds_of(
    points: np.ndarray, rows: np.ndarray, horizon: float, cracks: tuple[Crack, ...] = ()
) -> BondFamily:
    """The bonds of particles ``rows`` only, exactly as :func:`find_bonds` gives them: the same
    pairs, each row's neighbours sorted by global index, the same lengths bit for bit.

    Parameters
    ----------
    points
        Reference positions of the whole body, shape (n, d), m.
    rows
        Particles whose bonds to build, ascending, shape (k,).

    Returns
    -------
    BondFamily
        k rows; ``indices`` are global particle indices.
    """
    rows = np.asarray(rows, dtype=np.int64)
    sub = cKDTree(points[rows])
    full = cKDTree(points)
    pairs = sub.sparse_distance_matrix(
        full, horizon * (1.0 + HORIZON_TOLERANCE), output_type="ndarray"
    )
    r = pairs["i"].astype(np.int64)
    j = pairs["j"].astype(np.int64)
    keep = rows[r] != j
    r, j = r[keep], j[keep]
    if cracks and r.size:
        gi = rows[r]
        lo, hi = np.minimum(gi, j), np.maximum(gi, j)  # as find_bonds: from the lower index
        a = points[lo]
        b = points[hi]
        cut = np.zeros(r.size, dtype=bool)
        for crack in cracks:
            cut |= crack.cuts(a, b)
        r, j = r[~cut], j[~cut]
    order = np.lexsort((j, r))
    r, j = r[order], j[order]
    indptr = np.zeros(rows.size + 1, dtype=np.int64)
    np.cumsum(np.bincount(r, minlength=rows.size), out=indptr[1:])
    indices = j.astype(np.int32)
    lengths = np.linalg.norm(points[indices] - points[rows[r]], axis=1)
    return BondFamily(indptr=indptr, indices=indices, lengths=lengths)
