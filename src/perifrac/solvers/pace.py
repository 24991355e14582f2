"""Stepping in calls of bounded wall time, so that a signal is honoured promptly.

A Numba call cannot be interrupted: Python runs its signal handlers only when the call
returns. A long stretch of steps is therefore cut into calls of about :data:`CALL_SECONDS`
each, sized by the step rate measured on the calls before, with a safe point (checkpoint,
SIGINT) between them. The cuts change no result: each step depends only on the state, so
any split of a stretch gives the same bits; the samples, VTK frames and divergence checks stay
where the solver puts them.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

from perifrac.errors import DivergenceError
from perifrac.solvers.forcing import check_finite
from perifrac.solvers.state import State
from perifrac.solvers.stepping import advance

if TYPE_CHECKING:
    from perifrac.model import Model

#: wall time of one stepping call, s: a SIGINT is honoured within about this (issue 19 item
#: 16 asks for "about a second")
CALL_SECONDS = 0.5
#: a call takes at most this many times the steps of the one before, so that a rate measured
#: on a short call (cold caches, a first compilation) cannot make the next one run long
GROWTH = 4


class Pace:
    """Steps per stepping call, from the step rate of the calls before (first call: one
    step). On several ranks every rank takes the smallest count, so all cut alike."""

    def __init__(self, model: Model):
        self.comm = model.comm
        self.steps = 1

    def measure(self, steps: int, seconds: float) -> None:
        """Size the next call from one of ``steps`` steps that took ``seconds``."""
        rate = steps / max(seconds, 1e-9)  # 1 ns: a timer tick
        want = max(1, min(int(rate * CALL_SECONDS), GROWTH * max(steps, self.steps)))
        self.steps = int(self.comm.min(want))


def paced_advance(
    model: Model,
    state: State,
    recorder,
    pace: Pace,
    nsteps: int,
    damping: float,
    lam0: float = 0.0,
    lam_rate: float = 0.0,
    lam_max: float = math.inf,
    *,
    path=None,
    progress: bool = False,
    contact=None,
) -> None:
    """:func:`advance` ``nsteps`` steps in calls of about :data:`CALL_SECONDS`, with a
    ``recorder.safe_point`` between two calls (never after the last: the caller decides
    there). The caller publishes the loop position (``recorder.loop``) that resumes at any
    step of the stretch before calling. A safe point is skipped while the state fails
    :func:`check_finite`, so that no checkpoint replaces a good one with a blown-up state; the
    caller's check at the end of the stretch names the step, as it would uncut. ``progress``:
    the progress bar counts steps, and moves after each call; ``contact``: the explicit
    solver's :class:`perifrac.contact.Contact`, handed to :func:`advance`."""
    left = nsteps
    while left > 0:
        n = min(left, pace.steps)
        t0 = time.perf_counter()
        advance(model, state, n, damping, lam0, lam_rate, lam_max, path=path, contact=contact)
        pace.measure(n, time.perf_counter() - t0)
        left -= n
        if progress:
            recorder.progress(state.step)
        if left == 0:
            break
        try:
            check_finite(model, state)
        except DivergenceError:
            continue
        recorder.safe_point(state)
