"""The paper's quasi-static solver: local damping (Eq. 15, 24, 25), step-by-step loading
(Eq. 16) under the increment bound (Eq. 17), and the non-equilibrium criterion (Eq. 18, 19)."""

from __future__ import annotations

import math

import numpy as np

from perifrac.errors import CaseError
from perifrac.model import Model
from perifrac.solvers.state import State, advance, check_finite, residual_norms


def increment_count(model: Model, dt: float, requested: int, rule: str) -> int:
    """Number of equal load increments that satisfies the bound of Eq. (17).

    Eq. (17): dlambda * |F| < 2 rho s0 dx / dt^2, with |F| the largest force density. For a
    prescribed displacement the analogue dlambda * |u| < s0 dx keeps a suddenly moved layer
    from breaking its nearest bonds. ``rule`` ``split`` raises the count until both hold;
    ``refuse`` raises a CaseError instead.
    """
    if not math.isfinite(model.s0):
        return requested
    c = model.conditions
    dx = model.lattice.dx
    fmax = float(np.max(np.linalg.norm(c.b_load, axis=1))) if c.b_load.size else 0.0
    umax = float(np.max(np.linalg.norm(c.u_fix_load, axis=1))) if c.u_fix_load.size else 0.0
    need = 1
    if fmax > 0.0:
        bound = 2.0 * model.density * model.s0 * dx / dt**2  # paper Eq. (17)
        need = max(need, math.floor(fmax / bound) + 1)
    if umax > 0.0:
        need = max(need, math.floor(umax / (model.s0 * dx)) + 1)
    if need <= requested:
        return requested
    if rule == "refuse":
        raise CaseError(
            "solver.increments",
            requested,
            f"violates the increment bound of Eq. (17); needs at least {need}",
        )
    return need


def solve_damped(model: Model, state: State, recorder) -> str:
    """Step the load factor 0 -> 1 in equal increments, relaxing each to Eq. (19).

    An increment is applied once the criterion holds at the previous one. Returns
    ``completed``, or ``not_converged`` if an increment exhausts ``max_steps_per_increment``.
    """
    spec = model.case.solver
    n_inc = increment_count(model, state.dt, spec.increments, spec.increment_check)
    state.extra["increments"] = n_inc
    recorder.sample(state, frame=True)
    recorder.start(n_inc)
    frame_stride = max(1, n_inc // model.case.output.vtk_frames)
    for m in range(1, n_inc + 1):
        lam = m / n_inc  # paper Eq. (16), equal increments
        start = state.step
        while True:
            recorder.keep_good(state)
            advance(model, state, spec.check_interval, spec.damping, lam, 0.0, math.inf)
            check_finite(model, state)
            psi, ref = residual_norms(model, state)
            state.extra["residual"] = psi / ref if ref > 0 else 0.0
            converged = ref == 0.0 or psi <= spec.beta * ref  # paper Eq. (19)
            recorder.sample(state, frame=converged and (m % frame_stride == 0 or m == n_inc))
            if converged:
                break
            if state.step - start >= spec.max_steps_per_increment:
                return "not_converged"
        recorder.progress(m)
    return "completed"
