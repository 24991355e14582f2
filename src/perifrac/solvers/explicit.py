"""Explicit dynamics, central difference (paper Eq. 22, 23), bonds breaking as it runs."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from perifrac.schema import ExplicitSolver
from perifrac.solvers.interface import Work
from perifrac.solvers.pace import Pace, paced_advance
from perifrac.solvers.state import State, check_finite

if TYPE_CHECKING:
    import numpy as np

    from perifrac.model import Model


def step_count(spec: ExplicitSolver, dt: float) -> int:
    """The steps of ``solver.steps``, or of ``solver.duration`` at time step ``dt`` (s)."""
    return spec.steps if spec.steps is not None else math.ceil(spec.duration / dt - 1e-9)


class ExplicitDynamics:
    """The case's explicit solver: the load factor follows ``solver.load_factor`` in time.
    The state's u, u^{n-1} and bond states are all Eq. (22) needs, so a checkpoint holds no
    arrays of its own."""

    tag = "explicit"
    schema = ExplicitSolver
    progress_unit = "step"
    bytes_per_entry = 0

    def __init__(self, model: Model, state: State):
        self.model = model
        self.spec = model.settings.solver

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        return {}

    def restore_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        pass

    def solve(self, state: State, recorder) -> str:
        """Run from ``state``; returns the final status.

        A history row is recorded every ``output.history_every`` steps and VTK frames at evenly
        spaced steps. The steps between two samples run in calls of bounded wall time
        (:mod:`perifrac.solvers.pace`), with a safe point between calls; none follows the last
        step, so a signal that comes after it leaves the run completed.
        """
        model = self.model
        spec = self.spec
        total = step_count(spec, state.dt)
        lam0, rate, lam_max = spec.load_factor.coefficients()
        every = model.settings.output.history_every or max(1, total // 200)
        frames = {
            round(total * k / model.settings.output.vtk_frames)
            for k in range(1, model.settings.output.vtk_frames + 1)
        }
        if recorder.take("explicit") is None:  # a fresh run, not a resumed one
            state.load_factor = min(lam0, lam_max)
            recorder.sample(state, frame=True)
        recorder.start(total)
        recorder.progress(state.step)
        pace = Pace(model)
        while state.step < total:
            nxt = min(total, (state.step // every + 1) * every)
            upcoming = [f for f in frames if state.step < f < nxt]
            if upcoming:
                nxt = min(upcoming)
            recorder.keep_good(state)
            recorder.loop["explicit"] = {"step": state.step}  # the stretch's start: a marker
            paced_advance(
                model,
                state,
                recorder,
                pace,
                nxt - state.step,
                0.0,
                lam0,
                rate,
                lam_max,
                progress=True,
            )
            check_finite(model, state)
            recorder.sample(state, frame=state.step in frames)
            if state.step < total:
                recorder.safe_point(state)
        return "completed"

    # -- before the run ----------------------------------------------------------------------
    @classmethod
    def check_ranks(cls, spec: ExplicitSolver, ranks: int) -> None:
        pass  # every rank count

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        pass

    @classmethod
    def initial_load_factor(cls, spec: ExplicitSolver) -> float:
        start, _, top = spec.load_factor.coefficients()
        return min(start, top)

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
