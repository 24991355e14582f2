"""Byte codes for the per-entry bond constants (issue 20): (|xi|, c V) through a table.

On a lattice the bonds' reference lengths and constants take few distinct pairs (149 on the
2D benchmark plate, 206 on the 3D block), so a byte per entry into a table of the pairs
holds them exactly: the force loop then streams 1 byte an entry instead of 16, and reads the
same float64 values, bit for bit. Where the pairs are more than a byte can name (a mesh with
a volume per particle, say), there are no codes and the loop reads the arrays.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: the most distinct pairs a byte code names
MAX_CODES = 256
#: slots of the hash table that collects the pairs: a power of two, 4 times MAX_CODES, so
#: probes stay short
_SLOTS = 1024
#: Knuth's multiplicative hash constant (2^64 / golden ratio)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@nb.njit(cache=True)
def _collect(lbits, cbits, codes, table_l, table_c):
    """Code every entry by its (length, cv) bits in order of first appearance; the number of
    distinct pairs, or -1 past :data:`MAX_CODES`."""
    slot_of = np.full(_SLOTS, -1, dtype=np.int64)
    mask = np.uint64(_SLOTS - 1)
    count = 0
    for k in range(lbits.size):
        a = lbits[k]
        b = cbits[k]
        h = ((a ^ (b * _GOLDEN)) * _GOLDEN) >> np.uint64(54)
        s = h & mask
        while True:
            c = slot_of[s]
            if c < 0:
                if count == MAX_CODES:
                    return -1
                slot_of[s] = count
                table_l[count] = a
                table_c[count] = b
                codes[k] = count
                count += 1
                break
            if table_l[c] == a and table_c[c] == b:
                codes[k] = c
                break
            s = (s + np.uint64(1)) & mask
    return count


def _isolated(values: np.ndarray) -> np.ndarray:
    """A copy of the float64 ``values`` that starts on a 64-byte boundary, with 64 bytes of
    its own before and after, so that no array another thread writes shares a cache line with
    the tables every thread reads."""
    line = 8  # float64 per 64-byte cache line
    buf = np.zeros(values.size + 3 * line)
    start = line + (-(buf.ctypes.data // 8)) % line
    out = buf[start : start + values.size]
    out[:] = values
    return out


def bond_codes(
    length: np.ndarray, cv: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(codes, length table, cv table) of the entries, shape (nb,) uint8 and (q,) float64
    each, with ``length_table[codes] == length`` and ``cv_table[codes] == cv`` bit for bit;
    None where the entries hold more than :data:`MAX_CODES` distinct pairs."""
    codes = np.empty(length.size, dtype=np.uint8)
    table_l = np.empty(MAX_CODES, dtype=np.uint64)
    table_c = np.empty(MAX_CODES, dtype=np.uint64)
    lbits = np.ascontiguousarray(length, dtype=np.float64).view(np.uint64)
    cbits = np.ascontiguousarray(cv, dtype=np.float64).view(np.uint64)
    q = _collect(lbits, cbits, codes, table_l, table_c)
    if q < 0:
        return None
    return codes, _isolated(table_l[:q].view(np.float64)), _isolated(table_c[:q].view(np.float64))
