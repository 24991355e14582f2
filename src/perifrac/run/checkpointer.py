"""A run's checkpoints: the solver's state dataclass (its kept fields,
:func:`perifrac.solvers.state.kept_arrays` and :func:`~perifrac.solvers.state.kept_scalars`),
the loop positions the solvers publish and the loading procedures' arrays; the safe points
where a checkpoint is written when due or when the run is interrupted, and putting one
back."""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING

from perifrac.errors import OutputError
from perifrac.output import checkpoint, writers
from perifrac.solvers.state import kept_arrays, kept_scalars, put_kept
from perifrac.version import __version__

if TYPE_CHECKING:
    import numpy as np

    from perifrac.model import Model
    from perifrac.output.rundir import RunDir
    from perifrac.solvers.state import State

#: set by the CLI's SIGINT / SIGTERM handler: the next safe point checkpoints and stops
INTERRUPT = threading.Event()


class Checkpointer:
    """Writes this rank's ``checkpoint*.npz`` into the run directory (none without one).

    Attributes
    ----------
    loop
        Loop positions the solvers publish for checkpoints, by loop name
        (:data:`perifrac.run.checks.LOOPS`).
    arrays
        Arrays a checkpoint holds besides the state's, by name (the critical-load search's
        last stable state, ``saved_u`` ...).
    resume, resume_arrays
        Loop positions and arrays to resume from (taken once each; {} when not resuming).
    """

    def __init__(self, model: Model, run_dir: RunDir | None):
        self.model = model
        self.out_dir = None if run_dir is None else run_dir.root
        self.loop: dict = {}
        self.arrays: dict[str, np.ndarray] = {}
        self.resume: dict = {}
        self.resume_arrays: dict[str, np.ndarray] = {}
        self._ck_step = 0
        self._ck_time = time.monotonic()
        settings = model.settings
        #: the files the case reads and their hashes as the run started from them
        self.inputs = (
            {} if run_dir is None else checkpoint.input_hashes(settings.geometry, settings.output)
        )

    def take(self, name: str) -> dict | None:
        """The resume position of loop ``name``, once (None when not resuming)."""
        return self.resume.pop(name, None)

    def decide(self, state: State) -> tuple[bool, bool]:
        """Whether a checkpoint is to be written at this safe point (due by ``run`` options, or
        interrupted, and a run directory to write it in), and whether to stop; every rank
        takes the same decisions, or none would finish."""
        comm = self.model.comm
        every = self.model.settings.checkpoints
        due = every.due(state.step - self._ck_step, time.monotonic() - self._ck_time)
        stop = comm.any(INTERRUPT.is_set())
        return self.out_dir is not None and comm.any(due or stop), stop

    def write(self, state: State, record: dict) -> None:
        """This rank's checkpoint: the state's kept fields (whatever the solver's state
        dataclass), the loading's arrays, ``record`` (how much of ``history.csv`` it stands
        for, the frames and last history tick) and what ties them to the run (the case's hash,
        the hashes of the files it reads, the version, ranks, counts), checked by
        :func:`perifrac.run.resume_run`.

        Raises :class:`OutputError` when it cannot be written (a full disk): then no rank's
        checkpoint is replaced, and no temporary file is left."""
        m = self.model
        comm = m.comm
        arrays = kept_arrays(state)
        arrays.update(self.arrays)
        meta = writers.jsonable(
            {
                "perifrac_version": __version__,
                "case_hash": m.settings.case_hash,
                "inputs": self.inputs,
                "dt": state.dt,
                **kept_scalars(state),
                "loop": self.loop,
                **record,
                "ranks": comm.size,
                "rank": comm.rank,
                "particles": m.n,
                "entries": int(state.bond_state.size),
                "particles_global": m.n_global,
                "entries_global": m.entries_global,
            },
            finite_only=False,
        )
        filename = checkpoint.name(comm.rank, comm.size)
        try:
            checkpoint.save(
                self.out_dir, arrays, meta, filename, agree=lambda ok: not comm.any(not ok)
            )
        except OSError as exc:
            had = (self.out_dir / filename).is_file()
            kept = "the previous checkpoint is kept" if had else "no checkpoint was written"
            path = str(self.out_dir / filename)
            raise OutputError(exc.errno, f"{exc.strerror or exc}; {kept}", path) from None
        self._ck_step = state.step
        self._ck_time = time.monotonic()

    def restore(self, ck: checkpoint.Checkpoint, state: State) -> dict:
        """Put a checkpoint's state (the kept fields of ``state``'s dataclass, as
        :func:`perifrac.run.checks.check_checkpoint` found them there) and loops back;
        returns its meta data (the history, frames and last tick are the other parts' to
        take)."""
        meta = ck.meta
        put_kept(state, ck.arrays, meta)
        self._ck_step = state.step
        self.resume = dict(meta["loop"])
        self.resume_arrays = ck.arrays
        self._ck_time = time.monotonic()
        return meta
