"""The stepping loops of a rank: one ghost exchange, then one step of the serial kernels.

A serial run hands the whole loop to one Numba call (``central_difference_steps``,
``adr_steps``); a rank must refresh its ghosts before every step, so it calls the same
kernels one step at a time. Ghost rows have no bonds, so the kernels
give them no force; their displacements are overwritten by the next exchange. After the
last step the ghosts are refreshed once more, so that outputs and reactions see current
values.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from perifrac.kernels.adr import _adr_forces, _adr_update
from perifrac.kernels.forces import central_difference_steps


def central_difference(model, state, nsteps: int, damping: float, lam0, lam_rate, lam_max):
    """``nsteps`` steps of paper Eq. (25) on this rank's rows; returns the bond entries broken
    here (not reduced). Leaves ``state.u`` and ``state.u_prev`` in their roles."""
    c = model.conditions
    lat = model.lattice
    halo = model.part.halo
    broke = 0
    for k in range(nsteps):
        halo.exchange(state.u)
        broke += central_difference_steps(
            1,
            state.step + k,
            lat.points,
            state.u,
            state.u_prev,
            *model.kernel_args(),
            state.bond_state,
            model.s0,
            model.horizon,
            0.5 * lat.dx,
            model.current_rule,
            model.density,
            state.dt,
            damping,
            c.b_load,
            c.b_const,
            lam0,
            lam_rate,
            lam_max,
            c.fixed,
            c.u_fix_load,
            c.u_fix_const,
            state.force,
            state.resid2,
            state.ext2,
            state.nbroke,
        )
        state.u, state.u_prev = state.u_prev, state.u  # one step: the kernel swapped them
    halo.exchange(state.u)
    return broke


@nb.njit(cache=True)
def _owned_sums(num, den, nbroke, n_owned, out):
    """out = (sum num, sum den, sum nbroke) over the owned rows, in row order."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0
    for i in range(n_owned):
        s0 += num[i]
        s1 += den[i]
        s2 += nbroke[i]
    out[0] = s0
    out[1] = s1
    out[2] = s2


def adr(relaxer, state, nsteps: int, first: bool, lam: float) -> int:
    """``nsteps`` ADR steps on this rank's rows (see :mod:`perifrac.kernels.adr`); the two sums
    of the damping coefficient are reduced over all ranks each step. Returns the bond entries
    broken in the whole body."""
    model = relaxer.model
    c = model.conditions
    b = model.bonds
    lat = model.lattice
    comm = model.comm
    halo = model.part.halo
    sums = np.zeros(3)
    total = 0
    for k in range(nsteps):
        halo.exchange(state.u)
        _adr_forces(
            lat.points,
            state.u,
            b.indptr,
            b.indices,
            b.lengths,
            model.cv,
            state.bond_state,
            model.s0,
            model.horizon,
            0.5 * lat.dx,
            model.current_rule,
            c.b_load,
            c.b_const,
            lam,
            c.fixed,
            relaxer.lam_diag,
            relaxer.v,
            relaxer.f_prev,
            state.force,
            relaxer.num,
            relaxer.den,
            state.resid2,
            state.ext2,
            state.nbroke,
        )
        _owned_sums(relaxer.num, relaxer.den, state.nbroke, model.n_owned, sums)
        snum, sden, broke = comm.sum(sums)
        total += int(broke)
        coef = 0.0
        if snum > 0.0 and sden > 0.0:
            coef = min(2.0 * math.sqrt(snum / sden), 1.999)  # as kernels.adr.adr_steps
        _adr_update(
            state.u,
            relaxer.v,
            state.force,
            relaxer.f_prev,
            relaxer.lam_diag,
            c.fixed,
            c.u_fix_load,
            c.u_fix_const,
            lam,
            coef,
            first and k == 0,
        )
    halo.exchange(state.u)
    return total
