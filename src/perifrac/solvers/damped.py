"""The paper's quasi-static solver: local damping (Eq. 15, 24, 25) relaxing each load to the
non-equilibrium criterion (Eq. 18, 19); increments obey the bound of Eq. (17)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from perifrac.contact import Contact, platen_rows
from perifrac.errors import CaseError
from perifrac.schema import AdrSolver, DampedSolver
from perifrac.solvers.forcing import Outcome, judge_relaxation
from perifrac.solvers.quasi_static import QuasiStaticSolver, step_factors
from perifrac.solvers.rigid import RIGID_LEFTOVER, FreeMotion
from perifrac.solvers.state import CentralState, State, initial_state
from perifrac.solvers.stepping import advance

if TYPE_CHECKING:
    from perifrac.model import Model


def platen_travel(model: Model) -> float:
    """The farthest a platen moves per unit load factor, |v| T (m; T the quasi-static
    pseudo-period): a platen is a displacement drive, and a load step moves it at once."""
    speeds = [float(np.linalg.norm(s.velocity)) for s in model.settings.impactors]
    return max(speeds, default=0.0) * QuasiStaticSolver.pseudo_period


def increment_bound(model: Model, dt: float) -> float:
    """The largest load-factor increment that Eq. (17) allows (inf if unbounded).

    Eq. (17): dlambda |F| < 2 rho s0 dx / dt^2, with |F| the largest force density. For a
    prescribed displacement (or a platen's travel, :func:`platen_travel`) the analogue
    dlambda |u| < s0 dx keeps a suddenly moved layer from breaking its nearest bonds. s0 is
    the material's onset stretch: a softening law's s_y, so that no load step damages a bond
    by its jump alone.
    """
    s0 = model.material.onset_stretch
    if not math.isfinite(s0):
        return math.inf
    c = model.conditions
    dx = model.lattice.dx
    fmax = float(np.max(np.linalg.norm(c.b_load, axis=1))) if c.b_load.size else 0.0
    fmax = model.comm.max(fmax)
    umax = float(np.max(np.linalg.norm(c.u_fix_load, axis=1))) if c.u_fix_load.size else 0.0
    umax = max(model.comm.max(umax), platen_travel(model))
    bound = math.inf
    if fmax > 0.0:
        bound = min(bound, 2.0 * model.density * s0 * dx / dt**2 / fmax)  # Eq. (17)
    if umax > 0.0:
        bound = min(bound, s0 * dx / umax)
    return bound


def increment_count(model: Model, dt: float, requested: int, rule: str) -> int:
    """Number of equal increments 0 -> 1 that satisfies Eq. (17): ``split`` raises the count,
    ``refuse`` raises a CaseError instead."""
    bound = increment_bound(model, dt)
    need = 1 if not math.isfinite(bound) else math.floor(1.0 / bound) + 1
    if need <= requested:
        return requested
    if rule == "refuse":
        raise CaseError(
            "solver.increments",
            requested,
            f"violates the increment bound of Eq. (17); needs at least {need}",
        )
    return need


class Relaxation(QuasiStaticSolver):
    """What the two relaxation solvers (damped, ADR) share: steps checked every
    ``check_interval``, at most ``max_steps_per_increment`` per load, and the increment bound
    of Eq. (17)."""

    @classmethod
    def steps_per_part(cls, spec: DampedSolver | AdrSolver) -> int:
        return spec.max_steps_per_increment + spec.check_interval

    @classmethod
    def part_bound(cls, model: Model, dt: float) -> float:
        # the smaller of Eq. (17)'s force and displacement bounds: no solver splits finer
        return increment_bound(model, dt)

    @classmethod
    def work_unit(cls, spec: DampedSolver | AdrSolver) -> tuple[int, str]:
        return spec.check_interval, f"{spec.check_interval} steps"

    #: impactors of prescribed velocity are platens here, held at X^0 + v lambda T while a
    #: load relaxes (:meth:`platens_at`); the short-range force too where the class says so
    takes_platens = True
    takes_short_range: ClassVar[bool] = True

    def __init__(self, model: Model):
        super().__init__(model)
        #: the case's contact (platens, short-range force), or None (platens_at)
        self._contact = Contact.of(model)
        #: the rigid motions the supports leave free, made at the first converged load that
        #: needs them (leftover_rigid)
        self._free_motion: FreeMotion | None = None

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Refuse the short-range force where the class does not take it (the post-failure
        dynamics with contact: :func:`perifrac.contact.check_contact`)."""
        if model.settings.contact.short_range and not cls.takes_short_range:
            raise CaseError(
                "contact.short_range",
                True,
                f"is not taken by solver.type {cls.tag} (its fictitious density has no bound "
                "for the pairs' stiffness): use damped or static",
            )

    def platens_at(self, lam: float) -> Contact | None:
        """The case's contact with its platens held where load factor ``lam`` puts them
        (:func:`perifrac.contact.platen_rows`), for the steps of one load; None without
        contact."""
        contact = self._contact
        if contact is not None:
            m = self.model
            contact.held_rows = platen_rows(m.settings.impactors, m.dim, lam, self.pseudo_period)
        return contact

    def leftover_rigid(self, state: State, done: Outcome, recorder) -> Outcome:
        """At a converged load (``done``), the free rigid motion the relaxation left in u:
        where it exceeds :data:`~perifrac.solvers.rigid.RIGID_LEFTOVER` of the deformation, a
        warning (once per run) and ``solver_info.rigid_motion_left``, the largest fraction
        and its load factor. Relaxation holds no pins, so the motion is what its residual
        drove (issue 32: "removed and reported, or warned about"; the static solver removes
        it). A serial run's check: the fit needs the whole body."""
        if not done.converged or self.model.distributed:
            return done
        if self._free_motion is None:
            m = self.model
            fixed = m.conditions.fixed.astype(bool)
            self._free_motion = FreeMotion(m.lattice.points, fixed, m.lattice.volumes)
        motion = self._free_motion
        if motion.free == 0:
            return done
        _, fraction = motion.measure(state.u)
        if not (np.isfinite(fraction) and fraction > RIGID_LEFTOVER):
            return done
        info = state.extra.setdefault("solver_info", {})
        left = info.get("rigid_motion_left")
        if left is None:
            recorder.note(
                f"warning: a free rigid motion of {fraction:.3g} of the deformation is left at "
                f"load factor {state.load_factor:.6g} ({self.tag} holds no pins; the static "
                "solver removes it); the largest is summary.json's "
                "solver_info.rigid_motion_left"
            )
        if left is None or fraction > left["largest_fraction"]:
            info["rigid_motion_left"] = {
                "largest_fraction": float(fraction),
                "load_factor": float(state.load_factor),
            }
        return done


class DampedRelaxation(Relaxation):
    """Relax a load with local damping C (Eq. 25), checking Eq. (19) every
    ``check_interval`` steps; its state is a :class:`CentralState` (u, u^{n-1} and bond
    states are all Eq. 25 needs)."""

    tag = "damped"
    schema = DampedSolver

    @classmethod
    def init(cls, model: Model, dt: float) -> CentralState:
        """The undeformed body, unloaded, moving with the case's initial velocity."""
        return initial_state(model, dt, cls.initial_load_factor(model.settings.solver))

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Relaxation's contact checks, and a critical-load search's coarse increment against
        Eq. (17), with ``increment_check: refuse`` (a search does not split its
        increments)."""
        super().check(model, dt)
        spec = model.settings.solver
        if spec.load_control is None or spec.increment_check != "refuse":
            return
        bound = increment_bound(model, dt)
        if spec.load_control.coarse >= bound:
            raise CaseError(
                "solver.load_control.coarse",
                spec.load_control.coarse,
                f"violates the increment bound of Eq. (17): must be below {bound:.4g}",
            )

    @classmethod
    def increments(cls, model: Model, dt: float) -> int | None:
        """``solver.increments``, split for Eq. (17) (:func:`increment_count`)."""
        spec = model.settings.solver
        if spec.load_control is not None:
            return None
        if spec.load_factor is None:
            return increment_count(model, dt, spec.increments, spec.increment_check)
        # a table: each increment is split where it passes the bound (loading._apply), or,
        # with increment_check: refuse, its largest |dlambda| is checked here
        bound = increment_bound(model, dt)
        largest = float(np.max(np.abs(np.diff(step_factors(spec, spec.increments)))))
        if spec.increment_check == "refuse" and largest >= bound:
            raise CaseError(
                "solver.increments",
                spec.increments,
                f"gives a load-factor table increment of {largest:.4g}, which violates the "
                f"increment bound of Eq. (17): must be below {bound:.4g}",
            )
        return spec.increments

    def increment_bound(self, state: State) -> float:
        return increment_bound(self.model, state.dt)

    def equilibrate(self, state: CentralState, lam: float, recorder, cap: int | None) -> Outcome:
        """Relax at load factor ``lam`` until Eq. (19) holds with no bond breaking."""
        spec = self.spec
        model = self.model
        resume = recorder.take("equilibrate")
        start = resume["start"] if resume else state.step
        broken = resume["broken"] if resume else 0
        while True:
            recorder.keep_good(state)
            entries = advance(
                model, state, spec.check_interval, spec.damping, lam, 0.0, math.inf,
                contact=self.platens_at(lam),
            )  # fmt: skip
            broken += entries // 2
            done = judge_relaxation(model, state, entries, broken, start, cap, recorder)
            if done is not None:
                return self.leftover_rigid(state, done, recorder)
            recorder.loop["equilibrate"] = {"start": start, "broken": broken}
            recorder.safe_point(state)
