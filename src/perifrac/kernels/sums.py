"""Exact sums of floats, independent of their order: a fixed-point accumulator of 32-bit
limbs in int64 words covering every double (after Kulisch's long accumulator).

Any split of the terms (threads, MPI ranks) gives the same accumulator, so the same float:
partial accumulators add limb by limb as integers, exactly, and :func:`acc_value` rounds
the normalised result the same way everywhere. A serial run and a run on P ranks then take
the same bits from a global sum, e.g. ADR's damping coefficient (:mod:`perifrac.kernels.adr`).

Limb k holds integer multiples of 2^(32 k + ACC_BASE). Each addition changes a limb by less
than 2^32, so 2^31 additions (about two billion terms) fit in an int64 limb unnormalised.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: bits per limb
LIMB_BITS = 32
#: exponent of limb 0's unit: below the smallest subnormal's mantissa unit, 2^-1074 * 2^-53
ACC_BASE = -1152
#: limbs to reach 2^1024 (the largest double) from ACC_BASE, plus two for carries
ACC_LIMBS = (1024 - ACC_BASE) // LIMB_BITS + 3
_MASK = (1 << LIMB_BITS) - 1


@nb.njit(inline="always", cache=True)
def acc_add(acc, x):
    """acc += x exactly; ``acc`` shape (ACC_LIMBS,), int64; x finite."""
    if x == 0.0:
        return
    m, e = math.frexp(x)  # x = m 2^e, 0.5 <= |m| < 1
    big = np.int64(math.ldexp(m, 53))  # exact: |big| < 2^53
    p = e - 53 - ACC_BASE  # x = big * 2^(p + ACC_BASE), p >= 0
    k = p // LIMB_BITS
    r = p - k * LIMB_BITS
    s = LIMB_BITS - r
    low = (big & ((np.int64(1) << s) - 1)) << r  # < 2^32
    rest = big >> s  # floor: big = (big mod 2^s) + rest 2^s
    acc[k] += low
    acc[k + 1] += rest & _MASK
    acc[k + 2] += rest >> LIMB_BITS


@nb.njit(cache=True)
def acc_normalise(acc):
    """Carry so that every limb but the last lies in [0, 2^32): one form per value."""
    for k in range(acc.size - 1):
        c = acc[k] >> LIMB_BITS
        acc[k] -= c << LIMB_BITS
        acc[k + 1] += c


@nb.njit(cache=True)
def acc_value(acc, work):
    """The float of a normalised accumulator: limbs added from the top, deterministic.

    A negative total has a negative top limb over a run of full limbs (two's complement):
    its magnitude is read from the negated accumulator, built in ``work`` (same shape).
    """
    sign = 1.0
    for k in range(acc.size):
        work[k] = acc[k]
    if acc[acc.size - 1] < 0:
        sign = -1.0
        for k in range(acc.size):
            work[k] = -acc[k]
        acc_normalise(work)
    out = 0.0
    for k in range(work.size - 1, -1, -1):
        if work[k] != 0:
            out += math.ldexp(float(work[k]), LIMB_BITS * k + ACC_BASE)
    return sign * out


def exact_sum(values: np.ndarray) -> float:
    """Order-independent sum of finite floats (shape (n,)), for tests and callers in Python."""
    acc = np.zeros(ACC_LIMBS, dtype=np.int64)
    _fill(np.ascontiguousarray(values, dtype=np.float64), acc)
    acc_normalise(acc)
    return float(acc_value(acc, np.empty_like(acc)))


@nb.njit(cache=True)
def _fill(values, acc):
    for i in range(values.size):
        acc_add(acc, values[i])


__all__ = ["ACC_LIMBS", "acc_add", "acc_normalise", "acc_value", "exact_sum"]
