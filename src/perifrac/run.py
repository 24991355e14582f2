"""The run driver: model + solver -> one run directory of outputs.

All input checks (case schema, model build, time step, increment bound) finish before the
run directory is created, so bad input writes nothing.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from perifrac.errors import MISSING, CaseError, DivergenceError, Interrupted, OutputError
from perifrac.kernels.fields import damage_field, strain_field, stress_field, von_mises
from perifrac.loading import critical_load_search, load_reference, post_failure, step_loading
from perifrac.material.toughness import calibrated_factor
from perifrac.model import Model, build_model
from perifrac.output import checkpoint, curves, plots, writers
from perifrac.output.rundir import RunDir, check_out
from perifrac.parallel.comm import world
from perifrac.process import peak_rss_mb
from perifrac.reference.closed_forms import timoshenko_tip_deflection
from perifrac.resources import check_resources, check_work, work_parts
from perifrac.schema import Case
from perifrac.solvers import QUASI_STATIC, solve_explicit
from perifrac.solvers.damped import increment_count
from perifrac.solvers.state import (
    State,
    count_broken,
    evaluate_force,
    initial_state,
    resolve_dt,
)
from perifrac.version import __version__

COMPONENTS = "xyz"

#: set by the CLI's SIGINT / SIGTERM handler: the next safe point checkpoints and stops
INTERRUPT = threading.Event()

#: shortest wall time between two rewrites of history.csv and series.pvd during a run, s
STREAM_EVERY = 2.0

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
    "vtk",
    "vtk/*",
)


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
        """Damage of each particle in the final state, paper Eq. (5), shape (n,), in [0, 1]
        (in a parallel run: this rank's owned particles, rows 0 .. n_owned - 1)."""
        m = self.model
        return damage_field(m.bonds.indptr, self.state.bond_state, m.vfac)[: m.n_owned]


def history_columns(rows: list[dict]) -> dict[str, np.ndarray]:
    """History rows as columns, named by the first row as in ``history.csv``; a value a row
    lacks is NaN."""
    if not rows:
        return {}
    return {key: np.asarray([row.get(key, math.nan) for row in rows]) for key in rows[0]}


class Recorder:
    """Collects history rows and VTK frames while a solver runs."""

    def __init__(self, model: Model, run_dir: RunDir | None, quiet: bool):
        self.model = model
        self.run_dir = run_dir
        self.out_dir = None if run_dir is None else run_dir.root
        self.quiet = quiet
        self.rows: list[dict] = []
        self.frames: list[tuple[float, str]] = []
        self.last_good: State | None = None
        self.load_ref, self.load_unit = load_reference(model)
        self.bar = None
        self.loop: dict = {}  # loop positions the solvers publish for checkpoints
        self.arrays: dict[str, np.ndarray] = {}  # solver arrays a checkpoint must hold
        self.resume: dict = {}  # loop positions to resume from, taken once each
        self.resume_arrays: dict[str, np.ndarray] = {}
        self.checkpoints = 0
        self._ck_step = 0
        self._ck_time = time.monotonic()
        if run_dir is not None and model.case.output.vtk:
            run_dir.subdir("vtk")
            # the frames the case asks for, the first and a last one named in the manifest at
            # once, not one rewrite of it per frame (more, as snapshots, are named as they come)
            planned = model.case.output.vtk_frames + 2
            run_dir.register(*(f for k in range(planned) for f in self._frame_files(k)))

    # -- progress ---------------------------------------------------------------------------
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
            unit="step" if self.model.case.solver.type == "explicit" else "load",
        )

    def progress(self, done: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    # -- samples ----------------------------------------------------------------------------
    def keep_good(self, state: State) -> None:
        if self.last_good is None:
            self.last_good = state.copy()
        else:
            self.last_good.restore(state)

    def tick(self, state: State) -> None:
        """Called by quasi-static solvers at each check: a history row every
        ``output.history_every`` steps, when the case asks for them."""
        every = self.model.case.output.history_every
        if every and state.step - self._last_tick >= every:
            self._last_tick = state.step
            self.sample(state)

    _last_tick = 0

    # -- checkpoints ------------------------------------------------------------------------
    def take(self, name: str) -> dict | None:
        """The resume position of loop ``name``, once (None when not resuming)."""
        return self.resume.pop(name, None)

    def safe_point(self, state: State) -> None:
        """Called by the solvers where their loops can be resumed: writes a checkpoint when one
        is due or when the run was interrupted, and stops an interrupted run."""
        comm = self.model.comm  # every rank takes the same decisions, or none would finish
        due = self.model.case.run.due(state.step - self._ck_step, time.monotonic() - self._ck_time)
        stop = comm.any(INTERRUPT.is_set())
        if self.out_dir is not None and comm.any(due or stop):
            self.write_checkpoint(state)
        if stop:
            raise Interrupted(state.step)

    def write_checkpoint(self, state: State) -> None:
        """This rank's checkpoint: the state, the solver arrays and what ties them to the run
        (the case's hash, the version, ranks, counts), checked by :func:`resume_run`.

        Raises :class:`OutputError` when it cannot be written (a full disk): then no rank's
        checkpoint is replaced, and no temporary file is left."""
        m = self.model
        comm = m.comm
        arrays = {"u": state.u, "u_prev": state.u_prev, "bond_state": state.bond_state}
        arrays.update(self.arrays)
        meta = writers.jsonable(
            {
                "perifrac_version": __version__,
                "case_hash": checkpoint.case_hash(m.case),
                "step": state.step,
                "dt": state.dt,
                "load_factor": state.load_factor,
                "broken_entries": state.broken_entries,
                "extra": state.extra,
                "loop": self.loop,
                "rows": self.rows,
                "frames": self.frames,
                "last_tick": self._last_tick,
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
        self.checkpoints += 1
        self._ck_step = state.step
        self._ck_time = time.monotonic()

    def restore(self, ck: checkpoint.Checkpoint, state: State) -> None:
        """Put a checkpoint's state back: arrays, counters, history rows, frames, loops."""
        meta = ck.meta
        state.u[:] = ck.arrays["u"]
        state.u_prev[:] = ck.arrays["u_prev"]
        state.bond_state[:] = ck.arrays["bond_state"]
        state.step = meta["step"]
        state.load_factor = meta["load_factor"]
        state.broken_entries = meta["broken_entries"]
        state.extra = meta["extra"]
        self.rows = meta["rows"]
        self.frames = [tuple(f) for f in meta["frames"]]
        self._last_tick = meta["last_tick"]
        self._ck_step = state.step
        self.resume = dict(meta["loop"])
        self.resume_arrays = ck.arrays
        self._ck_time = time.monotonic()

    def resumed_arrays(self, expected: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The checkpoint's solver arrays, once each of ``expected`` (the solver's own, by
        name) is found there with its shape; {} when not resuming.

        Raises
        ------
        CaseError
            On every rank, when a rank's checkpoint lacks one.
        """
        if not self.resume_arrays:
            return {}
        missing = [
            k
            for k, a in expected.items()
            if k not in self.resume_arrays or self.resume_arrays[k].shape != a.shape
        ]
        comm = self.model.comm
        missing = comm.concat(missing)
        if missing:
            raise CaseError(
                f"checkpoint.{missing[0]}",
                MISSING,
                f"a {self.model.case.solver.type} run's checkpoint must hold it",
            )
        return self.resume_arrays

    def snapshot(self, state: State, since: float) -> None:
        """A VTK frame and a damage map at ``since`` seconds after the failing load."""
        dmg = damage_field(self.model.bonds.indptr, state.bond_state, self.model.vfac)
        self.sample(state)
        self.write_frame(state, dmg)
        if self.out_dir is not None and self.model.case.output.plots:
            name = f"damage_after_{since * 1e3:.3f}ms.png"
            pts, dmg = whole_body(self.model, self.model.lattice.points, dmg)
            if pts is not None:
                plots.plot_damage(
                    self.run_dir.path(name),
                    pts,
                    dmg,
                    f"{self.model.case.name}: damage {since * 1e3:.3f} ms after failure",
                )

    def probes(self, u: np.ndarray) -> dict[str, dict[str, float]]:
        """Mean displacement of each probe's particles, m."""
        part = self.model.part
        if part is not None:
            comm = part.comm
            return {
                name: {
                    f"u{COMPONENTS[a]}": comm.sum(float(u[idx, a].sum())) / part.probe_counts[name]
                    for a in range(u.shape[1])
                }
                for name, idx in self.model.probes.items()
            }
        return {
            name: {f"u{COMPONENTS[a]}": float(u[idx, a].mean()) for a in range(u.shape[1])}
            for name, idx in self.model.probes.items()
        }

    def reactions(self, state: State) -> dict[str, np.ndarray]:
        """Force the supports exert on the body, per constrained set, shape (d,), N."""
        m = self.model
        f = evaluate_force(m, state.u, state.bond_state)
        c = m.conditions
        b = state.load_factor * c.b_load + c.b_const
        out = {}
        for name, dof in m.conditions.supports.items():
            out[name] = -m.comm.sum(np.where(dof, f + b, 0.0).sum(axis=0)) * m.volume
        return out

    def sample(self, state: State, frame: bool = False) -> None:
        m = self.model
        dmg = damage_field(m.bonds.indptr, state.bond_state, m.vfac)
        row = {
            "step": state.step,
            "time": state.time,
            "load_factor": state.load_factor,
            "load": state.load_factor * self.load_ref,
        }
        load = state.load_factor * total_load(m)
        for a in range(m.dim):
            row[f"applied_load_{COMPONENTS[a]}"] = float(load[a])
        row["residual"] = state.extra.get("residual", math.nan)
        row["broken_bonds"] = count_broken(m, state)
        row["max_damage"] = m.comm.max(float(dmg.max()) if dmg.size else 0.0)
        w = np.empty(m.n)
        m.material.strain_energy_density(
            m.lattice.points, state.u, m.bond_arrays, state.bond_state, w
        )
        row["strain_energy"] = m.comm.sum(float(w.sum() * m.volume))
        v = state.velocity[: m.n_owned]
        row["kinetic_energy"] = m.comm.sum(float(0.5 * m.density * m.volume * np.sum(v * v)))
        for name, comps in self.probes(state.u).items():
            for comp, val in comps.items():
                row[f"{name}_{comp}"] = val
        for name, r in self.reactions(state).items():
            for a in range(m.dim):
                row[f"reaction_{name}_{COMPONENTS[a]}"] = float(r[a])
        self.rows.append(row)
        if frame:
            self.write_frame(state, dmg)
        self.stream()

    def stream(self) -> None:
        """Bring ``history.csv`` and ``series.pvd`` up to date on disk while the run goes on,
        at most every :data:`STREAM_EVERY` seconds (rank 0; each an atomic rewrite), so a
        running job can be watched."""
        if self.run_dir is None or self.model.comm.rank != 0:
            return
        now = time.monotonic()
        if now - self._streamed < STREAM_EVERY:
            return
        self._streamed = now
        if self.rows:
            writers.write_history(self.run_dir.path("history.csv"), self.rows)
        if self.frames:
            writers.write_pvd(self.run_dir.path("series.pvd"), self.frames)

    _streamed = -math.inf

    def note(self, text: str) -> None:
        """One progress line on stderr (rank 0, unless quiet), above the bar if one shows."""
        if self.quiet or self.model.comm.rank != 0:
            return
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr, flush=True)

    def fields(self, state: State, dmg: np.ndarray) -> dict[str, np.ndarray]:
        """Point data of a frame for the owned particles, each shape (n_owned, ...)."""
        m = self.model
        eps = strain_field(
            m.lattice.points, state.u, m.bonds.indptr, m.bonds.indices, m.vfac, state.bond_state
        )
        mat = m.case.material
        sig = stress_field(eps, mat.youngs_modulus, m.poisson, m.case.dimension)
        data = {"displacement": state.u, "damage": dmg}
        for a in range(m.dim):
            for b in range(a, m.dim):
                key = COMPONENTS[a] + COMPONENTS[b]
                data[f"strain_{key}"] = eps[:, a, b]
                data[f"stress_{key}"] = sig[:, a, b]
        data["stress_von_mises"] = von_mises(sig, m.poisson, m.case.dimension)
        if m.part is None:
            return data
        own = m.n_owned
        data = {k: v[:own] for k, v in data.items()}
        data["global_id"] = m.global_ids[:own]
        return data

    def _frame_files(self, k: int) -> list[str]:
        """The files of frame ``k``: its ``.vtu``, or its ``.pvtu`` and every rank's piece."""
        stem = f"vtk/frame_{k:05d}"
        if self.model.part is None:
            return [f"{stem}.vtu"]
        size = self.model.comm.size
        return [f"{stem}.pvtu"] + [f"{stem}_{r:04d}.vtu" for r in range(size)]

    def write_frame(self, state: State, dmg: np.ndarray) -> None:
        if self.out_dir is None or not self.model.case.output.vtk:
            return
        m = self.model
        data = self.fields(state, dmg)
        run = self.run_dir
        files = self._frame_files(len(self.frames))
        if m.part is None:
            name = files[0]
            writers.write_vtu(run.path(name), m.lattice.points, data)
        else:  # a piece per rank, tied together by a .pvtu from rank 0
            comm = m.comm
            name, pieces = files[0], [Path(f).name for f in files[1:]]
            # rank 0 keeps the manifest: it names every rank's piece before any is written
            run.register(*files)
            comm.barrier()
            piece = run.path(files[1 + comm.rank])
            writers.write_vtu(piece, m.lattice.points[: m.n_owned], data)
            if comm.rank == 0:
                writers.write_pvtu(run.path(name), pieces, data)
        self.frames.append((state.time, name))
        self.stream()


def total_load(model: Model) -> np.ndarray:
    """Sum of the scaled external forces over the whole body at lambda = 1, shape (d,), N."""
    return model.comm.sum(model.conditions.total_load(model.volume))


def whole_body(model: Model, *arrays: np.ndarray) -> list:
    """The owned rows of each array from every rank, in global order, on rank 0; None
    elsewhere. A serial run returns the arrays as they are."""
    if model.part is None:
        return list(arrays)
    return [model.part.gather_owned(a) for a in arrays]


def prepare(
    case: Case, out_dir: Path | str | None = None, *, force: bool = False
) -> tuple[Model, float]:
    """Build and validate everything a run needs; raises CaseError on bad input.

    Memory, disk and work are estimated from the case first (:mod:`perifrac.resources`), so a
    case that would not fit is refused before anything is allocated.
    """
    check_resources(case, None if out_dir is None else Path(out_dir), force=force)
    comm = world()
    if comm.size > 1:
        if case.solver.type == "static":
            raise CaseError(
                "solver.type",
                "static",
                f"the implicit static solver runs on one process, not on {comm.size} MPI "
                "ranks: run it without mpiexec, or use damped or adr",
            )
        from perifrac.parallel.partition import build_local_model

        model = build_local_model(case, comm)
    else:
        model = build_model(case)
    stable = model.stable_dt()  # a reduction over every bond (and rank): once
    dt = resolve_dt(model, case.solver.dt, case.solver.safety, stable)
    _check_duration(case, model, dt, stable, force)
    if case.solver.type == "damped" and case.solver.load_control is not None:
        from perifrac.solvers.damped import increment_bound

        bound = increment_bound(model, dt)
        if case.solver.increment_check == "refuse" and case.solver.load_control.coarse >= bound:
            raise CaseError(
                "solver.load_control.coarse",
                case.solver.load_control.coarse,
                f"violates the increment bound of Eq. (17): must be below {bound:.4g}",
            )
    if case.solver.type == "static":
        from perifrac.solvers import linear
        from perifrac.solvers.static import check_supports

        check_supports(model)
        try:
            linear.choose(case.solver.linear_solver, model.n * model.dim)
        except ValueError as exc:
            raise CaseError("solver.linear_solver", case.solver.linear_solver, str(exc)) from None
    for k, cmp in enumerate(case.compare):
        if cmp.probe not in model.probes:
            raise CaseError(
                f"compare[{k}].probe", cmp.probe, f"must name a probe: {sorted(model.probes)}"
            )
        if cmp.component != "uy" or case.dim != 2:
            raise CaseError(
                f"compare[{k}].component", cmp.component, "timoshenko_cantilever compares uy in 2D"
            )
        # over every rank: the tip force may sit on another rank's particles
        pulled = np.any(model.conditions.b_load[:, 1]) or np.any(model.conditions.b_const[:, 1])
        if not model.comm.any(pulled):
            raise CaseError(
                f"compare[{k}].closed_form", cmp.closed_form, "needs a force in y on the beam"
            )
    return model, dt


#: the smallest time step accepted, as a fraction of the stable one: central differences
#: are second order, so at 1e-3 of the stable step the time error is already 1e-6 of the
#: stable step's; below 1e-6 a smaller step changes only the work (and dt**2 of Eq. 17 can
#: underflow to 0)
MIN_DT_FRACTION = 1e-6


def _check_duration(case: Case, model: Model, dt: float, stable: float, force: bool) -> None:
    """The time step against :data:`MIN_DT_FRACTION` of the stable one ``stable``, the damped step
    loading's increment count (Eq. 17), and the whole run's work, now that dt and the bond
    entries are known, against the bound of :mod:`perifrac.resources`."""
    spec = case.solver
    if not dt >= MIN_DT_FRACTION * stable:
        key, value = (
            ("solver.dt", spec.dt) if spec.dt is not None else ("solver.safety", spec.safety)
        )
        raise CaseError(
            key,
            value,
            f"gives dt = {dt:.3g} s, below {MIN_DT_FRACTION:g} of the stable time step "
            f"{stable:.4g} s: a smaller step changes nothing but the work",
        )
    increments = None
    if spec.type == "damped" and spec.load_control is None:
        increments = increment_count(model, dt, spec.increments, spec.increment_check)
    parts = work_parts(case, float(model.entries_global), dt=dt, increments=increments)
    check_work(parts, force=force)


def solve(model: Model, state: State, recorder: Recorder) -> str:
    """Dispatch to the case's solver and loading procedure; returns the run status."""
    spec = model.case.solver
    if spec.type == "explicit":
        return solve_explicit(model, state, recorder)
    relaxer = QUASI_STATIC[spec.type](model, state)
    recorder.arrays.update(relaxer.checkpoint_arrays())
    relaxer.restore_arrays(recorder.resumed_arrays(relaxer.checkpoint_arrays()))
    state.extra.setdefault("solver_info", {})
    if spec.load_control is not None:
        status = critical_load_search(model, state, recorder, relaxer)
        post_failure(model, state, recorder)
    else:
        increments = spec.increments
        if spec.type == "damped":
            increments = increment_count(model, state.dt, spec.increments, spec.increment_check)
        state.extra["increments"] = increments
        status = step_loading(model, state, recorder, relaxer, increments)
    if spec.type == "static":
        state.extra["solver_info"] = {
            "linear_solver": relaxer.method,
            "factorisations": relaxer.factorisations,
            "pcg_iterations": relaxer.pcg_iterations,
            "pinned_dofs": int(relaxer.pins.size),
            "pin_reaction": relaxer.pin_reaction,
        }
    return status


def _claim_run_dir(
    out: Path, comm, *, overwrite: bool = False, force: bool = False, resume: bool = False
) -> RunDir:
    """Lock ``out`` for the run (rank 0 locks; every rank gets the same verdict), refusing an
    earlier run unless ``overwrite`` and files perifrac did not write unless ``force``; then
    clear the earlier run's files (only those its manifest names). See output/rundir.py.

    The checkpoint names of every rank are put in the manifest at once: the checkpoints are
    written by each rank when due, and rank 0 keeps the manifest."""
    run = RunDir.claim(
        out, overwrite=overwrite, force=force, resume=resume, outputs=RUN_OUTPUTS, comm=comm
    )
    run.register(*(checkpoint.name(r, comm.size) for r in range(comm.size)))
    comm.barrier()
    return run


def run_case(
    case: Case,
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
    overwrite
        Replace the outputs of an earlier run in ``out_dir`` (refused otherwise): only the files
        its manifest names are removed.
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
    lam0 = 0.0
    if case.solver.type == "explicit":
        start, _, top = case.solver.load_factor.coefficients()
        lam0 = min(start, top)
    state = initial_state(model, dt, lam0)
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
    dmg = damage_field(model.bonds.indptr, state.bond_state, model.vfac)
    if status != "interrupted" and (not recorder.frames or recorder.frames[-1][0] != state.time):
        recorder.write_frame(state, dmg)
    summary = summarize(model, state, dmg, status, time.perf_counter() - t0, recorder, error)
    if out is not None:
        with_plots = status != "interrupted" and case.output.plots
        # plots need the whole body: a parallel run gathers it on rank 0, once, at the end
        pts, u, dmg_all = (
            whole_body(model, model.lattice.points, state.u, dmg)
            if with_plots
            else (None, None, None)
        )
        inputs = curve_inputs(model)
        if comm.rank == 0:
            write_outputs(run, model, state, summary, recorder, pts, u, dmg_all, inputs)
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


#: the loops a checkpoint may hold positions of (the solvers' ``recorder.loop`` keys)
LOOPS = ("explicit", "loading", "apply", "equilibrate", "search", "post_failure")
#: what a VTK frame written by :meth:`Recorder.write_frame` is called
_FRAME = "vtk/frame_{:05d}.{}"


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def step_bound(model: Model, dt: float) -> int:
    """The most steps (``state.step``) a run of the case can take: the explicit solver's
    steps; for the quasi-static ones, the load increments times their sub-increments
    (Eq. 17's bound) times the steps one sub-increment may take, plus the post-failure
    dynamics. Larger steps in a checkpoint cannot come from this case."""
    from perifrac.solvers.damped import increment_bound

    spec = model.case.solver
    if spec.type == "explicit":
        return spec.steps if spec.steps is not None else math.ceil(spec.duration / dt - 1e-9)
    post = 0 if spec.post_failure is None else math.ceil(spec.post_failure.duration / dt)
    if spec.type == "static":
        per_part = (spec.max_iterations + 1) * (spec.max_breaking_solves + 1)
        bound = math.inf
    else:
        per_part = spec.max_steps_per_increment + spec.check_interval
        # the smaller of the force and displacement bounds: no solver splits finer
        bound = increment_bound(model, dt)
    lc = spec.load_control
    if lc is None:
        loads = spec.increments
        if spec.type == "damped":
            loads = increment_count(model, dt, spec.increments, spec.increment_check)
        widest = 1.0 / loads
    else:  # each fine unit once, each coarse increment and one taken back
        loads = math.ceil(lc.max / lc.fine) + math.ceil(lc.max / lc.coarse) + 1
        widest = lc.coarse + lc.fine
    parts = 1 if not math.isfinite(bound) else math.floor(widest / bound) + 1
    return loads * parts * per_part + post


def check_checkpoint(ck: checkpoint.Checkpoint, model: Model, dt: float, case_file: Path) -> None:
    """Refuse a checkpoint that is not this run's: another case, another version or rank
    count, arrays of other shapes, dtypes or values, or values out of range.

    Raises
    ------
    CaseError
        Naming the first key of the checkpoint that does not fit.
    """
    meta = ck.meta
    case = model.case
    comm = model.comm

    def need(key: str, ok: bool, allowed: str) -> None:
        if not ok:  # CaseError cuts a long value (the history rows) to keep one line
            raise CaseError(f"checkpoint.meta.{key}", meta.get(key, MISSING), allowed)

    need(
        "perifrac_version",
        meta.get("perifrac_version") == __version__,
        f"must be {__version__}: a run resumes on the perifrac version that wrote it",
    )
    need(
        "case_hash",
        meta.get("case_hash") == checkpoint.case_hash(case),
        f"must be the hash of the case in {case_file}: {ck.path} is another case's",
    )
    need("ranks", meta.get("ranks") == comm.size, f"must be {comm.size}, the ranks resuming it")
    need("rank", meta.get("rank") == comm.rank, f"must be {comm.rank}, its file's rank")
    for key, want in (
        ("particles", model.n),
        ("entries", int(model.state0.size)),
        ("particles_global", model.n_global),
        ("entries_global", model.entries_global),
    ):
        need(key, meta.get(key) == want, f"must be {want}, the case's")
    step = meta.get("step")
    most = step_bound(model, dt)
    need(
        "step",
        _is_int(step) and 0 <= step <= most,
        f"must be an integer from 0 to {most}, the most steps this case takes",
    )
    need("dt", meta.get("dt") == dt, f"must be {dt!r}, the case's time step")
    lam = meta.get("load_factor")
    need("load_factor", _is_real(lam) and math.isfinite(lam), "must be a finite number")
    broken = meta.get("broken_entries")
    need(
        "broken_entries",
        _is_int(broken) and 0 <= broken <= model.entries_global,
        f"must be an integer from 0 to {model.entries_global}, the case's bond entries",
    )
    tick = meta.get("last_tick")  # may pass the step: the search steps back to a stable load
    need("last_tick", _is_int(tick) and 0 <= tick <= most, f"must be an integer from 0 to {most}")
    need("extra", isinstance(meta.get("extra"), dict), "must be a JSON object")
    loop = meta.get("loop")
    need(
        "loop",
        isinstance(loop, dict)
        and all(k in LOOPS and isinstance(v, dict) for k, v in loop.items()),
        f"must map loops of {LOOPS} to their positions",
    )
    rows = meta.get("rows")
    need(
        "rows",
        isinstance(rows, list)
        and all(
            isinstance(r, dict) and all(v is None or _is_real(v) for v in r.values()) for r in rows
        ),
        "must be a list of history rows of numbers",
    )
    frames = meta.get("frames")
    suffix = "vtu" if model.part is None else "pvtu"
    need(
        "frames",
        isinstance(frames, list)
        and all(
            isinstance(f, list)
            and len(f) == 2
            and _is_real(f[0])
            and math.isfinite(f[0])
            and f[1] == _FRAME.format(k, suffix)
            for k, f in enumerate(frames)
        ),
        f"must list the frames written, [time, {_FRAME.format(0, suffix)!r}] ...",
    )
    search = loop.get("search")
    saved = () if search is None or search.get("done") else checkpoint.SAVED
    checkpoint.check_arrays(
        ck,
        floats=(model.n, model.dim),
        bond_state0=model.state0,
        required=checkpoint.STATE + saved,
    )


def compare_rows(model: Model, state: State, probes: dict) -> list[dict]:
    """Probe readings beside the closed forms the case asks for, at the final load."""
    rows = []
    case = model.case
    for cmp in case.compare:
        # timoshenko_cantilever: beam along x, clamped at the left, loaded in y at the tip
        applied = model.conditions.applied_force(state.load_factor, model.volume)
        force = float(model.comm.sum(applied)[1])
        ref = timoshenko_tip_deflection(
            force,
            case.geometry.size[0],
            case.geometry.size[1],
            case.material.youngs_modulus,
            model.poisson,
            case.geometry.thickness,
        )
        ours = probes[cmp.probe][cmp.component]
        rows.append(
            {
                "probe": cmp.probe,
                "component": cmp.component,
                "ours": ours,
                "reference": ref,
                "reference_source": "Timoshenko, paper Eq. (26)",
                "rel_error": (ours - ref) / ref if ref else None,
            }
        )
    return rows


def summarize(
    model: Model,
    state: State,
    dmg: np.ndarray,
    status: str,
    wall: float,
    recorder: Recorder,
    error: Exception | None,
) -> dict:
    case = model.case
    own = model.n_owned
    probes = recorder.probes(state.u)
    rss = peak_rss_mb()  # None on Windows
    s = {
        "perifrac_version": __version__,
        "case": case.name,
        "dimension": case.dimension,
        "n_particles": model.n_global,
        "n_bonds": model.entries_global // 2,
        "dx": model.lattice.dx,
        "horizon": model.horizon,
        "kernel": case.material.kernel,
        "partial_volume": case.material.partial_volume,
        "c0": model.c0,
        "critical_stretch": model.s0,
        "toughness_factor": calibrated_factor(case),
        "solver": case.solver.type,
        "dt": state.dt,
        "status": status,
        "wall_time_s": wall,
        "steps": state.step,
        "time": state.time,
        "load_factor": state.load_factor,
        "peak_rss_mb": rss,
        "probes": probes,
        "max_abs_displacement": {
            f"u{COMPONENTS[a]}": model.comm.max(float(np.abs(state.u[:own, a]).max()))
            for a in range(model.dim)
        },
        "broken_bonds": count_broken(model, state),
        "max_damage": model.comm.max(float(dmg.max()) if dmg.size else 0.0),
        "residual": state.extra.get("residual"),
        "critical_load": state.extra.get("critical_load"),
        "compare": compare_rows(model, state, probes),
    }
    for key in ("increments", "solver_info", "post_failure", "stop_reason"):
        if key in state.extra:
            s[key] = state.extra[key]
    if model.part is not None:
        halo = model.part.halo
        s["parallel"] = {
            "ranks": model.comm.size,
            "owned_particles": model.comm.concat([own]),
            "ghost_particles": model.comm.concat([halo.ghost_rows]),
            "messages_per_exchange": model.comm.concat([halo.messages]),
        }
    if error is not None:
        s["error"] = str(error)
    return s


def write_outputs(
    run: RunDir,
    model: Model,
    state: State,
    summary: dict,
    recorder: Recorder,
    points: np.ndarray | None,
    u: np.ndarray | None,
    dmg: np.ndarray | None,
    curve: dict,
) -> None:
    """history.csv, series.pvd, summary.json and, where ``points`` is given, the plots of the
    whole body (``points``, ``u``, ``dmg``: shapes (n, d), (n, d), (n,)); ``curve`` is
    :func:`curve_inputs`. Each file is named in ``run``'s manifest before it is written."""
    if recorder.rows:
        writers.write_history(run.path("history.csv"), recorder.rows)
    if recorder.frames:
        writers.write_pvd(run.path("series.pvd"), recorder.frames)
    if points is not None:
        title = model.case.name
        dmg_title = f"{title}: damage, step {state.step}"
        plots.plot_damage(run.path("damage.png"), points, dmg, dmg_title)
        plots.plot_displacement(run.path("displacement.png"), points, u, title)
        skipped = _plot_history(run, model, recorder.rows, curve)
        if skipped is not None:
            summary["load_curve"] = f"not plotted: {skipped}"
    writers.write_summary(run.path("summary.json"), summary)


def curve_inputs(model: Model) -> dict:
    """What :func:`perifrac.output.curves.load_displacement` needs of the conditions, summed
    over every rank (collective): the net and summed-magnitude scaled loads at lambda = 1,
    shape (d,), N, and per displacement-driven set its largest prescribed displacement at
    lambda = 1 per component, shape (d,), m."""
    c = model.conditions
    comm = model.comm
    drives = {}
    for name, dof in c.supports.items():
        u = np.where(dof, c.u_fix_load, 0.0)
        top = comm.max(u.max(axis=0) if u.size else np.zeros(model.dim))
        low = comm.min(u.min(axis=0) if u.size else np.zeros(model.dim))
        drives[name] = np.where(top >= -low, top, low)
    return {
        "load": total_load(model),
        "magnitudes": comm.sum(np.abs(c.b_load).sum(axis=0) * model.volume),
        "drives": drives,
    }


def _plot_history(run: RunDir, model: Model, rows: list[dict], inputs: dict) -> str | None:
    """``load_curve.png`` where the case names a load-displacement pair
    (:mod:`perifrac.output.curves`); returns the reason when it names none."""
    _, unit = load_reference(model)
    curve = curves.load_displacement(
        rows, inputs["load"], inputs["magnitudes"], list(model.probes), inputs["drives"], unit
    )
    if isinstance(curve, str):
        return curve
    plots.plot_load_curve(
        run.path("load_curve.png"),
        curve.load,
        curve.displacement,
        curve.displacement_label,
        curve.load_label,
    )
    return None
