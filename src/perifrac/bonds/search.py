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
