"""The integrators of the explicit solvers: forces, breaking and the central-difference step
(paper Eq. 22, 25), over any material (:mod:`perifrac.material.interface`).

The force on a particle comes from :func:`~perifrac.material.interface.particle_force`,
which Numba resolves by the type of the material's parameter NamedTuple; these kernels know
no force law and no damage model. The kernels the backend names take ``law``, the pair (the
material's kernel parameters, its damage model's); the parallel loops take the two as flat
arguments of their own, since Numba's parfor lowering refuses a parallel loop's input that
is a tuple holding a tuple (:mod:`perifrac.damage.interface`). Every kernel that computes
forces calls the material's :func:`~perifrac.material.interface.first_pass` (a state-based
material's dilatation) before its loop over the particles; for the bond-based model it is
empty. Bond state codes:
:mod:`perifrac.bonds.arrays`.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.material.interface import first_pass, particle_force


class StepOutputs(NamedTuple):
    """What a stepping kernel leaves of its last step.

    Attributes
    ----------
    force
        Internal force density L u (ADR: L u + b on free degrees of freedom), shape (n, d),
        N/m^3.
    resid2, ext2
        Per particle, the squared out-of-balance and external force densities summed over its
        free degrees of freedom, shape (n,).
    nbroke
        Bond entries each particle broke in the last step, shape (n,), int64.
    """

    force: np.ndarray
    resid2: np.ndarray
    ext2: np.ndarray
    nbroke: np.ndarray


class Schedule(NamedTuple):
    """What central-difference stepping takes besides the state: density rho (kg/m^3), time
    step dt (s), damping C (kg/(m^3 s)), and for a stretch of k steps from step n the load
    factors lambda^n ... lambda^{n+k} and their time integrals Lambda^n ... Lambda^{n+k}
    (s; :mod:`perifrac.solvers.load_path`), shape (k + 1,) each."""

    rho: float
    dt: float
    damping: float
    factors: np.ndarray
    integrals: np.ndarray


@nb.njit(cache=True)
def material_first_pass(x, u, bonds, state, law):
    """The material's :func:`~perifrac.material.interface.first_pass` alone (LPS: theta of
    every row with bonds into its params); nothing for the bond-based model.

    For a rank of a parallel run, which exchanges what the pass wrote before it calls a force
    kernel with params that skip the pass
    (:meth:`~perifrac.material.interface.Material.split_params`).
    """
    params, damage, memory = law
    d = x.shape[1]
    first_pass(params, damage, bonds, state, x.reshape(-1), u.reshape(-1), d)


@nb.njit(parallel=True, cache=True)
def _internal_force(x, u, bonds, state, params, damage, memory, out, scratch):
    """:func:`internal_force` over the law's two halves, flat (module docstring)."""
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    first_pass(params, damage, bonds, state, xf, uf, d)
    for i in nb.prange(n):
        f0, f1, f2, _ = particle_force(
            params, damage, bonds, state, memory, i, xf, uf, d, 0, scratch, nb.get_thread_id()
        )
        out[i, 0] = f0
        out[i, 1] = f1
        if d == 3:
            out[i, 2] = f2


@nb.njit(cache=True)
def internal_force(x, u, bonds, state, law, out, scratch):
    """L u: the internal force density of every particle, shape (n, d), N/m^3; no breaking.

    ``bonds`` is the model's :class:`~perifrac.bonds.arrays.BondArrays`, ``law`` the pair
    (the material's kernel parameters, its damage model's) and ``scratch`` the workspace of
    :meth:`perifrac.model.Model.workspace`.
    """
    params, damage, memory = law
    _internal_force(x, u, bonds, state, params, damage, memory, out, scratch)


