"""The scratch row a material's force loop writes its bond terms to, and their sum in entry
order (issue 20).

A material's :func:`~perifrac.material.interface.particle_force` computes one term
coef * y per bond entry of particle i in a loop that LLVM vectorises, stores the terms to
this thread's row of the workspace (:meth:`perifrac.model.Model.workspace`), and sums them
afterwards in entry order: the force is that of a plain serial loop, bit for bit, whatever
the vector width or the number of threads.

The row holds one contiguous segment per component: entry m of a row of ``n`` entries at
m, n + m and (3D) 2n + m. The vectorised loop then stores whole vectors, where the earlier
layout of d + 1 floats per entry (component-interleaved) needed a scatter of four strided
stores an entry; the order of the sum, and so every bit of the result, is the same.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: scratch floats per bond entry: one per force component (3 fits 2D and 3D)
TERMS_PER_ENTRY = 3

#: floats of padding after each thread's row (Model.workspace): 16 floats are 128 bytes, so
#: two threads' rows never share a 64-byte cache line whatever the array's alignment
ROW_PADDING = 16


@nb.njit(inline="always", cache=True)
def store_terms(scratch, t, m, n, coef, y0, y1, y2, d):
    """Store the term coef * y of entry m (of a row of n entries) to thread t's row."""
    scratch[t, m] = coef * y0
    scratch[t, n + m] = coef * y1
    if d == 3:
        scratch[t, np.uint64(2) * n + m] = coef * y2


@nb.njit(inline="always", cache=True)
def sum_terms(scratch, t, n, d):
    """The sums over entries 0 .. n - 1 of thread t's row, each component in entry order."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    for m in range(n):
        f0 += scratch[t, m]
        f1 += scratch[t, n + m]
        if d == 3:
            f2 += scratch[t, np.uint64(2) * n + m]
    return f0, f1, f2


@nb.njit(inline="always", cache=True)
def stored_term(scratch, t, m, n, c):
    """Component c of the term that entry m (of a row of n entries) stored to thread t's
    row: what :func:`store_terms` wrote there (the force density particle i gets from that
    bond, N/m^3), read back after the material's force call (the bond-force stress,
    :func:`perifrac.kernels.fields.bond_stress`)."""
    return scratch[t, np.uint64(c) * n + m]
