"""A run's progress on stderr: a bar, and lines above it (rank 0, unless quiet)."""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING

from perifrac.numba_cache import compiled
from perifrac.solvers.registry import solver_class

if TYPE_CHECKING:
    from perifrac.model import Model


#: seconds the bar waits before it shows: runs shorter than that show none
BAR_DELAY = 2.0
#: least seconds between two refreshes of the status within a load (issue 20: a search shows
#: its progress "at least every few seconds"); one refresh is a line rewritten on stderr
STATUS_INTERVAL = 1.0


#: the kernel module whose compiled functions in Numba's cache mark a run that is not the
#: first (every solver evaluates its forces there)
KERNELS = "forces"
#: whether this process said that the kernels compile (once: later runs find them compiled)
_COMPILE_NOTED = False

#: where stderr is not a terminal (a log file, a pipe), a line of progress at each of these
#: fractions of the run's total, in place of a bar redrawn with carriage returns
LOG_FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


def _terminal() -> bool:
    """Whether stderr is a terminal (a closed or replaced stream is not)."""
    try:
        return sys.stderr is not None and sys.stderr.isatty()
    except (AttributeError, ValueError):  # no isatty, or a closed file
        return False


class Progress:
    """The progress bar of a run, counting the solver's ``progress_unit``, with a status after
    it that the quasi-static solvers refresh within a load (:meth:`status`).

    On a terminal the bar is tqdm's. Where stderr is a file or a pipe, no bar is drawn (its
    carriage returns would fill a log with hundreds of kB): a line is written at each tenth
    of the total, and the solvers' notes (a search's line per load) as they come.

    A total that is only a bound (``bounded``: a critical-load search, which stops at the
    failing load, usually long before its ``max``) shows no end and no time left: the bar
    counts the units done and their rate, and says what the bound is.
    """

    def __init__(self, model: Model, quiet: bool):
        self.model = model
        self.quiet = quiet
        self.bar = None
        self._shown = 0.0
        self._log: tuple[int, str] | None = None  # (total, unit) of the lines, off a terminal
        self._logged = 0

    def start(self, total: int, bounded: bool = False) -> None:
        if self.quiet or self.model.comm.rank != 0:
            return
        global _COMPILE_NOTED
        if not _COMPILE_NOTED and not compiled(KERNELS):
            _COMPILE_NOTED = True
            self.note("compiling kernels (first run only, about a minute) ...")
        unit = solver_class(self.model.settings.solver).progress_unit
        if not _terminal():
            self._log = None if bounded else (total, unit)
            self._logged = 0
            return
        from tqdm import tqdm

        # delay: only runs longer than a few seconds show a bar
        self.bar = tqdm(
            total=None if bounded else total,
            delay=BAR_DELAY,
            file=sys.stderr,
            dynamic_ncols=True,
            unit=unit,
            desc=f"(at most {total})" if bounded else None,
        )

    def update(self, done: int) -> None:
        if self._log is not None:
            total, unit = self._log
            reached = [f for f in LOG_FRACTIONS if done >= f * total]
            if total > 0 and len(reached) > self._logged:
                self._logged = len(reached)
                print(f"  {done} of {total} {unit} ({100 * done / total:.0f} %)",
                      file=sys.stderr, flush=True)  # fmt: skip
        if self.bar is not None:
            if done != self.bar.n:  # a new load: the last load's status would be stale
                self.bar.set_postfix_str("", refresh=False)
            self.bar.update(done - self.bar.n)

    def due(self) -> bool:
        """Whether a status given now would show: a bar is on screen (past its delay) and
        the last status is :data:`STATUS_INTERVAL` old."""
        if self.bar is None:
            return False
        now = time.time()  # the clock of tqdm's start_t
        return now >= self.bar.start_t + self.bar.delay and now - self._shown >= STATUS_INTERVAL

    def status(self, text: str) -> None:
        """Show ``text`` after the bar and redraw it now (callers ask :meth:`due` first)."""
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=True)
            self._shown = time.time()

    def close(self) -> None:
        self._log = None
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def note(self, text: str) -> None:
        """One progress line on stderr (rank 0, unless quiet), above the bar if one shows."""
        if self.quiet or self.model.comm.rank != 0:
            return
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr, flush=True)