@nb.njit(parallel=True, cache=True)
def _step(x, u, u_new, bonds, state, params, damage, memory, cond, coefs, out, scratch):
    """One step of Eq. (25); ``u_new`` holds u^{n-1} on entry and u^{n+1} on return.

    ``coefs`` are (rho/dt^2 + C/(2 dt), 2 rho/dt^2, rho/dt^2 - C/(2 dt)), the load factors
    (lam^n, lam^{n+1}) and the integral Lambda^{n+1} of lambda up to t_{n+1}, one flat tuple;
    ``out.nbroke`` receives the bond entries each particle broke.
    """
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    a_new, a_cur, a_old, lam, lam_next, lam_int_next = coefs
    b_load = cond.b_load
    b_const = cond.b_const
    fixed = cond.fixed
    u_fix_load = cond.u_fix_load
    u_fix_const = cond.u_fix_const
    u_fix_rate = cond.u_fix_rate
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
        r2 = 0.0
        e2 = 0.0
        for a in range(d):
            if fixed[i, a]:
                u_fix = lam_next * u_fix_load[i, a] + u_fix_const[i, a]
                if u_fix_rate[i, a] != 0.0:  # a velocity condition: u0 + v Lambda(t)
                    u_fix += lam_int_next * u_fix_rate[i, a]
                u_new[i, a] = u_fix
            else:
                b = lam * b_load[i, a] + b_const[i, a]
                psi = force[i, a] + b
                r2 += psi * psi
                e2 += b * b
                u_new[i, a] = (psi + a_cur * u[i, a] - a_old * u_new[i, a]) / a_new
        resid2[i] = r2
        ext2[i] = e2


@nb.njit(cache=True)
def central_difference_steps(
    nsteps, x, u, u_prev, bonds, state, law, cond, schedule, out, scratch
):
    """Advance ``nsteps`` central-difference steps, in place.

    u^{n+1} = [(L^n + b^n) + (2 rho/dt^2) u^n - (rho/dt^2 - C/(2 dt)) u^{n-1}]
              / (rho/dt^2 + C/(2 dt))                       paper Eq. (25); C = 0 is Eq. (22).

    The k-th step takes the load factors ``schedule.factors[k]`` (lam^n) and ``[k + 1]``;
    body force density is lam^n * b_load + b_const, and a fixed degree of freedom takes
    lam^{n+1} * u_fix_load + u_fix_const + Lambda^{n+1} * u_fix_rate.

    Parameters
    ----------
    u, u_prev
        u^n and u^{n-1}, shape (n, d), m. On return they hold the two newest states, swapped
        when ``nsteps`` is odd: the caller swaps its references back.
    bonds, law
        The model's :class:`~perifrac.bonds.arrays.BondArrays`, and the pair (its material's
        kernel parameters, its damage model's).
    state
        Bond states, shape (nb,), updated as bonds break.
    cond
        The :class:`~perifrac.conditions.ConditionArrays`.
    schedule
        A :class:`Schedule`.
    out
        :class:`StepOutputs` of the last step; its ``nbroke`` is a workspace.
    scratch
        Workspace of :meth:`perifrac.model.Model.workspace`.

    Returns
    -------
    int
        Bond entries broken during these steps (each bond counts twice).
    """
    rho, dt, damping, factors, integrals = schedule
    params, damage, memory = law
    coefs = (
        rho / (dt * dt) + damping / (2.0 * dt),
        2.0 * rho / (dt * dt),
        rho / (dt * dt) - damping / (2.0 * dt),
    )
    nbroke = out.nbroke
    total_broken = 0
    for k in range(nsteps):
        step = coefs + (factors[k], factors[k + 1], integrals[k + 1])
        # u^n is read, u^{n-1} is overwritten by u^{n+1}: the buffers swap roles each step
        cur, new = (u, u_prev) if k % 2 == 0 else (u_prev, u)
        _step(x, cur, new, bonds, state, params, damage, memory, cond, step, out, scratch)
        for i in range(nbroke.size):
            total_broken += nbroke[i]
    return total_broken


@nb.njit(parallel=True, cache=True)
def entry_stretches(x, u, indptr, indices, length, out):
    """Each bond entry's stretch |xi + eta| / |xi| - 1 at the displacements ``u``, shape (nb,)
    (the static path's tangent weights; numpy's fancy indexing took 21 ms a call at 450k
    entries, a fifth of a path's correction)."""
    n, d = x.shape
    for i in nb.prange(n):
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            sq = 0.0
            for a in range(d):
                c = (x[j, a] + u[j, a]) - (x[i, a] + u[i, a])
                sq += c * c
            out[k] = np.sqrt(sq) / length[k] - 1.0


