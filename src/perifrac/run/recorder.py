"""The recorder a solver runs with: one object that hands each call to the part that does
the job (:mod:`~perifrac.run.progress`, :mod:`~perifrac.run.history`,
:mod:`~perifrac.run.checkpointer`, :mod:`~perifrac.run.frames`)."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from perifrac.errors import MISSING, Interrupted
from perifrac.run.checkpointer import Checkpointer
from perifrac.run.frames import FrameWriter
from perifrac.run.history import History, read_history
from perifrac.run.observables import probes, reactions
from perifrac.run.progress import Progress
from perifrac.solvers.forcing import count_broken, particle_damage

if TYPE_CHECKING:
    import numpy as np

    from perifrac.model import Model
    from perifrac.output import checkpoint
    from perifrac.output.rundir import RunDir
    from perifrac.solvers.state import State


class Recorder:
    """Collects history rows, VTK frames and checkpoints while a solver runs, and shows its
    progress.

    Attributes
    ----------
    last_good
        A copy of the last state the solver marked good (``keep_good``), the one a diverged
        run's outputs show.
    """

    def __init__(self, model: Model, run_dir: RunDir | None, quiet: bool):
        self.model = model
        self.run_dir = run_dir
        self.out_dir = None if run_dir is None else run_dir.root
        self.last_good: State | None = None
        self.history = History(model)
        self.bar = Progress(model, quiet)
        #: the load that a load factor of 1 stands for and its unit (:meth:`start`)
        self.scale: tuple[float, str] = (1.0, "")
        #: broken bonds in the body when the current load's equilibrium began (:meth:`status`)
        self.broken_base = 0
        self.checkpointer = Checkpointer(model, run_dir)
        self.frame_writer = FrameWriter(model, run_dir)
        self.history.gauges.warn = self.warn
        #: broken bonds in the body at the last frame, for ``output.frames.broken_bonds``
        self.broken_at_frame = 0

    # -- what the parts keep -----------------------------------------------------------------
    @property
    def rows(self) -> list[dict]:
        """The history rows so far."""
        return self.history.rows

    @property
    def frames(self) -> list[tuple[float, str]]:
        """The frames written so far: (time, file) pairs."""
        return self.frame_writer.frames

    @property
    def loop(self) -> dict:
        """Loop positions the solvers publish for checkpoints."""
        return self.checkpointer.loop

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """Arrays a checkpoint holds besides the state's (the search's last stable state)."""
        return self.checkpointer.arrays

    @property
    def resume_arrays(self) -> dict[str, np.ndarray]:
        """The checkpoint's arrays when resuming, else {}."""
        return self.checkpointer.resume_arrays

    # -- progress ---------------------------------------------------------------------------
    def start(self, total: int, scale: tuple[float, str] = (1.0, ""), bounded=False) -> None:
        """Start the bar for ``total`` units (``bounded``: at most that many; a critical-load
        search stops at the failing load); ``scale`` is the load that a load factor of 1
        stands for and its unit, for :meth:`status`."""
        self.scale = scale
        self.bar.start(total, bounded)

    def status(self, state: State, broken: int, work: str) -> None:
        """The bar's status within a load, at most every
        :data:`~perifrac.run.progress.STATUS_INTERVAL` seconds: the current load, the broken
        bonds (:attr:`broken_base` plus the ``broken`` of this load so far, both global) and
        ``work`` (the solver's count: solves, steps).

        Only rank 0 shows a bar, so nothing here may talk to the other ranks.
        """
        if not self.bar.due():
            return
        value, unit = self.scale
        load = f"{state.load_factor * value:.6g} {unit}".rstrip()
        total = self.broken_base + broken
        self.bar.status(f"load {load}, {total} broken bonds, {work}")

    def progress(self, done: int) -> None:
        self.bar.update(done)

    def close(self) -> None:
        self.bar.close()

    def note(self, text: str) -> None:
        """One progress line on stderr (rank 0, unless quiet), above the bar if one shows."""
        self.bar.note(text)

    def warn(self, text: str) -> None:
        """One warning line ``perifrac: warning: <text>`` on stderr (rank 0), quiet or not."""
        line = f"perifrac: warning: {text}"
        if self.bar.quiet:
            if self.model.comm.rank == 0:
                print(line, file=sys.stderr, flush=True)
        else:
            self.bar.note(line)

    # -- samples ----------------------------------------------------------------------------
    def keep_good(self, state: State) -> None:
        # the post-failure dynamics of ADR and static runs steps a state of another class
        if self.last_good is None or type(self.last_good) is not type(state):
            self.last_good = state.copy()
        else:
            self.last_good.restore(state)

    def tick(self, state: State) -> None:
        """Called by quasi-static solvers at each check: a history row every
        ``output.history_every`` steps, when the case asks for them."""
        if self.history.due(state):
            self.sample(state)

    def sample(self, state: State, frame: bool = False, load: bool = False) -> None:
        """A history row of ``state`` and, with ``frame``, a VTK frame; ``load``: ``state``
        holds a load (an accepted load of a search, an increment, a path step), where
        ``output.frames.each_load`` asks for a frame too, as ``output.frames.broken_bonds``
        does at any row once that many more bonds have broken since the last frame."""
        m = self.model
        dmg = particle_damage(m, state)
        self.history.add(state, dmg)
        rule = m.settings.output.frames
        if rule is not None and not frame:
            frame = load and rule.each_load
            broken = self.history.rows[-1]["broken_bonds"]  # global: the same on every rank
            if rule.broken_bonds is not None:
                frame = frame or broken - self.broken_at_frame >= rule.broken_bonds
        if frame:
            self.write_frame(state, dmg)
        self.stream()

    def snapshot(self, state: State, since: float) -> None:
        """A VTK frame and a damage map at ``since`` seconds after the failing load."""
        dmg = particle_damage(self.model, state)
        self.sample(state)
        self.write_frame(state, dmg)
        self.frame_writer.plot_damage(dmg, since)

    def probes(self, u: np.ndarray) -> dict[str, dict[str, float]]:
        """Mean displacement of each probe's particles, m."""
        return probes(self.model, u)

    def reactions(self, state: State) -> dict[str, np.ndarray]:
        """Force the supports exert on the body, per constrained set, shape (d,), N."""
        return reactions(self.model, state)

    def write_frame(self, state: State, dmg: np.ndarray) -> None:
        if self.frame_writer.write(state, dmg):
            if self.model.settings.output.frames is not None:
                self.broken_at_frame = count_broken(self.model, state)
            self.stream()

    def stream(self) -> None:
        """Bring ``history.csv`` and ``series.pvd`` up to date on disk while the run goes on
        (:meth:`perifrac.run.history.History.stream`)."""
        self.history.stream(self.run_dir, self.frames)

    # -- checkpoints ------------------------------------------------------------------------
    def take(self, name: str) -> dict | None:
        """The resume position of loop ``name``, once (None when not resuming)."""
        return self.checkpointer.take(name)

    def safe_point(self, state: State) -> None:
        """Called by the solvers where their loops can be resumed: writes a checkpoint when one
        is due or when the run was interrupted, and stops an interrupted run."""
        write, stop = self.checkpointer.decide(state)
        if write:
            self.write_checkpoint(state)
        if stop:
            raise Interrupted(state.step, written=write)

    def write_checkpoint(self, state: State) -> None:
        """This rank's checkpoint (:meth:`perifrac.run.checkpointer.Checkpointer.write`), with
        the frames so far and how much of ``history.csv`` it stands for (brought up to date
        first, and ``series.pvd`` with it): the rows themselves stay in that file, so that a
        checkpoint costs the same however long the history (collective)."""
        self.history.stream(self.run_dir, self.frames, now=True)
        record = {
            "history": self.history.record(self.run_dir),
            "frames": self.frames,
            "last_tick": self.history.last_tick,
        }
        self.checkpointer.write(state, record)

    def restore(self, ck: checkpoint.Checkpoint, state: State) -> None:
        """Put a checkpoint's state back: arrays, counters, history rows (read back from
        ``history.csv`` by :func:`perifrac.run.checks.check_checkpoint`), frames, loops."""
        meta = self.checkpointer.restore(ck, state)
        if ck.history is None:  # a checkpoint handed to run_case unchecked
            ck.history = read_history(self.out_dir, meta.get("history", MISSING))
        self.history.rows, self.history.file = ck.history
        self.frame_writer.frames = [tuple(f) for f in meta["frames"]]
        self.history.last_tick = meta["last_tick"]
