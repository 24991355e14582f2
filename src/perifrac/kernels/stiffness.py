"""The linearised bond stiffness as COO triplets (for scipy CSR), in Numba.

Linearising the bond force (paper Eq. 3) about the reference configuration, bond i-j adds
k e e^T (k = c V_ij / |xi|, e = xi / |xi|) to the block (i, j) and -k e e^T to the block
(i, i) of L = dF/du. We emit A = -L, symmetric positive semi-definite: per particle one
diagonal block summed over its intact bonds, and one block per intact bond entry, so there
are no duplicate triplets.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from perifrac.kernels.forces import BROKEN, _cv_ref


@nb.njit(parallel=True, cache=True)
def _row_counts(indptr, state, out):
    n = indptr.size - 1
    for i in nb.prange(n):
        c = 0
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] != BROKEN:
                c += 1
        out[i] = c


@nb.njit(parallel=True, cache=True)
def _fill(x, indptr, indices, length, cv, vfac, current_rule, state, offsets, rows, cols, vals):
    n, d = x.shape
    dd = d * d
    for i in nb.prange(n):
        pos = offsets[i]
        diag = np.zeros((d, d))
        q = pos + dd  # the diagonal block goes first
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            j = indices[k]
            stiff = _cv_ref(cv, vfac, current_rule, k) / length[k]
            for a in range(d):
                ea = (x[j, a] - x[i, a]) / length[k]
                for b in range(d):
                    eb = (x[j, b] - x[i, b]) / length[k]
                    val = stiff * ea * eb
                    diag[a, b] += val
                    rows[q] = i * d + a
                    cols[q] = j * d + b
                    vals[q] = -val
                    q += 1
        for a in range(d):
            for b in range(d):
                rows[pos] = i * d + a
                cols[pos] = i * d + b
                vals[pos] = diag[a, b]
                pos += 1


def stiffness_coo(
    x: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    length: np.ndarray,
    cv: np.ndarray,
    vfac: np.ndarray,
    current_rule: bool,
    state: np.ndarray,
):
    """(rows, cols, vals) of A = -dL/du at the reference configuration, intact bonds only.

    ``cv``, ``vfac`` and ``current_rule`` are the model's: the bond stiffness uses the
    reference partial volumes (``cv * vfac`` under ``paper-current``).

    Returns
    -------
    tuple of np.ndarray
        int32 row and column indices and float64 values, each shape (nnz,), N/m^5 (force
        density per displacement).
    """
    n, d = x.shape
    counts = np.empty(n, dtype=np.int64)
    _row_counts(indptr, state, counts)
    per = (counts + 1) * d * d
    offsets = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(per, out=offsets[1:])
    nnz = int(offsets[-1])
    rows = np.empty(nnz, dtype=np.int32)
    cols = np.empty(nnz, dtype=np.int32)
    vals = np.empty(nnz, dtype=np.float64)
    _fill(x, indptr, indices, length, cv, vfac, current_rule, state, offsets, rows, cols, vals)
    return rows, cols, vals
