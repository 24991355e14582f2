"""Force evaluation and the guards every solver shares: the time step (:func:`resolve_dt`),
L u at a state (:func:`evaluate_force`, :func:`current_force`; a rank's first pass and
exchange, :func:`rank_params`), the divergence guard (:func:`check_finite`), the Eq. (19)
residual (:func:`residual_norms`) and a relaxation's verdict (:func:`judge_relaxation`,
:class:`Outcome`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.contact import runaway
from perifrac.damage.interface import new_history, particle_fields
from perifrac.errors import CaseError, DivergenceError
from perifrac.kernels.fields import bond_stress, damage_field

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.solvers.state import State

#: displacements larger than this multiple of the body's diagonal count as a blow-up
BLOWUP_FACTOR = 1.0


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
    material without one (bond-based) gets its own law. The ghost rows of every per-particle
    field of the damage history are refreshed from their owners first (a damage model writes
    its owned rows only; the per-bond fields have no ghost rows).
    """
    material = model.material
    for name in particle_fields(material.damage):
        model.exchange(history[name])
    law = material.law(history)
    split = material.split_params()
    if split is None:
        return law
    params, written = split
    model.kernels.material_first_pass(model.lattice.points, u, model.bonds.arrays, bond_state, law)
    for values in written:
        model.exchange(values)
    return params, law[1], law[2]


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
    if getattr(state, "impactors", None) is not None:  # the same rows on every rank
        flung = runaway(model, state)
        if flung is not None:
            raise DivergenceError(state.step, [], flung)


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


def force_law(
    model: Model, u: np.ndarray, bond_state: np.ndarray, history: dict[str, np.ndarray] | None
) -> tuple:
    """The kernels' ``law`` for a force pass at ``u`` (contiguous), bond states
    ``bond_state`` and damage ``history`` (None: the damage model's before the first step):
    the material's own law serially, :func:`rank_params`'s on a rank of a parallel run."""
    if history is None:
        history = new_history(model.material.damage, model.n, model.bonds.n_entries)
    if model.distributed:
        return rank_params(model, u, bond_state, history)
    return model.material.law(history)


def particle_stress(model: Model, state: State) -> np.ndarray | None:
    """The bond-force stress of every particle at the state's u, bond states and damage
    history (:func:`perifrac.kernels.fields.bond_stress`), shape (n, d, d), Pa; on a rank
    of a parallel run ``u``'s ghosts must be current, as for :func:`evaluate_force`.

    None for a material whose force loop keeps no terms in the scratch row
    (``scratch_per_entry`` below d: it sums them itself), whose bond forces cannot be read
    back."""
    if model.material.scratch_per_entry < model.dim:
        return None
    u = np.ascontiguousarray(state.u, dtype=float)
    law = force_law(model, u, state.bond_state, state.history)
    return bond_stress(
        model.lattice.points, u, model.bonds.arrays, state.bond_state, law, model.workspace()
    )


def current_force(model: Model, state: State) -> np.ndarray:
    """L u at the state's own u, bond states and damage history, shape (n, d), N/m^3: the
    solver's last force where it was evaluated there (:attr:`State.force_of`), else evaluated
    now (no bond breaks); the same bits either way, since the same kernel sees the same
    inputs."""
    if state.force_of is not None:
        u, bonds, history = state.force_of
        same = np.array_equal(u, state.u) and np.array_equal(bonds, state.bond_state)
        if same and history.keys() == state.history.keys():
            same = all(np.array_equal(v, state.history[k]) for k, v in history.items())
        if same:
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
    law = force_law(model, u, bond_state, history)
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


def particle_damage(model: Model, state: State) -> np.ndarray:
    """Damage of every particle of ``state``, shape (n,): paper Eq. (5), each bond counted by
    its own damage where the damage model has one (a softening law's partial damage,
    :func:`perifrac.kernels.fields.damage_field`)."""
    damage = model.material.damage
    per_bond = getattr(damage, "bond_damage", None)
    weights = model.bond_weights
    indptr = model.bonds.indptr
    if per_bond is None:
        return damage_field(indptr, state.bond_state, weights)
    return damage_field(
        indptr, state.bond_state, weights, per_bond(state.history, state.bond_state)
    )


def softening_count(model: Model, state: State) -> int | None:
    """Bonds softening (damaged, not broken) in the whole body, counted once; None where the
    damage model has no partial damage."""
    damage = model.material.damage
    if getattr(damage, "bond_damage", None) is None:
        return None
    d = damage.bond_damage(state.history, state.bond_state)
    return model.comm.sum(int(np.count_nonzero((d > 0.0) & (d < 1.0)))) // 2


def bond_dissipation(model: Model, state: State) -> np.ndarray | None:
    """The energy each bond entry has dissipated, J (2D: through the thickness), shape (nb,):
    (1/2) V_i cv |xi| d(m), d of the damage model
    (:meth:`~perifrac.damage.softening.Softening.dissipated_stretch_energy`), each bond's two
    entries half each; None where the damage model or the material (a non-pairwise one, LPS)
    has none."""
    damage = model.material.damage
    per_bond = getattr(damage, "dissipated_stretch_energy", None)
    moduli = getattr(model.material, "bond_moduli", None)
    if per_bond is None or moduli is None:
        return None
    b = model.bonds.arrays
    d = per_bond(state.history, state.bond_state)
    vol = model.particle_volumes()[model.bonds.rows()]
    return 0.5 * vol * moduli(b) * b.length * d


def dissipated_energy(model: Model, state: State) -> float | None:
    """The energy the bonds have dissipated in the whole body, J: :func:`bond_dissipation`
    summed over this rank's entries and the ranks; None where there is none."""
    energy = bond_dissipation(model, state)
    if energy is None:
        return None
    own = int(model.bonds.indptr[model.n_owned])  # the entries of this rank's rows
    return model.comm.sum(float(np.sum(energy[:own])))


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
