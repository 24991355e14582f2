"""A run's progress on stderr: a bar, and lines above it (rank 0, unless quiet)."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from perifrac.solvers.registry import solver_class

if TYPE_CHECKING:
    from perifrac.model import Model


class Progress:
    """The progress bar of a run, counting the solver's ``progress_unit``."""

    def __init__(self, model: Model, quiet: bool):
        self.model = model
        self.quiet = quiet
        self.bar = None

    def start(self, total: int) -> None:
        if self.quiet or self.model.comm.rank != 0:
            return
        from tqdm import tqdm

        # delay: only runs longer than a few seconds show a bar
        self.bar = tqdm(
            total=total,
            delay=2.0,
            file=sys.stderr,
            dynamic_ncols=True,
            unit=solver_class(self.model.settings.solver).progress_unit,
        )

    def update(self, done: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.bar.n)

    def close(self) -> None:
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
