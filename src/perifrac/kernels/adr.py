"""Adaptive dynamic relaxation (Kilic and Madenci 2010), in Numba.

With a fictitious time step of 1 and a diagonal fictitious density Lambda from a Gershgorin
bound of the stiffness, each step is

    v^{n+1/2} = ((2 - c^n) v^{n-1/2} + 2 F^n / Lambda) / (2 + c^n),    u^{n+1} = u^n + v^{n+1/2}

with F = L u + b and the damping c^n = 2 sqrt(u^T K1 u / u^T u) from the local diagonal
stiffness K1_ii = -(F_i^n - F_i^{n-1}) / (Lambda_ii v_i^{n-1/2}). The two sums run over the
whole body exactly (:mod:`perifrac.kernels.sums`), so c^n depends neither on the thread
count nor on how many MPI ranks share the body.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from perifrac.kernels.forces import _particle_force
from perifrac.kernels.sums import ACC_LIMBS, acc_add, acc_normalise, acc_value


@nb.njit(parallel=True, cache=True)
def _adr_forces(
    x,
    u,
    indptr,
    indices,
    length,
    cv,
    state,
    s0,
    horizon,
    half_dx,
    current_rule,
    b_load,
    b_const,
    lam,
    fixed,
    lam_diag,
    v,
    f_prev,
    force,
    num,
    den,
    resid2,
    ext2,
    nbroke,
    scratch,
):
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    for i in nb.prange(n):
        f0, f1, f2, broke = _particle_force(
            i,
            xf,
            uf,
            indptr,
            indices,
            length,
            cv,
            state,
            s0,
            horizon,
            half_dx,
            current_rule,
            d,
            True,
            scratch,
            nb.get_thread_id(),
        )
        nbroke[i] = broke
        force[i, 0] = f0
        force[i, 1] = f1
        if d == 3:
            force[i, 2] = f2
        a_num = 0.0
        a_den = 0.0
        r2 = 0.0
        e2 = 0.0
        for a in range(d):
            if fixed[i, a]:
                continue
            b = lam * b_load[i, a] + b_const[i, a]
            psi = force[i, a] + b
            force[i, a] = psi  # F = L u + b on free degrees of freedom
            r2 += psi * psi
            e2 += b * b
            if v[i, a] != 0.0:
                k1 = -(psi - f_prev[i, a]) / (lam_diag[i, a] * v[i, a])
                a_num += u[i, a] * k1 * u[i, a]
            a_den += u[i, a] * u[i, a]
        num[i] = a_num
        den[i] = a_den
        resid2[i] = r2
        ext2[i] = e2


@nb.njit(parallel=True, cache=True)
def _adr_update(u, v, force, f_prev, lam_diag, fixed, u_fix_load, u_fix_const, lam, c, first):
    n, d = u.shape
    for i in nb.prange(n):
        for a in range(d):
            if fixed[i, a]:
                u[i, a] = lam * u_fix_load[i, a] + u_fix_const[i, a]
                v[i, a] = 0.0
                continue
            f = force[i, a]
            if first:
                v[i, a] = 0.5 * f / lam_diag[i, a]
            else:
                v[i, a] = ((2.0 - c) * v[i, a] + 2.0 * f / lam_diag[i, a]) / (2.0 + c)
            u[i, a] += v[i, a]
            f_prev[i, a] = f


@nb.njit(cache=True)
def accumulate(num, den, n, acc):
    """acc[0] = exact sum of num[:n], acc[1] of den[:n], both normalised; shape (3, L)."""
    acc[:2] = 0
    for i in range(n):
        acc_add(acc[0], num[i])
        acc_add(acc[1], den[i])
    acc_normalise(acc[0])
    acc_normalise(acc[1])


@nb.njit(cache=True)
def damping_sums(num, den, n, acc):
    """(sum num, sum den) over rows 0 .. n - 1, exactly: the same bits for any split."""
    accumulate(num, den, n, acc)
    return acc_value(acc[0], acc[2]), acc_value(acc[1], acc[2])


@nb.njit(cache=True)
def damping_coefficient(snum, sden):
    """c = 2 sqrt(u^T K1 u / u^T u), kept below 2 so that (2 - c) > 0; 0 when undefined."""
    if snum > 0.0 and sden > 0.0:
        return min(2.0 * math.sqrt(snum / sden), 1.999)
    return 0.0


@nb.njit(cache=True)
def adr_steps(
    nsteps,
    first,
    u_fix_load,
    u_fix_const,
    x,
    u,
    indptr,
    indices,
    length,
    cv,
    state,
    s0,
    horizon,
    half_dx,
    current_rule,
    b_load,
    b_const,
    lam,
    fixed,
    lam_diag,
    v,
    f_prev,
    force,
    num,
    den,
    resid2,
    ext2,
    nbroke,
    scratch,
):
    """Advance ``nsteps`` ADR steps in place; returns bond entries broken.

    After ``nsteps``, ``first`` and the prescribed displacements, the arguments are those of
    ``_adr_forces`` in its order (:meth:`perifrac.solvers.adr.AdaptiveRelaxation.force_args`
    builds them for the serial loop and for a rank's).

    Parameters
    ----------
    first
        True for the very first step from rest: v^{1/2} = F^0 / (2 Lambda).
    v, f_prev
        Fictitious velocity and the previous out-of-balance force, shape (n, d).
    lam_diag
        Fictitious density Lambda per degree of freedom, shape (n, d).
    force
        On return, F = L u + b of the last step on free degrees of freedom, shape (n, d).
    num, den, resid2, ext2, nbroke
        Per-particle workspaces, shape (n,).
    scratch
        Workspace of :meth:`perifrac.model.Model.workspace`.
    """
    total = 0
    acc = np.zeros((3, ACC_LIMBS), dtype=np.int64)  # once per call, not per step
    for k in range(nsteps):
        _adr_forces(
            x,
            u,
            indptr,
            indices,
            length,
            cv,
            state,
            s0,
            horizon,
            half_dx,
            current_rule,
            b_load,
            b_const,
            lam,
            fixed,
            lam_diag,
            v,
            f_prev,
            force,
            num,
            den,
            resid2,
            ext2,
            nbroke,
            scratch,
        )
        for i in range(num.size):
            total += nbroke[i]
        snum, sden = damping_sums(num, den, num.size, acc)
        c = damping_coefficient(snum, sden)
        _adr_update(
            u, v, force, f_prev, lam_diag, fixed, u_fix_load, u_fix_const, lam, c, first and k == 0
        )
    return total


@nb.njit(parallel=True, cache=True)
def gershgorin_density(x, indptr, indices, length, cv, out):
    """Lambda_ia = (1/4) sum over the row (i, a) of |K|, fictitious step 1 (Kilic-Madenci).

    Bond stiffness k = c V / |xi| on the block e e^T, which enters the diagonal block of i and
    the off-diagonal block (i, j): the row sum is at most 2 sum_j k |e_a| (|e_x| + |e_y| ...).
    """
    n, d = x.shape
    for i in nb.prange(n):
        for a in range(d):
            out[i, a] = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            stiff = cv[k] / length[k]
            l1 = 0.0
            for b in range(d):
                l1 += abs(x[j, b] - x[i, b]) / length[k]
            for a in range(d):
                out[i, a] += 0.25 * 2.0 * stiff * abs(x[j, a] - x[i, a]) / length[k] * l1
        for a in range(d):
            if out[i, a] == 0.0:
                out[i, a] = 1.0  # an isolated particle: any positive mass
