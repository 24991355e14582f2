"""Adaptive dynamic relaxation (Kilic and Madenci 2010) for quasi-static equilibria."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from perifrac.contact import default_stiffness
from perifrac.kernels.adr import RelaxArrays
from perifrac.kernels.sums import ACC_LIMBS
from perifrac.schema import AdrSolver
from perifrac.solvers.damped import Relaxation, platen_travel
from perifrac.solvers.forcing import Outcome, judge_relaxation, rank_params
from perifrac.solvers.state import State, kept, rest_fields
from perifrac.solvers.stepping import outputs

if TYPE_CHECKING:
    from perifrac.model import Model


@dataclass(kw_only=True)
class AdrState(State):
    """The state of ADR: besides the common fields, its fictitious velocity and the last
    step's force, which the Rayleigh-quotient damping of the next step needs.

    Attributes
    ----------
    v
        Fictitious velocity, the last step's displacement increment, shape (n, d), m.
    f_prev
        The last step's out-of-balance force density L u + b, shape (n, d), N/m^3.
    """

    v: np.ndarray = kept("adr_v")
    f_prev: np.ndarray = kept("adr_f_prev")


#: the deepest penetration of a platen the fictitious density is made for, in dx: the
#: explicit solver's stable bound at the default stiffness (0.56 dx,
#: :func:`perifrac.contact.default_stiffness`); a quasi-static contact sits micrometres deep
PLATEN_DEPTH = 0.56


def platen_density(model: Model) -> np.ndarray:
    """What the platens add to each particle's Gershgorin fictitious density, shape (d,): a
    quarter of the row sum of their largest contact block, 2 K p n n^T at p =
    :data:`PLATEN_DEPTH` dx (row sums at most 2 K p sqrt(d)), summed over the platens, K each
    one's stiffness (:func:`perifrac.contact.default_stiffness` where not given). Added to
    every particle, since any may come to touch one."""
    d = model.dim
    default = default_stiffness(model)
    depth = PLATEN_DEPTH * model.lattice.dx
    total = 0.0
    for s in model.settings.impactors:
        k = default if s.stiffness is None else s.stiffness
        total += 0.25 * 2.0 * k * depth * math.sqrt(d)
    return np.full(d, total)


class AdaptiveRelaxation(Relaxation):
    """ADR with a Gershgorin fictitious density and the Rayleigh-quotient damping of
    :mod:`perifrac.kernels.adr`, restarted from rest at each new load; its state is an
    :class:`AdrState`."""

    tag = "adr"
    schema = AdrSolver
    takes_short_range = False  # its pairs' stiffness has no bound in the fictitious density

    @classmethod
    def init(cls, model: Model, dt: float) -> AdrState:
        """The undeformed body at rest, unloaded."""
        shape = (model.n, model.dim)
        fields = rest_fields(model, dt, cls.initial_load_factor(model.settings.solver))
        return AdrState(**fields, v=np.zeros(shape), f_prev=np.zeros(shape))

    def __init__(self, model: Model):
        super().__init__(model)
        n, d = model.n, model.dim
        self.lam_diag = np.empty((n, d))
        model.material.gershgorin_density(model.lattice.points, model.bonds.arrays, self.lam_diag)
        if model.settings.impactors:
            self.lam_diag += platen_density(model)
        self.num = np.zeros(n)  # per-step workspace of the damping's Rayleigh quotient
        self.den = np.zeros(n)

    def increment_bound(self, state: State) -> float:
        """Prescribed displacements move in steps of at most s0 dx (the displacement analogue
        of Eq. 17): ADR restarts from rest at each load, so a larger jump of a boundary layer
        would stretch its nearest bonds past s0 (a softening law: past s_y, the onset of its
        damage, :attr:`~perifrac.material.interface.Material.onset_stretch`) before the body
        follows."""
        s0 = self.model.material.onset_stretch
        if not math.isfinite(s0):
            return math.inf
        c = self.model.conditions
        umax = float(np.max(np.linalg.norm(c.u_fix_load, axis=1))) if c.u_fix_load.size else 0.0
        umax = max(self.model.comm.max(umax), platen_travel(self.model))
        return s0 * self.model.lattice.dx / umax if umax > 0.0 else math.inf

    def equilibrate(self, state: AdrState, lam: float, recorder, cap: int | None) -> Outcome:
        """Relax at load factor ``lam`` until Eq. (19) holds with no bond breaking."""
        model = self.model
        spec = self.spec
        resume = recorder.take("equilibrate")
        start = resume["start"] if resume else state.step
        first = resume["first"] if resume else True
        broken = resume["broken"] if resume else 0
        state.load_factor = lam
        while True:
            recorder.keep_good(state)
            entries = self._steps(state, first, lam)
            first = False
            state.step += spec.check_interval
            broken += entries // 2
            done = judge_relaxation(model, state, entries, broken, start, cap, recorder)
            if done is not None:
                return self.leftover_rigid(state, done, recorder)
            recorder.loop["equilibrate"] = {"start": start, "broken": broken, "first": first}
            recorder.safe_point(state)

    def _steps(self, state: AdrState, first: bool, lam: float) -> int:
        """``solver.check_interval`` ADR steps; bond entries broken in the whole body.

        A serial run hands the loop to one Numba call. A rank of a parallel run calls the two
        halves of the same step (:mod:`perifrac.kernels.adr`) once per step, its halo
        exchange before them and the sum of the exact partial sums over the ranks between
        them: the same bits as the serial run's. A material with a first pass (LPS) has it
        run and exchanged between the halo and the forces (:func:`rank_params`).
        """
        model = self.model
        nsteps = self.spec.check_interval
        relax = RelaxArrays(self.lam_diag, state.v, state.f_prev, self.num, self.den)
        args = (
            model.lattice.points,
            state.u,
            model.bonds.arrays,
            state.bond_state,
            model.material.law(state.history),
            model.conditions.arrays(),
            lam,
            relax,
            outputs(state),
            model.workspace(),
        )
        contact = self.platens_at(lam)
        if not model.distributed and contact is None:
            return model.kernels.adr_steps(nsteps, first, *args)
        exchange = model.exchange
        acc = np.zeros((3, ACC_LIMBS), dtype=np.int64)
        work = np.empty(ACC_LIMBS, dtype=np.int64)
        cond = args[5]
        if contact is not None:  # the platens' force densities at u^n join b_const
            cond = cond._replace(b_const=contact.b)
            args = (*args[:5], cond, *args[6:])
        total = 0
        for k in range(nsteps):
            exchange(state.u)
            law = rank_params(model, state.u, state.bond_state, state.history)
            if contact is not None:
                contact.load(state.u, state.bond_state, contact.held_rows)
            model.kernels.adr_forces(*args[:4], law, *args[5:], model.n_owned, acc)
            model.comm.sum_limbs(acc)
            total += int(
                model.kernels.adr_update(
                    state.u, relax, state.force, cond, lam, acc, work, first and k == 0
                )
            )
        exchange(state.u)
        return total
