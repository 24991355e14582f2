"""The rejected half-bond step of issue 20 against the current one, in one process.

Each bond is evaluated once, from its lower-indexed end (the row's tail of entries j > i,
contiguous since rows are sorted by index): its term coef * y goes to a per-entry buffer
(shape (nb * d,)) at the entry and, negated, at its mirror entry (the term of bond (i, j)
seen from j is exactly the negation of the one from i), and each particle then sums its
buffer row in entry order and takes its central-difference step. The rows whose mirrors land
in the next thread's range run their half first, so the result does not depend on the
thread count, and it is the current kernel's bit for bit (checked here before timing).

``--mode`` takes the scheme apart (M bond entries/s of each, ``benchmarks/README.md``):
0 the whole scheme, 1 without the mirror stores, 2 without any buffer store, 3 the summing
and stepping loop alone (modes 1-3 give wrong forces: timing only).

Usage: ``ab_half_bond.py [--dim 2|3] [--threads T] [--steps S] [--quick]``; one JSON line per
variant: median wall and process time of 3 repeats.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numba as nb
import numpy as np

from perifrac.bench import DT, _case
from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.bonds.volumes import volume_factor
from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.kernels.forces import _step
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import outputs

W = 4  # scratch floats per entry of this scheme's rows (terms and flag, interleaved)


@nb.njit(inline="always")
def _half_row(i, d, xf, uf, bonds, split, mirror, state, params, scratch, t, tb, mode):
    """Row i's half-bonds (entries split[i] .. end): terms to tb at k and, negated, at
    mirror[k]; breaking marks both entries. Returns the entries broken (2 per bond)."""
    indptr, indices, length, cv = bonds.indptr, bonds.indices, bonds.length, bonds.cv
    s0, horizon, half_dx, current_rule = params
    ud, one, two, w = np.uint64(d), np.uint64(1), np.uint64(2), np.uint64(W)
    p = ud * np.uint64(i)
    k0 = np.uint64(split[i])
    k1 = np.uint64(indptr[i + 1])
    t = np.uint64(t)
    broke = 0
    for k in range(k0, k1):  # the current kernel's loop, on the tail only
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
        lref = length[k]
        den = lref * (ell + lref)
        brk = (st == INTACT) & (dl2 >= s0 * den)
        broke += brk
        coef = cv[k] * dl2 / (den * ell)
        if current_rule:
            coef *= volume_factor(ell, horizon, half_dx)
        coef = 0.0 if (st == BROKEN) | brk else coef
        m = w * (k - k0)
        scratch[t, m] = coef * y0
        scratch[t, m + one] = coef * y1
        scratch[t, m + two] = coef * y2
        scratch[t, m + np.uint64(3)] = 1.0 if brk else 0.0
    if mode != 2:
        for k in range(k0, k1):
            m = w * (k - k0)
            kk = ud * k
            mm = ud * np.uint64(mirror[k]) if mode == 0 else kk
            a0 = scratch[t, m]
            a1 = scratch[t, m + one]
            tb[kk] = a0
            tb[kk + one] = a1
            tb[mm] = -a0
            tb[mm + one] = -a1
            if d == 3:
                a2 = scratch[t, m + two]
                tb[kk + two] = a2
                tb[mm + two] = -a2
    if broke:
        for k in range(k0, k1):
            if scratch[t, w * (k - k0) + np.uint64(3)] != 0.0:
                state[k] = BROKEN
                state[mirror[k]] = BROKEN
    return 2 * broke


@nb.njit
def _advance(i, d, f0, f1, f2, u, u_new, cond, coefs, lams, out):
    """Particle i's central-difference update, as in ``perifrac.kernels.forces._step``."""
    a_new, a_cur, a_old = coefs
    lam, lam_next, lam_int_next = lams
    force, resid2, ext2 = out.force, out.resid2, out.ext2
    r2 = 0.0
    e2 = 0.0
    force[i, 0] = f0
    force[i, 1] = f1
    if d == 3:
        force[i, 2] = f2
    for a in range(d):
        if cond.fixed[i, a]:
            u_fix = lam_next * cond.u_fix_load[i, a] + cond.u_fix_const[i, a]
            if cond.u_fix_rate[i, a] != 0.0:
                u_fix += lam_int_next * cond.u_fix_rate[i, a]
            u_new[i, a] = u_fix
        else:
            b = lam * cond.b_load[i, a] + cond.b_const[i, a]
            psi = force[i, a] + b
            r2 += psi * psi
            e2 += b * b
            u_new[i, a] = (psi + a_cur * u[i, a] - a_old * u_new[i, a]) / a_new
    resid2[i] = r2
    ext2[i] = e2