@nb.njit(parallel=True, cache=True)
def damage(indptr, state, vfac, out):
    """Damage phi_i = 1 - sum of intact V_ij / sum of all V_ij, paper Eq. (5); shape (n,).

    ``vfac`` holds V_ij / V (the particle volume V cancels), shape (nb,).
    """
    n = indptr.size - 1
    for i in nb.prange(n):
        total = 0.0
        intact = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            total += vfac[k]
            if state[k] != BROKEN:
                intact += vfac[k]
        out[i] = 1.0 - intact / total if total > 0.0 else 0.0


@nb.njit(parallel=True, cache=True)
def deformation_gradient(x, u, indptr, indices, vfac, state, out):
    """Nonlocal deformation gradient F_i = (sum y (x) xi V) (sum xi (x) xi V)^-1 over intact bonds.

    Parameters
    ----------
    out
        F per particle, shape (n, d, d); identity where fewer than d bonds are left.
    """
    n, d = x.shape
    for i in nb.prange(n):
        kk = np.zeros((d, d))
        nn = np.zeros((d, d))
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            j = indices[k]
            w = vfac[k]
            for a in range(d):
                xa = x[j, a] - x[i, a]
                ya = xa + u[j, a] - u[i, a]
                for b in range(d):
                    xb = x[j, b] - x[i, b]
                    kk[a, b] += w * xa * xb
                    nn[a, b] += w * ya * xb
        det = np.linalg.det(kk)
        if abs(det) > 0.0 and np.isfinite(det):
            out[i] = nn @ np.linalg.inv(kk)
        else:
            out[i] = np.eye(d)


@nb.njit(parallel=True, cache=True)
def _break_bonds(x, u, bonds, state, params, damage, memory, nbroke, scratch):
    """:func:`break_bonds` over the law's two halves, flat (module docstring)."""
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    first_pass(params, damage, bonds, state, xf, uf, d)
    for i in nb.prange(n):
        _, _, _, broke = particle_force(
            params, damage, bonds, state, memory, i, xf, uf, d, 1, scratch, nb.get_thread_id()
        )
        nbroke[i] = broke
    total = 0
    for i in range(n):
        total += nbroke[i]
    return total


@nb.njit(cache=True, error_model="numpy")
def _rows_force(x, u, bonds, state, params, damage, memory, rows, judge, out, scratch):
    """:func:`rows_force` over the law's two halves, flat (module docstring). A serial loop:
    its rows are few (a process zone's), and a parallel one waited on the cores that MKL's
    threads still spun on after a back-substitution (1 ms a call against 0.1 ms measured on
    the Petersson beam at 2.5 mm, 250 rows). Numpy's error model, as the parallel kernels'
    (a division by zero gives inf, as in :func:`internal_force`, not an exception)."""
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    first_pass(params, damage, bonds, state, xf, uf, d)
    for k in range(rows.size):
        f0, f1, f2, _ = particle_force(
            params, damage, bonds, state, memory, rows[k], xf, uf, d, judge, scratch, 0
        )
        out[k, 0] = f0
        out[k, 1] = f1
        if d == 3:
            out[k, 2] = f2


@nb.njit(cache=True)
def rows_force(x, u, bonds, state, law, rows, judge, out, scratch):
    """L u on the particles ``rows`` alone (int64), out (rows.size, d), N/m^3: the same
    numbers as :func:`internal_force`'s rows, at the cost of those rows' bonds. With
    ``judge`` 1 the rows' bond entries are judged first, as :func:`break_bonds` does (their
    states and history in ``state`` and ``law``'s memory grow), and the force is that of the
    judged entries; with 0 nothing is judged."""
    params, damage, memory = law
    _rows_force(x, u, bonds, state, params, damage, memory, rows, judge, out, scratch)


@nb.njit(cache=True)
def break_bonds(x, u, bonds, state, law, nbroke, scratch):
    """Break every breakable bond that the damage model fails at the displacement u (and
    grow its history); returns entries broken.

    The same judgement as in the stepping kernels (``particle_force`` with breaking on), so
    implicit and explicit solvers break bonds by one rule. ``law`` is (the material's kernel
    parameters, its damage model's), ``nbroke`` a workspace, (n,), and ``scratch`` that of
    :meth:`perifrac.model.Model.workspace`.
    """
    params, damage, memory = law
    return _break_bonds(x, u, bonds, state, params, damage, memory, nbroke, scratch)
