"""Bond forces, breaking and the central-difference step (paper Eq. 3, 4, 6, 21, 22, 25).

Bond state codes (uint8, one per bond entry): 0 broken, 1 intact, 2 intact and never breaking.
The two entries of a bond compute bitwise-identical stretches (xi and eta are differences,
exactly antisymmetric in floating point), so both ends judge a bond identically.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from perifrac.bonds.volumes import volume_factor

BROKEN = 0
INTACT = 1
UNBREAKABLE = 2


@nb.njit(inline="always", cache=True)
def _bond(x, u, i, j, d):
    """Deformed bond vector y = xi + eta and the term 2 xi.eta + eta.eta (= l^2 - |xi|^2)."""
    xi0 = x[j, 0] - x[i, 0]
    xi1 = x[j, 1] - x[i, 1]
    et0 = u[j, 0] - u[i, 0]
    et1 = u[j, 1] - u[i, 1]
    xi2 = 0.0
    et2 = 0.0
    if d == 3:
        xi2 = x[j, 2] - x[i, 2]
        et2 = u[j, 2] - u[i, 2]
    y0 = xi0 + et0
    y1 = xi1 + et1
    y2 = xi2 + et2
    dl2 = (2.0 * xi0 + et0) * et0 + (2.0 * xi1 + et1) * et1 + (2.0 * xi2 + et2) * et2
    return y0, y1, y2, dl2


#: scratch floats per bond entry: the force terms coef * y (3) and the breaking flag
SCRATCH_PER_ENTRY = 4


@nb.njit(inline="always", cache=True)
def _particle_force_d(
    i, xf, uf, indptr, indices, length, cv, state, s0, horizon, half_dx, current_rule, d,
    allow_break, scratch, t,
):  # fmt: skip
    """``_particle_force`` for a dimension d that is a constant once inlined.

    The loop over the entries is branch-free, with unsigned indices (Numba then skips the
    negative-index wrap-around) and no tuple-valued helper (Numba's alias analysis would drop
    the parallel loop's no-alias attributes): so LLVM vectorises it, x_j and u_j gathered.
    Its terms go to this thread's scratch row and are summed afterwards in entry order, so
    the force is the one of a plain serial loop, bit for bit, whatever the vector width.
    """
    ud = np.uint64(d)
    one = np.uint64(1)
    two = np.uint64(2)
    w = np.uint64(SCRATCH_PER_ENTRY)
    p = ud * np.uint64(i)
    k0 = np.uint64(indptr[i])
    k1 = np.uint64(indptr[i + 1])
    t = np.uint64(t)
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
        # dl2 = 2 xi.eta + eta.eta = l^2 - |xi|^2; in 2D no zero third terms are added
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
        # s = (l - |xi|) / |xi| = dl2 / den, without cancellation, paper Eq. (4)
        den = lref * (ell + lref)
        brk = allow_break & (st == INTACT) & (dl2 >= s0 * den)  # s >= s0, den > 0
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
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    for k in range(k0, k1):
        m = w * (k - k0)
        f0 += scratch[t, m]
        f1 += scratch[t, m + one]
        if d == 3:
            f2 += scratch[t, m + two]
    if broke:  # the store into state stays out of the vectorised loop
        for k in range(k0, k1):
            if scratch[t, w * (k - k0) + np.uint64(3)] != 0.0:
                state[k] = BROKEN  # paper Eq. (6): broken for good
    return f0, f1, f2, broke


@nb.njit(inline="always", cache=True)
def _particle_force(
    i, xf, uf, indptr, indices, length, cv, state, s0, horizon, half_dx, current_rule, d,
    allow_break, scratch, t,
):  # fmt: skip
    """Internal force density on particle i (N/m^3) and the number of bonds it broke.

    Parameters
    ----------
    xf, uf
        Positions and displacements, flattened to shape (n d,), m.
    scratch
        Workspace, shape (threads, 4 max_degree); ``t`` is the calling thread's row.
    """
    if d == 2:
        f0, f1, f2, broke = _particle_force_d(
            i, xf, uf, indptr, indices, length, cv, state, s0, horizon, half_dx,
            current_rule, 2, allow_break, scratch, t,
        )  # fmt: skip
    else:
        f0, f1, f2, broke = _particle_force_d(
            i, xf, uf, indptr, indices, length, cv, state, s0, horizon, half_dx,
            current_rule, 3, allow_break, scratch, t,
        )  # fmt: skip
    return f0, f1, f2, broke


@nb.njit(parallel=True, cache=True)
def internal_force(
    x, u, indptr, indices, length, cv, state, horizon, half_dx, current_rule, out, scratch
):
    """L u: the internal force density of every particle, shape (n, d), N/m^3; no breaking.

    ``scratch`` is the workspace of :meth:`perifrac.model.Model.workspace`.
    """
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    for i in nb.prange(n):
        f0, f1, f2, _ = _particle_force(
            i,
            xf,
            uf,
            indptr,
            indices,
            length,
            cv,
            state,
            np.inf,
            horizon,
            half_dx,
            current_rule,
            d,
            False,
            scratch,
            nb.get_thread_id(),
        )
        out[i, 0] = f0
        out[i, 1] = f1
        if d == 3:
            out[i, 2] = f2


@nb.njit(parallel=True, cache=True)
def _step(
    x,
    u,
    u_new,
    indptr,
    indices,
    length,
    cv,
    state,
    s0,
    horizon,
    half_dx,
    current_rule,
    a_new,
    a_cur,
    a_old,
    b_load,
    b_const,
    lam,
    lam_next,
    fixed,
    u_fix_load,
    u_fix_const,
    force,
    resid2,
    ext2,
    nbroke,
    scratch,
):
    """One step of Eq. (25); ``u_new`` holds u^{n-1} on entry and u^{n+1} on return.

    ``nbroke`` (n,) receives the bond entries each particle broke in this step.
    """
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
        r2 = 0.0
        e2 = 0.0
        for a in range(d):
            if fixed[i, a]:
                u_new[i, a] = lam_next * u_fix_load[i, a] + u_fix_const[i, a]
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
    nsteps,
    step0,
    x,
    u,
    u_prev,
    indptr,
    indices,
    length,
    cv,
    state,
    s0,
    horizon,
    half_dx,
    current_rule,
    rho,
    dt,
    damping,
    b_load,
    b_const,
    lam0,
    lam_rate,
    lam_max,
    fixed,
    u_fix_load,
    u_fix_const,
    force,
    resid2,
    ext2,
    nbroke,
    scratch,
):
    """Advance ``nsteps`` central-difference steps, in place.

    u^{n+1} = [(L^n + b^n) + (2 rho/dt^2) u^n - (rho/dt^2 - C/(2 dt)) u^{n-1}]
              / (rho/dt^2 + C/(2 dt))                       paper Eq. (25); C = 0 is Eq. (22).

    The load factor at step n is min(lam0 + lam_rate * n * dt, lam_max); body force density is
    lam * b_load + b_const, and a fixed degree of freedom takes lam * u_fix_load + u_fix_const.

    Parameters
    ----------
    u, u_prev
        u^n and u^{n-1}, shape (n, d), m. On return they hold the two newest states, swapped
        when ``nsteps`` is odd: the caller swaps its references back.
    state
        Bond states, shape (nb,), updated as bonds break.
    force, resid2, ext2
        Outputs of the last step: L^n (n, d) N/m^3, and per particle the squared
        out-of-balance force density and squared external force density summed over its
        free degrees of freedom, shape (n,).
    nbroke
        Workspace, shape (n,), int64.
    scratch
        Workspace of :meth:`perifrac.model.Model.workspace`.

    Returns
    -------
    int
        Bond entries broken during these steps (each bond counts twice).
    """
    a_new = rho / (dt * dt) + damping / (2.0 * dt)
    a_cur = 2.0 * rho / (dt * dt)
    a_old = rho / (dt * dt) - damping / (2.0 * dt)
    total_broken = 0
    for k in range(nsteps):
        step = step0 + k
        lam = min(lam0 + lam_rate * step * dt, lam_max)
        lam_next = min(lam0 + lam_rate * (step + 1) * dt, lam_max)
        # u^n is read, u^{n-1} is overwritten by u^{n+1}: the buffers swap roles each step
        cur, new = (u, u_prev) if k % 2 == 0 else (u_prev, u)
        _step(x, cur, new, indptr, indices, length, cv, state, s0, horizon, half_dx,
              current_rule, a_new, a_cur, a_old, b_load, b_const, lam, lam_next, fixed,
              u_fix_load, u_fix_const, force, resid2, ext2, nbroke, scratch)  # fmt: skip
        for i in range(nbroke.size):
            total_broken += nbroke[i]
    return total_broken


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


@nb.njit(inline="always", cache=True)
def _cv_ref(cv, vfac, current_rule, k):
    """c V_ij of entry k at the reference configuration."""
    return cv[k] * vfac[k] if current_rule else cv[k]


@nb.njit(parallel=True, cache=True)
def stiffness_sum(indptr, length, cv, vfac, current_rule, out):
    """sum_j V_ij c_j / |xi_j| per particle (N/m^4), the Silling-Askari stability sum."""
    n = indptr.size - 1
    for i in nb.prange(n):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            acc += _cv_ref(cv, vfac, current_rule, k) / length[k]
        out[i] = acc


@nb.njit(parallel=True, cache=True)
def strain_energy_density(x, u, indptr, indices, length, cv, vfac, current_rule, state, out):
    """W_i = sum_j (1/4) c s^2 |xi| V_ij (J/m^3) on intact bonds, shape (n,).

    Uses the reference partial volumes, the potential of the ``paper-reference`` and ``none``
    rules; under ``paper-current`` the bond force has no exact potential.
    """
    n, d = x.shape
    for i in nb.prange(n):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            y0, y1, y2, dl2 = _bond(x, u, i, indices[k], d)
            ell = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
            s = dl2 / (length[k] * (ell + length[k]))
            acc += 0.25 * _cv_ref(cv, vfac, current_rule, k) * s * s * length[k]
        out[i] = acc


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
def break_bonds(
    x, u, indptr, indices, length, cv, state, s0, horizon, half_dx, current_rule, nbroke, scratch
):
    """Break every breakable bond with s >= s0 at the displacement u; returns entries broken.

    The same judgement as in the stepping kernels (``_particle_force`` with breaking on), so
    implicit and explicit solvers break bonds by one rule. ``nbroke`` is a workspace, (n,),
    and ``scratch`` that of :meth:`perifrac.model.Model.workspace`.
    """
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    for i in nb.prange(n):
        _, _, _, broke = _particle_force(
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
    total = 0
    for i in range(n):
        total += nbroke[i]
    return total
