"""The stepping loops of a rank: one ghost exchange, then one step of the serial kernels.

A serial run hands the whole loop to one Numba call (``central_difference_steps``,
``adr_steps``); a rank must refresh its ghosts before every step, so it calls the same
kernels one step at a time. Ghost rows have no bonds, so the kernels
give them no force; their displacements are overwritten by the next exchange. After the
last step the ghosts are refreshed once more, so that outputs and reactions see current
values.
"""

from __future__ import annotations

import numpy as np

from perifrac.kernels.adr import _adr_forces, _adr_update, accumulate, damping_coefficient
from perifrac.kernels.sums import ACC_LIMBS, acc_normalise, acc_value
from perifrac.solvers.state import kernel_steps


def central_difference(model, state, nsteps: int, damping: float, lam0, lam_rate, lam_max):
    """``nsteps`` steps of paper Eq. (25) on this rank's rows; returns the bond entries broken
    here (not reduced). Leaves ``state.u`` and ``state.u_prev`` in their roles."""
    halo = model.part.halo
    work = model.workspace()
    broke = 0
    for k in range(nsteps):
        halo.exchange(state.u)
        broke += kernel_steps(
            model, state, 1, state.step + k, damping, lam0, lam_rate, lam_max, work
        )
    halo.exchange(state.u)
    return broke


def adr(relaxer, state, nsteps: int, first: bool, lam: float) -> int:
    """``nsteps`` ADR steps on this rank's rows (see :mod:`perifrac.kernels.adr`).

    The two sums of the damping coefficient are exact accumulators
    (:mod:`perifrac.kernels.sums`), added over the ranks as integers each step: the same bits
    as the serial run's. Returns the bond entries broken in the whole body."""
    model = relaxer.model
    c = model.conditions
    comm = model.comm
    halo = model.part.halo
    acc = np.zeros((3, ACC_LIMBS), dtype=np.int64)
    work = np.empty(ACC_LIMBS, dtype=np.int64)
    args = relaxer.force_args(state, lam)
    total = 0
    for k in range(nsteps):
        halo.exchange(state.u)
        _adr_forces(*args)
        accumulate(relaxer.num, relaxer.den, model.n_owned, acc)
        acc[2] = 0
        acc[2, 0] = state.nbroke[: model.n_owned].sum()
        comm.sum_limbs(acc)
        total += int(acc[2, 0])
        acc_normalise(acc[0])
        acc_normalise(acc[1])
        coef = damping_coefficient(acc_value(acc[0], work), acc_value(acc[1], work))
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
