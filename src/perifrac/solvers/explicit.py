"""Explicit dynamics, central difference (paper Eq. 22, 23), bonds breaking as it runs."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from perifrac.contact import Contact, check_motion, initial_rows
from perifrac.errors import CaseError
from perifrac.schema import ExplicitSolver
from perifrac.solvers.forcing import check_finite
from perifrac.solvers.interface import SolverBase, Work
from perifrac.solvers.load_path import load_path
from perifrac.solvers.pace import Pace, paced_advance
from perifrac.solvers.state import CentralState, ContactState, initial_state

if TYPE_CHECKING:
    from perifrac.model import Model


def step_count(spec: ExplicitSolver, dt: float) -> int:
    """The steps of ``solver.steps``, or of ``solver.duration`` at time step ``dt`` (s)."""
    return spec.steps if spec.steps is not None else math.ceil(spec.duration / dt - 1e-9)


def largest_factor(spec: ExplicitSolver, dt: float) -> float:
    """The largest |lambda| over a run of ``spec`` at time step ``dt`` (s): at its ends (a
    ramp is monotone) or at a table's points within it."""
    end = step_count(spec, dt)
    lam = np.abs(load_path(spec.load_factor).factors(np.array([0, end], np.int64), dt))
    points = spec.load_factor.points or []
    inside = [abs(p[1]) for p in points if p[0] <= end * dt]
    return float(max(lam.max(), *inside)) if inside else float(lam.max())


class ExplicitDynamics(SolverBase):
    """The case's explicit solver: the load factor follows ``solver.load_factor`` in time.
    Its state is a :class:`~perifrac.solvers.state.CentralState`: u, u^{n-1} and bond states
    are all Eq. (22) needs."""

    tag = "explicit"
    schema = ExplicitSolver
    progress_unit = "step"
    bytes_per_entry = 0
    pseudo_period = None  # velocities are integrated in time
    takes_contact = True  # indenters and short-range forces move in real time here

    @classmethod
    def init(cls, model: Model, dt: float) -> CentralState:
        """The undeformed body at the initial load factor, moving with the case's initial
        velocity; with impactors, a :class:`~perifrac.solvers.state.ContactState` holding
        the indenters at their starting centres and velocities."""
        lam0 = cls.initial_load_factor(model.settings.solver)
        state = initial_state(model, dt, lam0)
        if not model.settings.impactors:
            return state
        rows = initial_rows(model.settings.impactors, model.dim, lam0)
        return ContactState(**vars(state), impactors=rows)

    def __init__(self, model: Model):
        self.model = model
        self.spec = model.settings.solver
        self.pace = Pace(model)
        self.path = load_path(self.spec.load_factor)
        self.contact = Contact.of(model)

    def advance(self, state: CentralState, nsteps: int, recorder) -> None:
        """``nsteps`` central-difference steps (Eq. 22, 23) in place, the load factor
        following ``solver.load_factor``, in calls of bounded wall time with safe points
        between them (:func:`perifrac.solvers.pace.paced_advance`)."""
        paced_advance(
            self.model,
            state,
            recorder,
            self.pace,
            nsteps,
            0.0,
            path=self.path,
            progress=True,
            contact=self.contact,
        )

    def solve(self, state: CentralState, recorder) -> str:
        """Run from ``state``; returns the final status.

        A history row is recorded every ``output.history_every`` steps and VTK frames at evenly
        spaced steps. The steps between two samples run in calls of bounded wall time
        (:mod:`perifrac.solvers.pace`), with a safe point between calls; none follows the last
        step, so a signal that comes after it leaves the run completed.
        """
        model = self.model
        spec = self.spec
        total = step_count(spec, state.dt)
        every = model.settings.output.history_every or max(1, total // 200)
        frames = {
            round(total * k / model.settings.output.vtk_frames)
            for k in range(1, model.settings.output.vtk_frames + 1)
        }
        if recorder.take("explicit") is None:  # a fresh run, not a resumed one
            state.load_factor = self.initial_load_factor(spec)
            recorder.sample(state, frame=True)
        recorder.start(total)
        recorder.progress(state.step)
        while state.step < total:
            nxt = min(total, (state.step // every + 1) * every)
            upcoming = [f for f in frames if state.step < f < nxt]
            if upcoming:
                nxt = min(upcoming)
            recorder.keep_good(state)
            recorder.loop["explicit"] = {"step": state.step}  # the stretch's start: a marker
            self.advance(state, nxt - state.step, recorder)
            check_finite(model, state)
            recorder.sample(state, frame=state.step in frames)
            if state.step < total:
                recorder.safe_point(state)
        return "completed"

    # -- before the run ----------------------------------------------------------------------
    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Short-range contact searches the whole body's current positions: one rank only;
        the impactors' step, mass and start (:func:`perifrac.contact.check_motion`)."""
        if model.settings.contact.short_range and model.distributed:
            raise CaseError(
                "contact.short_range",
                True,
                "runs on one rank only (its pair search spans the whole body): run without "
                "mpiexec, or turn it off",
            )
        if model.settings.impactors:
            check_motion(model, dt, largest_factor(model.settings.solver, dt))

    @classmethod
    def initial_load_factor(cls, spec: ExplicitSolver) -> float:
        return float(load_path(spec.load_factor).factors(np.zeros(1, np.int64), 1.0)[0])

    @classmethod
    def increments(cls, model: Model, dt: float) -> int | None:
        return None  # the load factor follows time

    @classmethod
    def step_bound(cls, model: Model, dt: float) -> int:
        return step_count(model.settings.solver, dt)

    @classmethod
    def work(
        cls, spec: ExplicitSolver, entries: float, dt: float | None, increments: int | None
    ) -> list[Work]:
        if spec.steps is not None:
            return [Work("solver.steps", spec.steps, spec.steps * entries, f"{spec.steps} steps")]
        if dt is None:
            return []
        steps = spec.duration / dt
        how = f"{steps:.3g} steps at dt = {dt:.3g} s"
        return [Work("solver.duration", spec.duration, steps * entries, how)]
