"""Running a case: prepare (every input check), solve, record, summarise.

One module per job:

- :mod:`~perifrac.run.preparation`: :func:`prepare`, every input check before anything is written;
- :mod:`~perifrac.run.driver`: :func:`run_case` and :func:`resume_run`, the solve driver;
- :mod:`~perifrac.run.recorder`: what a solver records through, handing each job to
  :mod:`~perifrac.run.progress`, :mod:`~perifrac.run.history`,
  :mod:`~perifrac.run.checkpointer` and :mod:`~perifrac.run.frames`;
- :mod:`~perifrac.run.checks`: whether a checkpoint is this run's;
- :mod:`~perifrac.run.summary`: ``summary.json`` and the outputs written at the end;
- :mod:`~perifrac.run.observables`: whole-body readings (loads, probes, reactions).
"""

from perifrac.run.checkpointer import INTERRUPT
from perifrac.run.checks import LOOPS, check_checkpoint, step_bound
from perifrac.run.driver import RUN_OUTPUTS, RunResult, resume_run, run_case, solve
from perifrac.run.history import history_columns
from perifrac.run.preparation import MIN_DT_FRACTION, prepare
from perifrac.run.recorder import Recorder
from perifrac.run.summary import summarize

__all__ = [
    "INTERRUPT",
    "LOOPS",
    "MIN_DT_FRACTION",
    "RUN_OUTPUTS",
    "Recorder",
    "RunResult",
    "check_checkpoint",
    "history_columns",
    "prepare",
    "resume_run",
    "run_case",
    "solve",
    "step_bound",
    "summarize",
]
