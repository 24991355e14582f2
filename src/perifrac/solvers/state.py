"""The evolving state of a run: each solver's state dataclass and the fields a checkpoint
keeps.

Each solver owns its state dataclass (its ``init`` builds it): :class:`State` holds what every
solver has, :class:`CentralState` adds u^{n-1} for central differences (explicit and damped),
:class:`~perifrac.solvers.adr.AdrState` and :class:`~perifrac.solvers.static.StaticState` add
their own. A field that a checkpoint holds names its key there in its metadata
(:func:`kept`); :func:`kept_arrays`, :func:`kept_scalars` and :func:`put_kept` read and write a
state by those fields, for the one checkpointer of :mod:`perifrac.run.checkpointer`.
The central-difference driver is :mod:`perifrac.solvers.stepping`, the force evaluation and
the guards :mod:`perifrac.solvers.forcing`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from perifrac.damage.interface import new_history

if TYPE_CHECKING:
    from perifrac.model import Model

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
        (u, bond states, damage history) at which ``force`` is L u, where a solver evaluated
        it at the very state it leaves (the static solver at equilibrium), so that the
        reactions need no force of their own (:func:`~perifrac.solvers.forcing.
        current_force`); None where the last force belongs to another displacement: a
        central-difference or ADR step evaluates L u^n and moves on to u^{n+1}. Not kept by
        checkpoints.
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
    force_of: tuple[np.ndarray, np.ndarray, dict] | None = field(default=None, repr=False)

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
