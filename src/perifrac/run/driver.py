"""The run driver: model + solver -> one run directory of outputs.

All input checks (:func:`perifrac.run.preparation.prepare`) finish before the run directory is
created, so bad input writes nothing.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from perifrac.case import as_case
from perifrac.errors import CaseError, DivergenceError, Interrupted
from perifrac.model import Model
from perifrac.output import checkpoint, overlay, writers
from perifrac.output.rundir import RunDir, check_out
from perifrac.parallel.comm import world
from perifrac.run.checks import check_checkpoint
from perifrac.run.history import history_columns
from perifrac.run.observables import whole_body
from perifrac.run.preparation import prepare
from perifrac.run.recorder import Recorder
from perifrac.run.summary import curve_inputs, summarize, write_outputs
from perifrac.schema import Case
from perifrac.solvers.forcing import particle_damage
from perifrac.solvers.registry import solver_class
from perifrac.solvers.state import State

#: what a run writes in its directory (glob patterns of relative paths): a directory holding
#: such a name but no manifest is refused, and so is a symlink at one (output/rundir.py);
#: --overwrite removes only the files the earlier run's manifest names
RUN_OUTPUTS = (
    "summary.json",
    "history.csv",
    "series.pvd",
    "case.yaml",
    "checkpoint*.npz",
    "*.png",
    "crack_path.csv",
    "crack_path.vtu",
    "vtk",
    "vtk/*",
)
#: the outputs whose files the manifest may name without a fingerprint: the checkpoints
#: (written by each rank, np.savez's own writer) and the frames' pieces of other MPI ranks;
#: rank 0 records the fingerprint of every other file it writes (output/rundir.py)
RUN_UNPRINTED = ("checkpoint*.npz", "vtk/*")


@dataclass
class RunResult:
    """What a run returns to Python callers, whether or not it wrote a run directory.

    Attributes
    ----------
    summary
        What ``summary.json`` holds.
    model, state
        The model and its final state.
    out_dir
        The run directory; None when the run wrote nothing.
    history
        The columns of ``history.csv`` (``step``, ``load``, the probes' ``tip_uy``, ...), each
        an array of one value per sample, in order.
    """

    summary: dict
    model: Model
    state: State
    out_dir: Path | None
    history: dict[str, np.ndarray]

    @property
    def damage(self) -> np.ndarray:
        """Damage of each particle in the final state, paper Eq. (5) (a softening law's partial
        damage counted, :func:`~perifrac.solvers.forcing.particle_damage`), shape (n,), in [0, 1]
        (in a parallel run: this rank's owned particles, rows 0 .. n_owned - 1)."""
        m = self.model
        return particle_damage(m, self.state)[: m.n_owned]


def solve(model: Model, state: State, recorder: Recorder) -> str:
    """Build the case's solver (:mod:`perifrac.solvers.registry`) and run it from ``state``
    (its ``init`` state, put back from a checkpoint when resuming); returns the run
    status."""
    return solver_class(model.settings.solver)(model).solve(state, recorder)


def _claim_run_dir(
    out: Path, comm, *, overwrite: bool = False, force: bool = False, resume: bool = False
) -> RunDir:
    """Lock ``out`` for the run (rank 0 locks; every rank gets the same verdict), refusing an
    earlier run unless ``overwrite`` and files perifrac did not write unless ``force``; then
    clear the earlier run's files (only those its manifest names). See output/rundir.py.

    The checkpoint names of every rank are put in the manifest at once: the checkpoints are
    written by each rank when due, and rank 0 keeps the manifest."""
    run = RunDir.claim(
        out,
        overwrite=overwrite,
        force=force,
        resume=resume,
        outputs=RUN_OUTPUTS,
        unprinted=RUN_UNPRINTED,
        comm=comm,
    )
    run.register(*(checkpoint.name(r, comm.size) for r in range(comm.size)))
    comm.barrier()
    return run


def run_case(
    case: Case | dict | str | os.PathLike,
    out_dir: Path | str | None = None,
    *,
    quiet: bool = True,
    prepared: tuple[Model, float] | None = None,
    overwrite: bool = False,
    force: bool = False,
    resume: checkpoint.Checkpoint | None = None,
    warnings: list[str] | tuple[str, ...] = (),
) -> RunResult:
    """Run a case and write its outputs to ``out_dir`` (none are written when it is None).

    Parameters
    ----------
    case
        A :class:`~perifrac.schema.Case` (checked again: a ``model_copy(update=...)`` skips
        pydantic's checks), a mapping of a case file's contents, or the path of a case file
        (:func:`perifrac.case.as_case`).
    overwrite
        Replace the outputs of an earlier run in ``out_dir`` (refused otherwise): only the files
        its manifest names are removed, and only while they are as perifrac wrote them.
    force
        Write into an ``out_dir`` that holds files perifrac did not write (refused otherwise);
        they are left alone.
    resume
        Continue from this checkpoint of a run in ``out_dir`` (see :func:`resume_run`).
    warnings
        Lines printed to stderr once the run directory is claimed (the CLI's plausibility
        warnings: a refusal before that stays one line).

    Raises
    ------
    TypeError
        When ``case`` is none of the above (None, a number ...).
    CaseError
        On bad input, or an ``out_dir`` that cannot be claimed (output/rundir.py), before
        anything is written.
    OutputError
        When an output cannot be written (a full disk ...): the files written before are kept.
    DivergenceError
        After writing the last good state, when the run blows up.
    Interrupted
        After writing a checkpoint and the outputs so far, on SIGINT / SIGTERM.
    """
    t0 = time.perf_counter()
    case = as_case(case)
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        check_out(out, key="--out" if resume is None else "RUN_DIR", parents=True)
    model, dt = prepared or prepare(case, out_dir)
    comm = model.comm
    run = None
    if out is not None:
        run = _claim_run_dir(
            out, comm, overwrite=overwrite, force=force, resume=resume is not None
        )
    for line in warnings:
        print(line, file=sys.stderr)
    try:
        return _run_in(case, model, dt, run, comm, quiet, resume, t0)
    finally:
        if run is not None:
            run.close()


def _run_in(
    case: Case,
    model: Model,
    dt: float,
    run: RunDir | None,
    comm,
    quiet: bool,
    resume: checkpoint.Checkpoint | None,
    t0: float,
) -> RunResult:
    """The body of :func:`run_case`, in a claimed run directory ``run`` (or none)."""
    out = None if run is None else run.root
    if run is not None and resume is None and comm.rank == 0:
        text = yaml.safe_dump(case.model_dump(exclude_defaults=True), sort_keys=False)
        writers.write_atomic(run.path("case.yaml"), text)
    recorder = Recorder(model, run, quiet)
    state = solver_class(case.solver).init(model, dt)
    if resume is not None:
        recorder.restore(resume, state)
    error = None
    try:
        status = solve(model, state, recorder)
    except DivergenceError as exc:
        error = exc
        status = "diverged"
        state = recorder.last_good or state
    except Interrupted as exc:
        error = exc
        status = "interrupted"
    finally:
        recorder.close()
    dmg = particle_damage(model, state)
    if status != "interrupted" and (not recorder.frames or recorder.frames[-1][0] != state.time):
        recorder.write_frame(state, dmg)
    summary = summarize(case, model, state, dmg, status, time.perf_counter() - t0, recorder, error)
    if out is not None:
        with_plots = status != "interrupted" and (case.output.plots or case.output.crack_path)
        # plots and crack paths need the whole body: a parallel run gathers it on rank 0,
        # once, at the end
        pts, u, dmg_all, roles = (
            whole_body(model, model.lattice.points, state.u, dmg, overlay.roles(model.conditions))
            if with_plots
            else (None, None, None, None)
        )
        inputs = curve_inputs(model)
        if comm.rank == 0:
            write_outputs(run, model, state, summary, recorder, pts, u, dmg_all, roles, inputs)
        comm.barrier()
    if error is not None:
        raise error
    return RunResult(summary, model, state, out, history_columns(recorder.rows))


def resume_run(run_dir: Path | str, *, quiet: bool = True) -> RunResult:
    """Continue an interrupted run from its ``case.yaml`` and ``checkpoint.npz``.

    The checkpoint must be this case's (:func:`checkpoint.case_hash` of the resolved
    ``case.yaml``), written by this perifrac version on as many ranks, with every array and
    value fitting the case (:func:`check_checkpoint`); otherwise a CaseError, before anything
    is written.
    """
    from perifrac.case import load_case

    run_dir = Path(run_dir)
    comm = world()
    mine = checkpoint.name(comm.rank, comm.size)
    for name in ("case.yaml", mine):
        # a checkpoint that is there but no regular file is refused by checkpoint.load
        there = (run_dir / name).is_file() or (name == mine and os.path.lexists(run_dir / name))
        if not there:
            found = sorted(p.name for p in run_dir.glob("checkpoint*.npz"))
            hint = (
                f" (found {', '.join(found)}: resume on the ranks that wrote it)" if found else ""
            )
            raise CaseError("RUN_DIR", str(run_dir), f"must hold {name} from an earlier run{hint}")
    case = load_case(run_dir / "case.yaml")
    model, dt = prepare(case)
    error = None
    try:
        ck = checkpoint.load(run_dir, mine)
        check_checkpoint(ck, model, dt, run_dir / "case.yaml")
    except CaseError as exc:
        error = exc
    # every rank refuses alike, with the first refusing rank's reason
    reasons = comm.concat([] if error is None else [(error.key, error.value, error.allowed)])
    if reasons:
        raise CaseError(*reasons[0])
    steps = [ck.meta["step"]]
    if comm.min(steps[0]) != comm.max(steps[0]):
        raise CaseError(
            "checkpoint.step",
            sorted(set(comm.concat(steps))),
            "must be the same in every rank's checkpoint",
        )
    return run_case(case, run_dir, quiet=quiet, prepared=(model, dt), resume=ck)