@nb.njit(parallel=True)
def half_step(x, u, u_new, bonds, half, state, params, cond, coefs, lams, out, work):
    """One step of the half-bond scheme. ``half`` = (split, mirror, bounds, pre, mode),
    ``work`` = (scratch, tb)."""
    split, mirror, bounds, pre, mode = half
    scratch, tb = work
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    nbroke = out.nbroke
    nch = bounds.size - 1
    indptr = bonds.indptr
    for c in nb.prange(nch):  # first the rows whose mirrors land in chunk c
        if c > 0 and mode != 3:
            t = nb.get_thread_id()
            for i in range(pre[c], bounds[c]):
                nbroke[i] = _half_row(
                    i, d, xf, uf, bonds, split, mirror, state, params, scratch, t, tb, mode
                )
    for c in nb.prange(nch):
        t = nb.get_thread_id()
        stop = pre[c + 1] if c + 1 < nch else bounds[c + 1]
        for i in range(bounds[c], bounds[c + 1]):
            if i < stop and mode != 3:
                nbroke[i] = _half_row(
                    i, d, xf, uf, bonds, split, mirror, state, params, scratch, t, tb, mode
                )
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
            for k in range(np.uint64(indptr[i]), np.uint64(indptr[i + 1])):  # entry order
                kk = np.uint64(d) * k
                f0 += tb[kk]
                f1 += tb[kk + np.uint64(1)]
                if d == 3:
                    f2 += tb[kk + np.uint64(2)]
            _advance(i, d, f0, f1, f2, u, u_new, cond, coefs, lams, out)


def half_topology(model, chunks: int):
    """(split, mirror, bounds, pre) of the scheme for ``chunks`` thread ranges."""
    b = model.bonds
    n = model.n
    rows = b.rows()
    lower = np.bincount(rows[b.indices < rows], minlength=n)
    split = b.indptr[:-1] + lower
    mirror = b.mirror().astype(np.int64)
    bounds = np.array([c * n // chunks for c in range(chunks + 1)], dtype=np.int64)
    first = np.where(lower > 0, b.indices[np.minimum(b.indptr[:-1], b.indices.size - 1)], n)
    low_from = np.minimum.accumulate(np.minimum(first, np.arange(n))[::-1])[::-1]
    pre = bounds.copy()
    for c in range(1, chunks):
        pre[c] = min(low_from[bounds[c]], bounds[c])
        assert pre[c] >= bounds[c - 1], "a thread range shorter than the stencil's reach"
    return split, mirror, bounds, pre


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    nb.set_num_threads(args.threads)
    model = build_model(from_mapping(_case(args.dim, args.quick)))
    st = initial_state(model, DT)
    st.u[:] = 1e-9 * np.random.default_rng(0).standard_normal(st.u.shape)
    st.u_prev[:] = st.u
    x, bonds = model.lattice.points, model.bonds.arrays
    mat, damage = model.material.law(st.history)
    # this loop's own params, the bond-based scalars as they were (s0 first)
    params = (model.material.critical_stretch, mat.horizon, mat.half_dx, mat.current_rule)
    cond = model.conditions.arrays()
    coefs = (model.density / DT**2, 2.0 * model.density / DT**2, model.density / DT**2)
    lams = (0.0, 0.0, 0.0)
    topo = half_topology(model, args.threads)
    # its own rows: W floats an entry, wider than Model.workspace's (3 an entry)
    degree = int(np.diff(bonds.indptr).max())
    rows = np.empty((nb.config.NUMBA_NUM_THREADS, W * degree))
    work = (rows, np.zeros(bonds.indices.size * model.dim))
    out = outputs(st)

    def run(mode, nsteps):
        u, un, state = st.u.copy(), st.u_prev.copy(), st.bond_state.copy()
        for _ in range(nsteps):
            if mode is None:
                ws = model.workspace()
                _step(x, u, un, bonds, state, mat, damage, cond, coefs, lams, out, ws)
            else:
                half = (*topo, mode)
                half_step(x, u, un, bonds, half, state, params, cond, coefs, lams, out, work)
            u, un = un, u
        return u

    assert np.array_equal(run(None, 3), run(0, 3)), "the half-bond step is not bitwise"
    for mode in (None, 0, 1, 2, 3):
        run(mode, 1)  # compile
        walls, cpus = [], []
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            run(mode, args.steps)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        entries = model.bonds.n_entries * args.steps
        print(
            json.dumps(
                {
                    "variant": "current" if mode is None else f"half mode {mode}",
                    "dim": args.dim,
                    "threads": args.threads,
                    "wall_entries_per_s": entries / float(np.median(walls)),
                    "cpu_entries_per_s": entries / float(np.median(cpus)) * args.threads,
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
