"""The bond arrays as one named bundle for the Numba kernels, and the bond state codes.

Numba types a NamedTuple of arrays as one argument and passes its fields as separate
pointers, so a bundle costs nothing in the hot loops (issue 15: no kernel takes more than 12
parameters). Bond state codes (uint8, one per bond entry): 0 broken, 1 intact, 2 intact and
never breaking.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

BROKEN = 0
INTACT = 1
UNBREAKABLE = 2


class BondArrays(NamedTuple):
    """The bonds in CSR form with the per-bond constants beside them, built once per model.

    Attributes
    ----------
    indptr
        Row pointers, shape (n + 1,), int64.
    indices
        Neighbour indices, shape (nb,), int32.
    length
        Reference bond lengths |xi|, shape (nb,), m.
    cv
        The material's per-bond constant (bond-based: c(|xi|) V, with the reference partial
        volume folded in where the rule says so), shape (nb,).
    vfac
        Reference partial-volume factors V_ij / V, shape (nb,), float32.
    """

    indptr: np.ndarray
    indices: np.ndarray
    length: np.ndarray
    cv: np.ndarray
    vfac: np.ndarray
