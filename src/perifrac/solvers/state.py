"""The evolving state of a run, and what every solver shares: the time step, the stepping
kernel call and the divergence guard.

Each solver owns its state dataclass (its ``init`` builds it): :class:`State` holds what every
solver has, :class:`CentralState` adds u^{n-1} for central differences (explicit and damped),
:class:`~perifrac.solvers.adr.AdrState` and :class:`~perifrac.solvers.static.StaticState` add
their own. A field that a checkpoint holds names its key there in its metadata
(:func:`kept`); :func:`kept_arrays`, :func:`kept_scalars` and :func:`put_kept` read and write a
state by those fields, for the one checkpointer of :mod:`perifrac.run.checkpointer`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.damage.interface import new_history
from perifrac.errors import CaseError, DivergenceError
from perifrac.kernels.forces import Schedule, StepOutputs
from perifrac.solvers.load_path import Ramp

if TYPE_CHECKING:
    from perifrac.model import Model

#: displacements larger than this multiple of the body's diagonal count as a blow-up
BLOWUP_FACTOR = 1.0
#: the metadata key of a field that a checkpoint holds; its value is the field's name there
CHECKPOINT = "checkpoint"


def kept(key: str, **kwargs) -> dataclasses.Field:
    """A state field that a checkpoint holds under ``key`` (an array in the ``.npz``, a
    scalar in its meta record)."""
    return field(metadata={CHECKPOINT: key}, **kwargs)


@dataclass(kw_only=True)
class State:
    """What every solver's state holds: displacements, bond states, the load factor and the
    counters.

    Attributes
    ----------
    u
        u^n, shape (n, d), m.
    bond_state
        0 broken, 1 intact, 2 unbreakable, shape (nb,), uint8.
    force
        L u^n of the last step, shape (n, d), N/m^3 (ADR keeps L u + b there on free degrees
        of freedom, its out-of-balance force; fixed ones hold L u for the reactions).
    resid2, ext2
        Per particle squared out-of-balance and external force densities over free
        degrees of freedom at the last step, shape (n,).
    nbroke
        Kernel workspace: bond entries broken per particle in the last step, shape (n,).
    dt
        The time step, s.
    step
        The solver's iterations so far: time steps (explicit, damped, post-failure), ADR
        steps, or linear solves (static).
    load_factor, broken_entries, extra
        The load factor, the bond entries broken so far, and what the solver reports
        (``residual``, ``critical_load`` ...; JSON).
    history
        The damage model's history arrays by field name
        (:class:`~perifrac.damage.interface.HistoryField`: shape (nb,) per bond entry, (n,)
        per particle); empty for a model that keeps none. Each is a kept array, under its
        field's name.
    force_of
        (u, bond states) at which ``force`` is L u, where a solver evaluated it at the very
        state it leaves (the static solver at equilibrium), so that the reactions need no
        force of their own (:func:`current_force`); None where the last force belongs to
        another displacement: a central-difference or ADR step evaluates L u^n and moves on
        to u^{n+1}. Not kept by checkpoints.
    """

    u: np.ndarray = kept("u")
    bond_state: np.ndarray = kept("bond_state")
    force: np.ndarray
    resid2: np.ndarray
    ext2: np.ndarray
    nbroke: np.ndarray
    dt: float
    step: int = kept("step", default=0)
    load_factor: float = kept("load_factor", default=0.0)
    broken_entries: int = kept("broken_entries", default=0)
    extra: dict = kept("extra", default_factory=dict)
    history: dict[str, np.ndarray] = field(default_factory=dict)
    force_of: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def time(self) -> float:
        return self.step * self.dt

    @property
    def velocity(self) -> np.ndarray:
        """Velocity, shape (n, d), m/s: zero, a quasi-static state is at rest."""
        return np.zeros_like(self.u)

    def restore(self, other: State) -> None:
        """Copy the kept arrays that both states have, ``force``, the counters and ``extra``
        of ``other`` into this one."""
        put_kept(self, kept_arrays(other), kept_scalars(other))
        self.force[:] = other.force
        self.force_of = other.force_of
        self.extra = dict(other.extra)

    def copy(self) -> State:
        """A deep copy (``extra`` one level deep, every history array copied)."""
        return dataclasses.replace(
            self,
            **{
                f.name: getattr(self, f.name).copy()
                for f in dataclasses.fields(self)
                if isinstance(getattr(self, f.name), np.ndarray)
            },
            extra=dict(self.extra),
            history={k: v.copy() for k, v in self.history.items()},
        )


@dataclass(kw_only=True)
class CentralState(State):
    """The state of central differences (paper Eq. 22, 25): u^{n-1} besides u^n.

    Attributes
    ----------
    u_prev
        u^{n-1}, shape (n, d), m.
    """

    u_prev: np.ndarray = kept("u_prev")

    @property
    def velocity(self) -> np.ndarray:
        """Backward-difference velocity (u^n - u^{n-1}) / dt, shape (n, d), m/s."""
        return (self.u - self.u_prev) / self.dt

    @classmethod
    def at_rest(cls, state: State) -> CentralState:
        """A central-difference state at rest (u^{n-1} = u^n) over the arrays of ``state``,
        for the post-failure dynamics of a solver whose state has no u^{n-1}."""
        if isinstance(state, CentralState):
            return state
        base = {f.name: getattr(state, f.name) for f in dataclasses.fields(State)}
        return cls(**base, u_prev=state.u.copy())


@dataclass(kw_only=True)
class ContactState(CentralState):
    """A central-difference state with rigid indenters (:mod:`perifrac.contact`).

    Attributes
    ----------
    impactors
        Per indenter, its centre X^n (d, m), its velocity V^{n-1/2} (d, m/s) and the work its
        force has done on the target (J), shape (m, 2 d + 1).
    """

    impactors: np.ndarray = kept("impactors")


def _kept_fields(state: State, arrays: bool) -> dict[str, str]:
    """Field name -> checkpoint key of the kept arrays (``arrays``) or kept scalars."""
    return {
        f.name: f.metadata[CHECKPOINT]
        for f in dataclasses.fields(state)
        if CHECKPOINT in f.metadata and isinstance(getattr(state, f.name), np.ndarray) == arrays
    }


def kept_arrays(state: State, prefix: str = "") -> dict[str, np.ndarray]:
    """The arrays a checkpoint holds of ``state``, by their keys there (each ``prefix`` +
    key), as they are (not copies): its kept fields, then its damage history by field
    name."""
    out = {prefix + k: getattr(state, name) for name, k in _kept_fields(state, True).items()}
    out.update({prefix + k: v for k, v in state.history.items()})
    return out


def kept_scalars(state: State) -> dict:
    """The counters and ``extra`` a checkpoint holds of ``state``, by their keys there."""
    return {k: getattr(state, name) for name, k in _kept_fields(state, False).items()}


def put_kept(
    state: State, arrays: dict[str, np.ndarray], scalars: dict | None = None, prefix: str = ""
) -> None:
    """Put back into ``state`` those of its kept arrays that ``arrays`` holds (each under
    ``prefix`` + its key; copied into the state's own) and, unless ``scalars`` is None, its
    kept scalars from ``scalars`` (a checkpoint's meta record, validated: each is there)."""
    for name, k in _kept_fields(state, True).items():
        if prefix + k in arrays:
            getattr(state, name)[...] = arrays[prefix + k]
    for k, values in state.history.items():
        if prefix + k in arrays:
            values[...] = arrays[prefix + k]
    if scalars is not None:
        for name, k in _kept_fields(state, False).items():
            setattr(state, name, scalars[k])


def resolve_dt(model: Model, dt: float | None, safety: float, stable: float) -> float:
    """The time step: ``safety * stable``, or ``dt`` checked against the stable bound
    ``stable`` (:meth:`Model.stable_dt`, s)."""
    if dt is None:
        return safety * stable
    if dt > stable:
        raise CaseError(
            "solver.dt",
            dt,
            f"must not exceed the stable time step {stable:.4g} s (Silling-Askari)",
        )
    return dt


def rest_fields(model: Model, dt: float, load_factor: float = 0.0) -> dict:
    """The fields of :class:`State` for the undeformed body at ``load_factor``: fixed degrees
    of freedom at their prescribed value, the rest at zero."""
    n, d = model.n, model.dim
    c = model.conditions
    free = c.fixed == 0
    u = np.where(free, 0.0, load_factor * c.u_fix_load + c.u_fix_const)
    model.exchange(u)  # on a rank, ghosts take their owners' prescribed values
    return {
        "u": u,
        "bond_state": model.bonds.state0.copy(),
        "force": np.zeros((n, d)),
        "resid2": np.zeros(n),
        "ext2": np.zeros(n),
        "nbroke": np.zeros(n, dtype=np.int64),
        "dt": dt,
        "load_factor": load_factor,
        "history": new_history(model.material.damage, n, model.bonds.n_entries),
    }


def initial_state(model: Model, dt: float, load_factor: float = 0.0) -> CentralState:
    """Undeformed central-difference state at ``load_factor``, moving with the case's initial
    velocity.

    Fixed degrees of freedom start at their prescribed value, and
    u^{-1} = u^0 - dt v0 + dt^2/2 a0 so that the first central-difference step starts at v0
    with the acceleration a0 = b(lambda_0) / rho of the undeformed body. A degree of freedom
    that a velocity condition drives starts moving at lambda_0 v: u^{-1} = u^0 - dt lambda_0 v.
    """
    c = model.conditions
    free = c.fixed == 0
    u = np.where(free, 0.0, load_factor * c.u_fix_load + c.u_fix_const)  # before the exchange
    accel = (load_factor * c.b_load + c.b_const) / model.density
    u_prev = u - dt * c.velocity + 0.5 * dt * dt * accel
    u_prev[~free] = u[~free]
    moving = c.u_fix_rate != 0.0
    u_prev[moving] -= dt * load_factor * c.u_fix_rate[moving]
    return CentralState(**rest_fields(model, dt, load_factor), u_prev=u_prev)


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
    (:meth:`perifrac.contact.Contact.move`); the damage model's pass
    (:meth:`~perifrac.damage.interface.DamageModel`'s ``after_step``: LAMMPS's rule) judges
    the bonds at u^n, where the step's force was. ``load`` is (damping, the load factors,
    their integrals) from the state's step on; returns the bond entries broken (this
    rank's)."""
    damping, factors, integrals = load
    after_step = model.material.damage.after_step
    cond = None if contact is None else model.conditions.arrays()._replace(b_const=contact.b)
    rows = getattr(state, "impactors", None)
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
        if contact is not None:
            contact.move(
                rows, f, (state.u, state.u_prev, contact.u_old), state.step + k, path, state.dt
            )
        if after_step is not None:  # judged at u^n, where the step's force was
            x, bonds = model.lattice.points, model.bonds
            broke += after_step(
                x, bonds, state.u_prev, state.bond_state, state.history, model.exchange
            )
    return broke


def outputs(state: State) -> StepOutputs:
    """The state's arrays that the stepping kernels write, as their bundle."""
    return StepOutputs(state.force, state.resid2, state.ext2, state.nbroke)


def rank_params(
    model: Model, u: np.ndarray, bond_state: np.ndarray, history: dict[str, np.ndarray]
) -> tuple[NamedTuple, NamedTuple]:
    """The kernels' ``law`` (the material's params, its damage model's over the state's
    ``history``) for a force pass on a rank of a parallel run, once the ghosts' ``u`` is
    current.

    A material with a first pass (LPS's dilatation) has that pass run here, over the rows
    with bonds (the owned ones), and what it wrote exchanged with the ghosts, so that a force
    near the cut reads the owners' values there, the serial bits; the params returned skip
    the kernels' own pass (:meth:`~perifrac.material.interface.Material.split_params`). A
    material without one (bond-based) gets its own law and nothing else happens.
    """
    material = model.material
    law = material.law(history)
    split = material.split_params()
    if split is None:
        return law
    params, written = split
    model.kernels.material_first_pass(model.lattice.points, u, model.bonds.arrays, bond_state, law)
    for values in written:
        model.exchange(values)
    return params, law[1]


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


def check_finite(model: Model, state: State) -> None:
    """Raise :class:`DivergenceError` on non-finite or runaway displacements (beyond
    :data:`BLOWUP_FACTOR` body diagonals, of a particle that has an intact bond)."""
    comm = model.comm
    u = state.u[: model.n_owned]
    bad = ~np.isfinite(u).all(axis=1)
    reason = "displacement is NaN or inf"
    if not comm.any(bad.any()):
        span = float(np.linalg.norm(model.lattice.upper - model.lattice.lower))
        bad = np.linalg.norm(u, axis=1) > BLOWUP_FACTOR * span
        # a particle without an intact bond is a free fragment: its flight is no sign of
        # divergence (an impact ejects such particles: LAMMPS's PERI example at 240 m/s)
        indptr = model.bonds.indptr
        for i in np.flatnonzero(bad):
            if not np.any(state.bond_state[indptr[i] : indptr[i + 1]] != BROKEN):
                bad[i] = False
        reason = f"displacement exceeds {BLOWUP_FACTOR:g} x the body's diagonal ({span:.3g} m)"
    if comm.any(bad.any()):
        where = comm.concat(model.global_ids[np.flatnonzero(bad)].tolist())
        raise DivergenceError(state.step, where, reason)


def residual_norms(model: Model, state: State) -> tuple[float, float]:
    """(||psi||, reference) of paper Eq. (19) over free degrees of freedom at the last step.

    The reference is the external load ||F||; where no force acts on free degrees of freedom
    (displacement-driven loading) it is the norm of the reaction force densities instead.
    """
    comm = model.comm  # ghost rows are inert: they add nothing to these sums
    psi = math.sqrt(comm.sum(float(np.sum(state.resid2))))
    ref = math.sqrt(comm.sum(float(np.sum(state.ext2))))
    if ref == 0.0:
        fixed = model.conditions.fixed.astype(bool)
        ref = math.sqrt(comm.sum(float(np.sum(state.force[fixed] ** 2))))
    return psi, ref


def current_force(model: Model, state: State) -> np.ndarray:
    """L u at the state's own u and bond states, shape (n, d), N/m^3: the solver's last force
    where it was evaluated there (:attr:`State.force_of`), else evaluated now (no bond
    breaks); the same bits either way, since the same kernel sees the same inputs."""
    if state.force_of is not None:
        u, bonds = state.force_of
        if np.array_equal(u, state.u) and np.array_equal(bonds, state.bond_state):
            return state.force
    return evaluate_force(model, state.u, state.bond_state, state.history)


def evaluate_force(
    model: Model,
    u: np.ndarray,
    bond_state: np.ndarray,
    history: dict[str, np.ndarray] | None = None,
) -> np.ndarray:
    """L u with the given bond states and damage ``history`` (None: the damage model's
    history before the first step), shape (n, d), N/m^3 (no bond breaks, no history grows);
    on a rank of a parallel run ``u``'s ghosts must be current (:func:`rank_params`)."""
    u = np.ascontiguousarray(u, dtype=float)
    out = np.zeros_like(u)
    if history is None:
        history = new_history(model.material.damage, model.n, model.bonds.n_entries)
    if model.distributed:
        law = rank_params(model, u, bond_state, history)
    else:
        law = model.material.law(history)
    model.kernels.internal_force(
        model.lattice.points,
        u,
        model.bonds.arrays,
        bond_state,
        law,
        out,
        model.workspace(),
    )
    return out


@dataclass
class Outcome:
    """What a quasi-static solver reports after trying to reach equilibrium at one load.

    Attributes
    ----------
    converged
        Eq. (19) holds and no bond broke in the last check.
    broken
        Bonds (counted once) broken while equilibrating.
    iterations
        Steps (relaxation) or linear solves (static) spent.
    reason
        Why it stopped when it did not converge.
    """

    converged: bool
    broken: int = 0
    iterations: int = 0
    reason: str = ""


def count_broken(model: Model, state: State) -> int:
    """Broken bonds in the whole body, counted once."""
    return model.comm.sum(int(np.count_nonzero(state.bond_state == 0))) // 2


def judge_relaxation(
    model: Model, state: State, entries: int, broken: int, start: int, cap: int | None, recorder
) -> Outcome | None:
    """After a chunk of relaxation steps (damped or ADR) at one load: the divergence guard,
    the Eq. (19) check and the failure rules; None when relaxation goes on.

    Converged: Eq. (19) holds and no bond broke in the chunk. Failed: more than ``cap`` bonds
    broke at this load, or ``solver.max_steps_per_increment`` steps are spent.
    """
    spec = model.settings.solver
    check_finite(model, state)
    psi, ref = residual_norms(model, state)
    state.extra["residual"] = psi / ref if ref > 0 else 0.0
    recorder.tick(state)
    recorder.status(state, broken, f"{state.step} steps")
    steps = state.step - start
    if entries == 0 and (ref == 0.0 or psi <= spec.beta * ref):  # paper Eq. (19)
        return Outcome(True, broken, steps)
    if cap is not None and broken > cap:
        return Outcome(False, broken, steps, "runaway breaking")
    if steps >= spec.max_steps_per_increment:
        why = "still breaking" if entries else "Eq. (19) not met"
        return Outcome(False, broken, steps, f"step budget spent, {why}")
    return None
