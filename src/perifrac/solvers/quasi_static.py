"""What the three quasi-static solvers share: the loading procedures that drive them, their
step bound and their work estimate (the :class:`~perifrac.solvers.interface.Solver` part).

A subclass adds ``init(model, dt)``, ``equilibrate(state, lam, recorder, cap) -> Outcome``
and ``increment_bound(state)`` (the :class:`~perifrac.solvers.interface.Equilibrium`
protocol, which :mod:`perifrac.loading` drives), and the class methods
:meth:`QuasiStaticSolver.steps_per_part` and :meth:`QuasiStaticSolver.part_bound`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from perifrac.loading import critical_load_search, gauge_following, post_failure, step_loading
from perifrac.solvers.interface import SolverBase, Work
from perifrac.solvers.load_path import Table

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.schema import QuasiStatic
    from perifrac.solvers.state import State


#: the least work of one load increment (or search increment, or gauge step) besides its solve
#: or relaxation checks, in bond-entry updates at the rate the work bound assumes (1e8 per s,
#: perifrac.resources.MAX_WORK): its history row (energies and reactions), the Eq. (19)
#: judgement, the progress. Measured: the static end-loaded plate of tests/conftest.py (230
#: particles, 5288 bond entries) takes 1000 increments in 1.27 s, 1.3 ms each, of which its
#: solve's assembly is 5288 updates (53 us at 1e8/s): 1.3e-3 s x 1e8/s = 1.3e5. So a tiny
#: case's 1e5 increments are counted as the minutes they take, not as their few bonds
INCREMENT_OVERHEAD = 1.3e5


def step_factors(spec: QuasiStatic, increments: int) -> list[float]:
    """The load factors lambda_0 = 0, lambda_1 ... lambda_n of step loading in n =
    ``increments`` increments: m / n (paper Eq. 16), or the table ``solver.load_factor`` at
    n equal steps of its pseudo-time, from 0 to its last point's time."""
    if spec.load_factor is None:
        return [m / increments for m in range(increments + 1)]
    table = Table(spec.load_factor.points)
    steps = np.arange(increments + 1, dtype=np.int64)
    return [float(v) for v in table.factors(steps, float(table.times[-1]) / increments)]


def path_attempts(control) -> int:
    """The most gauge steps a path may try (``solver.control``): each converged one advances
    the gauge by at least ``increment / 2**GAUGE_HALVINGS``, and a failed one halves the step,
    at most GAUGE_HALVINGS times in a row, with one halving given back per converged step; so
    at most as many steps as converge, plus the halvings and one, fail."""
    from perifrac.schema import GAUGE_HALVINGS

    converged = math.ceil(control.max / control.increment) * 2**GAUGE_HALVINGS
    return 2 * converged + GAUGE_HALVINGS + 1


class QuasiStaticSolver(SolverBase):
    """The loading of ``solver.increments`` (Eq. 16) or the critical-load search of
    ``solver.load_control``, then its post-failure dynamics, over the subclass's
    ``equilibrate``."""

    progress_unit: ClassVar[str] = "load"
    bytes_per_entry: ClassVar[int] = 0
    #: the loading's pseudo-time runs 1 s per unit load factor, Abaqus's default period of a
    #: static step (Abaqus Analysis User's Guide, "Static stress analysis": time period 1.0),
    #: so a velocity v drives u = v lambda (1 s)
    pseudo_period: ClassVar[float] = 1.0

    def __init__(self, model: Model):
        self.model = model
        self.spec = model.settings.solver

    def solve(self, state: State, recorder) -> str:
        model = self.model
        state.extra.setdefault("solver_info", {})
        if getattr(self.spec, "control", None) is not None:
            return gauge_following(model, state, recorder, self)
        if self.spec.load_control is not None:
            status = critical_load_search(model, state, recorder, self)
            post_failure(model, state, recorder)
            return status
        increments = self.increments(model, state.dt)
        state.extra["increments"] = increments
        return step_loading(model, state, recorder, self, step_factors(self.spec, increments))

    # -- before the run ----------------------------------------------------------------------
    @classmethod
    def initial_load_factor(cls, spec: QuasiStatic) -> float:
        return 0.0  # the loading starts from the unloaded body

    @classmethod
    def increments(cls, model: Model, dt: float) -> int | None:
        spec = model.settings.solver
        return spec.increments if spec.load_control is None else None

    @classmethod
    def steps_per_part(cls, spec: QuasiStatic) -> int:
        """The most steps (``state.step``) one ``equilibrate`` call may take."""
        raise NotImplementedError

    @classmethod
    def part_bound(cls, model: Model, dt: float) -> float:
        """The smallest load-factor increment any ``equilibrate`` of the case may be split
        into (inf: none is split)."""
        raise NotImplementedError

    @classmethod
    def work_unit(cls, spec: QuasiStatic) -> tuple[int, str]:
        """The least work of one increment, in bond-entry updates per entry, and its name."""
        raise NotImplementedError

    @classmethod
    def step_bound(cls, model: Model, dt: float) -> int:
        """The load increments times their sub-increments (Eq. 17's bound) times the steps one
        sub-increment may take, plus the post-failure dynamics."""
        spec = model.settings.solver
        post = 0 if spec.post_failure is None else math.ceil(spec.post_failure.duration / dt)
        per_part = cls.steps_per_part(spec)
        bound = cls.part_bound(model, dt)
        lc = spec.load_control
        control = getattr(spec, "control", None)
        if control is not None:  # a path on a gauge (perifrac.loading.gauge_following)
            loads, widest = path_attempts(control), 1.0
        elif lc is None:
            loads = cls.increments(model, dt)
            widest = 1.0 / loads
        else:  # each fine unit once, each coarse increment and one taken back
            loads = math.ceil(lc.max / lc.fine) + math.ceil(lc.max / lc.coarse) + 1
            widest = lc.coarse + lc.fine
        parts = 1 if not math.isfinite(bound) else math.floor(widest / bound) + 1
        return loads * parts * per_part + post

    @classmethod
    def work(
        cls, spec: QuasiStatic, entries: float, dt: float | None, increments: int | None
    ) -> list[Work]:
        per, unit = cls.work_unit(spec)  # every increment takes at least that much
        each = per * entries + INCREMENT_OVERHEAD  # and its bookkeeping
        unit = f"{unit} and a history row"
        parts = []
        control = getattr(spec, "control", None)
        if control is not None:
            n = math.ceil(control.max / control.increment)
            how = f"{n} gauge steps of at least {unit}"
            parts.append(Work("solver.control.increment", control.increment, n * each, how))
        elif spec.load_control is None:
            n = spec.increments if increments is None else increments
            how = f"{n} increments of at least {unit}"
            parts.append(Work("solver.increments", spec.increments, n * each, how))
        else:
            lc = spec.load_control
            # the coarse grid up to max, then fine increments up to max after the first damage
            n = math.ceil(lc.max / lc.coarse) + math.ceil(lc.max / lc.fine)
            how = f"up to {n} search increments of at least {unit}"
            parts.append(Work("solver.load_control.fine", lc.fine, n * each, how))
        if spec.post_failure is not None and dt is not None:
            steps = spec.post_failure.duration / dt
            how = f"{steps:.3g} post-failure steps at dt = {dt:.3g} s"
            parts.append(
                Work(
                    "solver.post_failure.duration",
                    spec.post_failure.duration,
                    steps * entries,
                    how,
                )
            )
        return parts
