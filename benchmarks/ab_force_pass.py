"""Variants of the bond-based force pass (issue 20), side by side in one process.

A copy of the force pass of ``perifrac.material.bond_based`` (paper-current rule, breaking
on, no state change since no bond reaches s0) with the layout of its per-thread scratch row as
the variable, each variant's forces checked against the first one's before it is timed:

- ``interleaved``: the layout before issue 20's change, d + 1 floats an entry (the three
  terms and a breaking flag side by side), so the vector loop scatters four strided stores;
- ``segments+flag``: one contiguous segment per component, the flag in a fourth;
- ``segments``: the kept layout, the segments and the entry's new state stored in the
  loop (no flag);
- ``segments-nosum``: the kept loop with the sums after it left out, wrong forces: the
  time the entry-order sums take;
- ``partial-sums``: the kept loop with four partial sums a component (other round-off,
  so it is not bitwise the others);
- ``codes``: the kept loop reading |xi| and c V through a byte per entry into a table of 256
  (16 bytes an entry fewer to stream; the codes here are the row position, so the forces are
  wrong: the time a table of the distinct pairs would take, 149 of them in 2D, 206 in 3D);
- ``reciprocal``: the kept loop with Eq. (21)'s divide by dx as a multiply by 1 / dx
  (other round-off).

Each variant runs with the rows padded apart (the kept workspace) and, with ``--no-pad``,
packed, where two threads' rows share a cache line. Rounds alternate the variants; one
JSON line per variant and thread count with the best and the median M bond entries/s.

Usage: ``ab_force_pass.py [--dim 2 3] [--rounds 5] [--steps 20] [--no-pad]``
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numba as nb
import numpy as np

from perifrac.bench import _case
from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.bonds.volumes import HORIZON_TOLERANCE, volume_factor
from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.material.scratch import ROW_PADDING

VARIANTS = (
    "interleaved",
    "segments+flag",
    "segments",
    "segments-nosum",
    "partial-sums",
    "codes",
    "reciprocal",
)


@nb.njit(inline="always")
def _reciprocal_factor(ell, horizon, half_dx, inv_dx):
    """perifrac.bonds.volumes.volume_factor with the divide by dx as a multiply."""
    if ell <= horizon - half_dx:
        return 1.0
    if ell <= horizon * (1.0 + HORIZON_TOLERANCE):
        return min(1.0, (horizon - ell) * inv_dx + 0.5)
    return 0.0


def make(d: int, variant: int):
    """The force pass of one variant (an index into :data:`VARIANTS`) for dimension d."""

    @nb.njit(parallel=True)
    def force(xf, uf, indptr, indices, length, cv, state, params, out, scratch, codes):
        s0, horizon, half_dx, _ = params
        inv_dx = 1.0 / (2.0 * half_dx)
        n = indptr.size - 1
        for i in nb.prange(n):
            t = np.uint64(nb.get_thread_id())
            ud, one, two, three = np.uint64(d), np.uint64(1), np.uint64(2), np.uint64(3)
            p = ud * np.uint64(i)
            k0 = np.uint64(indptr[i])
            k1 = np.uint64(indptr[i + 1])
            row = k1 - k0
            broke = 0
            for k in range(k0, k1):
                st = state[k]
                q = ud * np.uint64(indices[k])
                xi0 = xf[q] - xf[p]
                xi1 = xf[q + one] - xf[p + one]
                et0 = uf[q] - uf[p]
                et1 = uf[q + one] - uf[p + one]
                y0 = xi0 + et0
                y1 = xi1 + et1
                y2 = 0.0
                dl2 = (2.0 * xi0 + et0) * et0 + (2.0 * xi1 + et1) * et1
                if d == 3:
                    xi2 = xf[q + two] - xf[p + two]
                    et2 = uf[q + two] - uf[p + two]
                    y2 = xi2 + et2
                    dl2 += (2.0 * xi2 + et2) * et2
                    ell = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
                else:
                    ell = math.sqrt(y0 * y0 + y1 * y1)
                c = np.uint64(codes[k]) if variant == 5 else k
                lref = length[c]
                den = lref * (ell + lref)
                brk = (st == INTACT) & (dl2 >= s0 * den)
                broke += brk
                coef = cv[c] * dl2 / (den * ell)
                if variant == 6:
                    coef *= _reciprocal_factor(ell, horizon, half_dx, inv_dx)
                else:
                    coef *= volume_factor(ell, horizon, half_dx)
                coef = 0.0 if (st == BROKEN) | brk else coef
                m = k - k0
                if variant == 0:
                    m4 = np.uint64(4) * m
                    scratch[t, m4] = coef * y0
                    scratch[t, m4 + one] = coef * y1
                    scratch[t, m4 + two] = coef * y2
                    scratch[t, m4 + three] = 1.0 if brk else 0.0
                else:
                    scratch[t, m] = coef * y0
                    scratch[t, row + m] = coef * y1
                    if d == 3:
                        scratch[t, two * row + m] = coef * y2
                    if variant == 1:
                        scratch[t, three * row + m] = 1.0 if brk else 0.0
                    else:
                        state[k] = BROKEN if brk else st
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
            if variant == 0:
                for m in range(row):
                    m4 = np.uint64(4) * m
                    f0 += scratch[t, m4]
                    f1 += scratch[t, m4 + one]
                    if d == 3:
                        f2 += scratch[t, m4 + two]
            elif variant == 3:
                f0 = scratch[t, 0]
                f1 = scratch[t, row]
            elif variant == 4:
                a0 = a1 = a2 = a3 = 0.0
                b0 = b1 = b2 = b3 = 0.0
                c0 = c1 = c2 = c3 = 0.0
                m = np.uint64(0)
                while m + three < row:
                    a0 += scratch[t, m]
                    a1 += scratch[t, m + one]
                    a2 += scratch[t, m + two]
                    a3 += scratch[t, m + three]
                    b0 += scratch[t, row + m]
                    b1 += scratch[t, row + m + one]
                    b2 += scratch[t, row + m + two]
                    b3 += scratch[t, row + m + three]
                    if d == 3:
                        c0 += scratch[t, two * row + m]
                        c1 += scratch[t, two * row + m + one]
                        c2 += scratch[t, two * row + m + two]
                        c3 += scratch[t, two * row + m + three]
                    m += np.uint64(4)
                while m < row:
                    a0 += scratch[t, m]
                    b0 += scratch[t, row + m]
                    if d == 3:
                        c0 += scratch[t, two * row + m]
                    m += one
                f0 = (a0 + a1) + (a2 + a3)
                f1 = (b0 + b1) + (b2 + b3)
                f2 = (c0 + c1) + (c2 + c3)
            else:
                for m in range(row):
                    f0 += scratch[t, m]
                    f1 += scratch[t, row + m]
                    if d == 3:
                        f2 += scratch[t, two * row + m]
            out[p] = f0
            out[p + one] = f1
            if d == 3:
                out[p + two] = f2
            if broke < 0:  # never: keeps the count live
                out[p] = 0.0

    return force


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--no-pad", action="store_true", help="rows packed, no padding")
    args = ap.parse_args()
    pad = 0 if args.no_pad else ROW_PADDING
    for dim in args.dim:
        model = build_model(from_mapping(_case(dim, False)))
        b = model.bonds.arrays
        xf = model.lattice.points.reshape(-1).copy()
        uf = 1e-9 * np.random.default_rng(0).standard_normal(xf.shape)
        state = model.bonds.state0.copy()
        degree = int(np.diff(b.indptr).max())
        scratch = np.zeros((nb.config.NUMBA_NUM_THREADS, 4 * degree + pad))
        out = np.zeros_like(uf)
        row_pos = np.arange(b.indices.size) - np.repeat(b.indptr[:-1], np.diff(b.indptr))
        codes = (row_pos % 256).astype(np.uint8)
        kernels = [make(dim, v) for v in range(len(VARIANTS))]
        p = model.material.params
        # these loops' own params, the bond-based scalars as they were (s0 first)
        params = (model.material.critical_stretch, p.horizon, p.half_dx, p.current_rule)
        call = (xf, uf, b.indptr, b.indices, b.length, b.cv, state, params, out, scratch, codes)
        ref = None
        checks = []
        for f in kernels:
            f(*call)
            ref = out.copy() if ref is None else ref
            checks.append(bool(np.array_equal(out, ref)))
        for threads in (1, 2):
            nb.set_num_threads(threads)
            rates = {v: [] for v in VARIANTS}
            for _ in range(args.rounds):
                for name, f in zip(VARIANTS, kernels, strict=True):
                    t0 = time.perf_counter()
                    for _ in range(args.steps):
                        f(*call)
                    rates[name].append(b.indices.size * args.steps / (time.perf_counter() - t0))
            for name, same in zip(VARIANTS, checks, strict=True):
                r = np.array(rates[name]) / 1e6
                rec = {
                    "dim": dim,
                    "threads": threads,
                    "variant": name,
                    "padded": pad > 0,
                    "bitwise_as_interleaved": same,
                    "best_M_per_s": round(float(r.max()), 1),
                    "median_M_per_s": round(float(np.median(r)), 1),
                }
                print(json.dumps(rec), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
