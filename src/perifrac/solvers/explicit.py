"""Explicit dynamics, central difference (paper Eq. 22, 23), bonds breaking as it runs."""

from __future__ import annotations

import math

from perifrac.model import Model
from perifrac.solvers.pace import Pace, paced_advance
from perifrac.solvers.state import State, check_finite


def solve_explicit(model: Model, state: State, recorder) -> str:
    """Run the case's explicit solver from ``state``; returns the final status.

    The load factor follows ``solver.load_factor`` in time. A history row is recorded every
    ``output.history_every`` steps and VTK frames at evenly spaced steps. The steps between two
    samples run in calls of bounded wall time (:mod:`perifrac.solvers.pace`), with a safe point
    between calls; none follows the last step, so a signal that comes after it leaves the run
    completed.
    """
    spec = model.case.solver
    total = spec.steps if spec.steps is not None else math.ceil(spec.duration / state.dt - 1e-9)
    lam0, rate, lam_max = spec.load_factor.coefficients()
    every = model.case.output.history_every or max(1, total // 200)
    frames = {
        round(total * k / model.case.output.vtk_frames)
        for k in range(1, model.case.output.vtk_frames + 1)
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
            model, state, recorder, pace, nxt - state.step, 0.0, lam0, rate, lam_max, progress=True
        )
        check_finite(model, state)
        recorder.sample(state, frame=state.step in frames)
        if state.step < total:
            recorder.safe_point(state)
    return "completed"
