"""The run driver: model + solver -> one run directory of outputs.

All input checks (case schema, model build, time step, increment bound) finish before the
run directory is created, so bad input writes nothing.
"""

from __future__ import annotations

import math
import resource
import shutil
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from perifrac import __version__
from perifrac.errors import CaseError, DivergenceError, Interrupted
from perifrac.kernels.fields import damage_field, strain_field, stress_field, von_mises
from perifrac.kernels.forces import strain_energy_density
from perifrac.loading import critical_load_search, load_reference, post_failure, step_loading
from perifrac.model import Model, build_model
from perifrac.output import checkpoint, plots, writers
from perifrac.parallel.comm import world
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

COMPONENTS = "xyz"

#: set by the CLI's SIGINT / SIGTERM handler: the next safe point checkpoints and stops
INTERRUPT = threading.Event()

#: what a run directory holds; --overwrite removes exactly these
RUN_OUTPUTS = ("summary.json", "history.csv", "series.pvd", "case.yaml", checkpoint.NAME, "vtk")


@dataclass
class RunResult:
    """What a run returns to Python callers: the summary dict, the model and final state."""

    summary: dict
    model: Model
    state: State
    out_dir: Path | None


class Recorder:
    """Collects history rows and VTK frames while a solver runs."""

    def __init__(self, model: Model, out_dir: Path | None, quiet: bool):
        self.model = model
        self.out_dir = out_dir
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
        if out_dir is not None and model.case.output.vtk:
            (out_dir / "vtk").mkdir(parents=True, exist_ok=True)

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
        arrays = {"u": state.u, "u_prev": state.u_prev, "bond_state": state.bond_state}
        arrays.update(self.arrays)
        meta = writers.jsonable(
            {
                "perifrac_version": __version__,
                "step": state.step,
                "dt": state.dt,
                "load_factor": state.load_factor,
                "broken_entries": state.broken_entries,
                "extra": state.extra,
                "loop": self.loop,
                "rows": self.rows,
                "frames": self.frames,
                "last_tick": self._last_tick,
                "ranks": self.model.comm.size,
            },
            finite_only=False,
        )
        comm = self.model.comm
        checkpoint.save(self.out_dir, arrays, meta, checkpoint.name(comm.rank, comm.size))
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
                    self.out_dir / name,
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
        strain_energy_density(
            m.lattice.points,
            state.u,
            m.bonds.indptr,
            m.bonds.indices,
            m.bonds.lengths,
            m.cv,
            m.vfac,
            m.current_rule,
            state.bond_state,
            w,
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

    def write_frame(self, state: State, dmg: np.ndarray) -> None:
        if self.out_dir is None or not self.model.case.output.vtk:
            return
        m = self.model
        stem = f"vtk/frame_{len(self.frames):05d}"
        data = self.fields(state, dmg)
        if m.part is None:
            name = f"{stem}.vtu"
            writers.write_vtu(self.out_dir / name, m.lattice.points, data)
        else:  # a piece per rank, tied together by a .pvtu from rank 0
            comm = m.comm
            name = f"{stem}.pvtu"
            pieces = [f"{Path(stem).name}_{r:04d}.vtu" for r in range(comm.size)]
            piece = self.out_dir / "vtk" / pieces[comm.rank]
            writers.write_vtu(piece, m.lattice.points[: m.n_owned], data)
            if comm.rank == 0:
                writers.write_pvtu(self.out_dir / name, pieces, data)
        self.frames.append((state.time, name))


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
    dt = resolve_dt(model, case.solver.dt, case.solver.safety)
    _check_duration(case, model, dt, force)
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
        if not np.any(model.conditions.b_load[:, 1]) and not np.any(
            model.conditions.b_const[:, 1]
        ):
            raise CaseError(
                f"compare[{k}].closed_form", cmp.closed_form, "needs a force in y on the beam"
            )
    return model, dt


#: the smallest time step accepted, as a fraction of the stable one: central differences
#: are second order, so at 1e-3 of the stable step the time error is already 1e-6 of the
#: stable step's; below 1e-6 a smaller step changes only the work (and dt**2 of Eq. 17 can
#: underflow to 0)
MIN_DT_FRACTION = 1e-6


def _check_duration(case: Case, model: Model, dt: float, force: bool) -> None:
    """The time step against :data:`MIN_DT_FRACTION` of the stable one, the damped step
    loading's increment count (Eq. 17), and the whole run's work, now that dt and the bond
    entries are known, against the bound of :mod:`perifrac.resources`."""
    spec = case.solver
    stable = model.stable_dt()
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
    relaxer.restore_arrays(recorder.resume_arrays)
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


def _claim_run_dir(out: Path, overwrite: bool, comm) -> None:
    """Refuse to write over an earlier run unless ``overwrite``; then clear its outputs.

    Every rank of a parallel run looks before rank 0 clears, so all refuse alike."""
    held = (
        [
            p
            for p in out.iterdir()
            if p.name in RUN_OUTPUTS or p.suffix == ".png" or checkpoint.is_checkpoint(p.name)
        ]
        if out.is_dir()
        else []
    )
    comm.barrier()
    if held and not overwrite:
        raise CaseError(
            "--out",
            str(out),
            "holds a run already; pass --overwrite to replace "
            "it, or `perifrac resume` to continue it",
        )
    if comm.rank == 0:
        for p in held:
            shutil.rmtree(p) if p.is_dir() else p.unlink()
    comm.barrier()


def run_case(
    case: Case,
    out_dir: Path | str | None = None,
    *,
    quiet: bool = True,
    prepared: tuple[Model, float] | None = None,
    overwrite: bool = False,
    resume: checkpoint.Checkpoint | None = None,
) -> RunResult:
    """Run a case and write its outputs to ``out_dir`` (none are written when it is None).

    Parameters
    ----------
    overwrite
        Replace the outputs of an earlier run in ``out_dir`` (refused otherwise).
    resume
        Continue from this checkpoint of a run in ``out_dir`` (see :func:`resume_run`).

    Raises
    ------
    CaseError
        On bad input, before anything is written.
    DivergenceError
        After writing the last good state, when the run blows up.
    Interrupted
        After writing a checkpoint and the outputs so far, on SIGINT / SIGTERM.
    """
    t0 = time.perf_counter()
    model, dt = prepared or prepare(case, out_dir)
    out = Path(out_dir) if out_dir is not None else None
    comm = model.comm
    if out is not None:
        if resume is None:
            _claim_run_dir(out, overwrite, comm)
        out.mkdir(parents=True, exist_ok=True)
        if resume is None and comm.rank == 0:
            text = yaml.safe_dump(case.model_dump(exclude_defaults=True), sort_keys=False)
            writers.write_atomic(out / "case.yaml", text)
    recorder = Recorder(model, out, quiet)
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
        load = total_load(model)
        if comm.rank == 0:
            write_outputs(out, model, state, summary, recorder, pts, u, dmg_all, load)
        comm.barrier()
    if error is not None:
        raise error
    return RunResult(summary, model, state, out)


def resume_run(run_dir: Path | str, *, quiet: bool = True) -> RunResult:
    """Continue an interrupted run from its ``case.yaml`` and ``checkpoint.npz``."""
    from perifrac.case import load_case

    run_dir = Path(run_dir)
    comm = world()
    mine = checkpoint.name(comm.rank, comm.size)
    for name in ("case.yaml", mine):
        if not (run_dir / name).is_file():
            found = sorted(p.name for p in run_dir.glob("checkpoint*.npz"))
            hint = (
                f" (found {', '.join(found)}: resume on the ranks that wrote it)" if found else ""
            )
            raise CaseError("RUN_DIR", str(run_dir), f"must hold {name} from an earlier run{hint}")
    case = load_case(run_dir / "case.yaml")
    ck = checkpoint.load(run_dir, mine)
    return run_case(case, run_dir, quiet=quiet, prepared=prepare(case), resume=ck)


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
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB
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
    out: Path,
    model: Model,
    state: State,
    summary: dict,
    recorder: Recorder,
    points: np.ndarray | None,
    u: np.ndarray | None,
    dmg: np.ndarray | None,
    load: np.ndarray,
) -> None:
    """history.csv, series.pvd, summary.json and, where ``points`` is given, the plots of the
    whole body (``points``, ``u``, ``dmg``: shapes (n, d), (n, d), (n,)); ``load`` is
    :func:`total_load`."""
    writers.write_history(out / "history.csv", recorder.rows)
    if recorder.frames:
        writers.write_pvd(out / "series.pvd", recorder.frames)
    if points is not None:
        title = model.case.name
        plots.plot_damage(out / "damage.png", points, dmg, f"{title}: damage, step {state.step}")
        plots.plot_displacement(out / "displacement.png", points, u, title)
        _plot_history(out, model, recorder.rows, load)
    writers.write_summary(out / "summary.json", summary)


def _plot_history(out: Path, model: Model, rows: list[dict], load: np.ndarray) -> None:
    """Load-probe curve, where the case has a load history and a probe: the load magnitude
    against the first probe's displacement along the load (both positive when they agree)."""
    if len(rows) < 2 or not model.probes:
        return
    lam = np.array([r["load_factor"] for r in rows])
    if np.ptp(lam) == 0.0:
        return
    if np.any(load):
        axis = int(np.argmax(np.abs(load)))
        sign = float(np.sign(load[axis]))
    else:
        axis, sign = model.dim - 1, 1.0
    probe = next(iter(model.probes))
    comp = f"u{COMPONENTS[axis]}"
    x = sign * np.array([r[f"{probe}_{comp}"] for r in rows])
    y = np.array([r["load"] for r in rows])
    ref, unit = load_reference(model)
    plots.plot_load_curve(
        out / "load_curve.png",
        y,
        x,
        f"{probe} {'-' if sign < 0 else ''}{comp} (m)",
        f"load ({unit})",
    )
