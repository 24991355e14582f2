"""Adaptive dynamic relaxation (Kilic and Madenci 2010), in Numba.

With a fictitious time step of 1 and a diagonal fictitious density Lambda from a Gershgorin
bound of the stiffness, each step is

    v^{n+1/2} = ((2 - c^n) v^{n-1/2} + 2 F^n / Lambda) / (2 + c^n),    u^{n+1} = u^n + v^{n+1/2}

with F = L u + b and the damping c^n = 2 sqrt(u^T K1 u / u^T u) from the local diagonal
stiffness K1_ii = -(F_i^n - F_i^{n-1}) / (Lambda_ii v_i^{n-1/2}). The two sums run over the
whole body exactly (:mod:`perifrac.kernels.sums`), so c^n depends neither on the thread
count nor on how many MPI ranks share the body.

A step is two kernels with the reduction between them: :func:`adr_forces` (F and this
process's exact partial sums) and :func:`adr_update` (c^n from the sums, then v and u). The
serial loop :func:`adr_steps` calls them back to back; a rank of a parallel run
(:class:`perifrac.solvers.adr.AdaptiveRelaxation`) exchanges its ghosts before the first and
adds the partial sums over the ranks between the two.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from perifrac.kernels.sums import ACC_LIMBS, acc_add, acc_normalise, acc_value
from perifrac.material.interface import first_pass, particle_force


class RelaxArrays(NamedTuple):
    """ADR's own arrays.

    Attributes
    ----------
    lam_diag
        Fictitious density Lambda per degree of freedom, shape (n, d).
    v, f_prev
        Fictitious velocity and the previous out-of-balance force, shape (n, d).
    num, den
        Per particle the terms u K1 u and u u of the damping's Rayleigh quotient, shape (n,).
    """

    lam_diag: np.ndarray
    v: np.ndarray
    f_prev: np.ndarray
    num: np.ndarray
    den: np.ndarray


@nb.njit(parallel=True, cache=True)
def _forces(x, u, bonds, state, params, damage, memory, cond, lam, relax, out, scratch):
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    b_load = cond.b_load
    b_const = cond.b_const
    fixed = cond.fixed
    lam_diag = relax.lam_diag
    v = relax.v
    f_prev = relax.f_prev
    num = relax.num
    den = relax.den
    force = out.force
    resid2 = out.resid2
    ext2 = out.ext2
    nbroke = out.nbroke
    first_pass(params, damage, bonds, state, xf, uf, d)
    for i in nb.prange(n):
        f0, f1, f2, broke = particle_force(
            params, damage, bonds, state, memory, i, xf, uf, d, 1, scratch, nb.get_thread_id()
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
def _update(u, relax, force, cond, lam, c, first):
    n, d = u.shape
    lam_diag = relax.lam_diag
    v = relax.v
    f_prev = relax.f_prev
    fixed = cond.fixed
    u_fix_load = cond.u_fix_load
    u_fix_const = cond.u_fix_const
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
def damping_coefficient(snum, sden):
    """c = 2 sqrt(u^T K1 u / u^T u), kept below 2 so that (2 - c) > 0; 0 when undefined."""
    if snum > 0.0 and sden > 0.0:
        return min(2.0 * math.sqrt(snum / sden), 1.999)
    return 0.0


@nb.njit(cache=True)
def adr_forces(x, u, bonds, state, law, cond, lam, relax, out, scratch, n_owned, acc):
    """The first half of an ADR step: F = L u + b, and this process's partial sums.

    Parameters
    ----------
    bonds, params
        The model's :class:`~perifrac.bonds.arrays.BondArrays` and its material's parameters.
    cond
        The :class:`~perifrac.conditions.ConditionArrays`.
    lam
        The load factor.
    relax
        The :class:`RelaxArrays`.
    out
        :class:`~perifrac.kernels.forces.StepOutputs`: on return ``out.force`` holds F on free
        degrees of freedom (L u on fixed ones).
    n_owned
        Rows 0 .. n_owned - 1 are this process's; the sums run over them.
    acc
        Exact accumulators, shape (3, ACC_LIMBS), int64: on return rows 0 and 1 hold the
        normalised sums of u K1 u and u u, and acc[2, 0] the bond entries broken.
    """
    params, damage, memory = law
    _forces(x, u, bonds, state, params, damage, memory, cond, lam, relax, out, scratch)
    accumulate(relax.num, relax.den, n_owned, acc)
    acc[2] = 0
    broke = 0
    for i in range(n_owned):
        broke += out.nbroke[i]
    acc[2, 0] = broke


@nb.njit(cache=True)
def adr_update(u, relax, force, cond, lam, acc, work, first):
    """The second half of an ADR step: c^n from the sums in ``acc`` (those of
    :func:`adr_forces`, added over the ranks in a parallel run), then v and u in place.

    ``work`` is a workspace, shape (ACC_LIMBS,), int64; ``first`` is True for the very first
    step from rest, v^{1/2} = F^0 / (2 Lambda). Returns acc[2, 0], the bond entries broken.
    """
    acc_normalise(acc[0])  # a sum over the ranks is not normalised (serial: a no-op)
    acc_normalise(acc[1])
    c = damping_coefficient(acc_value(acc[0], work), acc_value(acc[1], work))
    _update(u, relax, force, cond, lam, c, first)
    return acc[2, 0]


@nb.njit(cache=True)
def adr_steps(nsteps, first, x, u, bonds, state, law, cond, lam, relax, out, scratch):
    """Advance ``nsteps`` ADR steps in place; returns bond entries broken.

    The arguments after ``first`` are those of :func:`adr_forces`; see it for their meaning.
    ``first`` is True for the very first step from rest.
    """
    total = 0
    acc = np.zeros((3, ACC_LIMBS), dtype=np.int64)  # once per call, not per step
    work = np.empty(ACC_LIMBS, dtype=np.int64)
    n = u.shape[0]
    for k in range(nsteps):
        adr_forces(x, u, bonds, state, law, cond, lam, relax, out, scratch, n, acc)
        total += adr_update(u, relax, out.force, cond, lam, acc, work, first and k == 0)
    return total
