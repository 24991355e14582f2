"""The central-difference driver that explicit dynamics, damped relaxation and the
post-failure dynamics share: :func:`advance` runs steps of the stepping kernel, in one Numba
call where it can (:func:`kernel_steps`), one call per step where a rank's ghosts, contact or
a damage model's pass after each step need it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from perifrac.kernels.forces import Schedule, StepOutputs
from perifrac.solvers.forcing import rank_params
from perifrac.solvers.load_path import Ramp

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.solvers.state import CentralState, State


def advance(
    model: Model,
    state: CentralState,
    nsteps: int,
    damping: float,
    lam0: float = 0.0,
    lam_rate: float = 0.0,
    lam_max: float = math.inf,
    *,
    path=None,
    contact=None,
) -> int:
    """Run ``nsteps`` central-difference steps in place; returns bond entries broken (in the
    whole body, on every rank of a parallel run).

    The load factor follows ``path`` (a :mod:`perifrac.solvers.load_path` path), or where it
    is None the ramp min(lam0 + lam_rate t, lam_max). ``contact``, a
    :class:`perifrac.contact.Contact` (its indenters in ``state.impactors``), adds its force
    densities at u^n to the external ones of each step, one kernel call per step.

    A serial run hands the whole loop to one Numba call. A rank of a parallel run must
    refresh its ghosts before every step, so it makes one call per step, after its
    partition's halo exchange (and, for a material with a first pass, that pass and its
    exchange: :func:`rank_params`); ghost rows have no bonds, so the kernel gives them no
    force, and after the last step the ghosts are refreshed once more, so that outputs and
    reactions see current values.
    """
    path = Ramp(lam0, lam_rate, lam_max) if path is None else path
    steps = np.arange(state.step, state.step + nsteps + 1)
    factors = path.factors(steps, state.dt)
    integrals = path.integrals(steps, state.dt)
    work = model.workspace()
    if contact is not None or model.material.damage.after_step is not None:
        broke = _stepwise(model, state, (damping, factors, integrals), work, contact, path)
    elif not model.distributed:
        schedule = Schedule(model.density, state.dt, damping, factors, integrals)
        broke = kernel_steps(model, state, nsteps, schedule, work)
    else:
        broke = 0
        for k in range(nsteps):
            model.exchange(state.u)
            law = rank_params(model, state.u, state.bond_state, state.history)
            one = Schedule(
                model.density, state.dt, damping, factors[k : k + 2], integrals[k : k + 2]
            )
            broke += kernel_steps(model, state, 1, one, work, law)
        model.exchange(state.u)
        broke = model.comm.sum(broke)
    state.step += nsteps
    state.load_factor = float(factors[-1])
    state.broken_entries += broke
    return broke


def _stepwise(model: Model, state: CentralState, load, work, contact, path) -> int:
    """The steps of :func:`advance` one kernel call each, for contact or a damage model with
    a pass after each step. With ``contact``, its force densities at u^n (and the indenters
    at step n) join b_const, the step runs, then the indenters move to step n + 1
    (:meth:`perifrac.contact.Contact.move`; the platens a relaxation holds, its
    ``held_rows``, stay where its load factor puts them); the damage model's pass
    (:meth:`~perifrac.damage.interface.DamageModel`'s ``after_step``: LAMMPS's rule) judges
    the bonds at u^n, where the step's force was. ``load`` is (damping, the load factors,
    their integrals) from the state's step on; returns the bond entries broken (this
    rank's)."""
    damping, factors, integrals = load
    after_step = model.material.damage.after_step
    x, bonds = model.lattice.points, model.bonds
    cond = None if contact is None else model.conditions.arrays()._replace(b_const=contact.b)
    rows = getattr(state, "impactors", None)
    held = None if contact is None else contact.held_rows
    if held is not None:  # platens of a relaxation, where its load factor holds them
        rows = held
    if rows is None:  # short-range contact alone: no indenter
        rows = np.zeros((0, 2 * model.dim + 1))
    broke = 0
    for k in range(factors.size - 1):
        law = None
        if model.distributed:
            model.exchange(state.u)
            law = rank_params(model, state.u, state.bond_state, state.history)
        if contact is not None:
            f = contact.load(state.u, state.bond_state, rows)
            contact.u_old[...] = state.u_prev  # u^{n-1}, which the step overwrites
        one = Schedule(model.density, state.dt, damping, factors[k : k + 2], integrals[k : k + 2])
        broke += kernel_steps(model, state, 1, one, work, law, cond)
        # now state.u is u^{n+1} and state.u_prev u^n
        if contact is not None and held is None:
            contact.move(
                rows, f, (state.u, state.u_prev, contact.u_old), state.step + k, path, state.dt
            )
        if after_step is not None:  # judged at u^n, where the step's force was
            broke += after_step(x, bonds, state.u_prev, state.bond_state, state.history)
    return broke


def outputs(state: State) -> StepOutputs:
    """The state's arrays that the stepping kernels write, as their bundle."""
    return StepOutputs(state.force, state.resid2, state.ext2, state.nbroke)


def kernel_steps(
    model: Model,
    state: CentralState,
    nsteps: int,
    schedule: Schedule,
    scratch,
    law: tuple | None = None,
    cond=None,
) -> int:
    """``nsteps`` steps in one Numba call, at the load factors of ``schedule`` (its arrays
    start at the state's step), ``state.u`` and ``state.u_prev`` left in their roles;
    ``state.step`` is not advanced. ``law`` is the material's over the state's history
    unless given (a rank's, :func:`rank_params`), ``cond`` the model's condition arrays
    unless given (with contact force densities in b_const)."""
    law = model.material.law(state.history) if law is None else law
    cond = model.conditions.arrays() if cond is None else cond
    broke = model.kernels.central_difference_steps(
        nsteps,
        model.lattice.points,
        state.u,
        state.u_prev,
        model.bonds.arrays,
        state.bond_state,
        law,
        cond,
        schedule,
        outputs(state),
        scratch,
    )
    if nsteps % 2:
        state.u, state.u_prev = state.u_prev, state.u
    return broke
