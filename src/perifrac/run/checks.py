"""Checkpoint validation: a checkpoint is resumed only if it is this run's."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from perifrac.damage.interface import history_shapes
from perifrac.errors import MISSING, CaseError
from perifrac.loading import PATH_STEP
from perifrac.model import Model
from perifrac.output import checkpoint
from perifrac.output.rundir import NotRegularFile, open_regular
from perifrac.run.frames import FRAME
from perifrac.run.history import read_history
from perifrac.solvers.quasi_static import path_attempts, step_factors
from perifrac.solvers.registry import solver_class
from perifrac.solvers.state import CentralState, kept_arrays
from perifrac.solvers.static import CONDENSED_ORDER, FACTOR_WEIGHTS
from perifrac.version import __version__

#: the loops a checkpoint may hold positions of (the solvers' ``recorder.loop`` keys)
LOOPS = ("explicit", "loading", "apply", "equilibrate", "search", "post_failure", "path")
#: the position of a gauge-controlled path (perifrac.loading.gauge_following), numbers each
PATH_KEYS = ("step", "peak", "halvings", "steps", "dlam", "dg")
#: ... and what a path's position may add: the energy its last dissipating step took per m of
#: the gauge (its dissipation steps' scale; a checkpoint from before them has none)
PATH_OPTIONAL = ("rate",)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def step_bound(model: Model, dt: float) -> int:
    """The most steps (``state.step``) a run of the case can take (the solver's
    :meth:`~perifrac.solvers.interface.Solver.step_bound`). Larger steps in a checkpoint
    cannot come from this case."""
    return solver_class(model.settings.solver).step_bound(model, dt)


def check_checkpoint(ck: checkpoint.Checkpoint, model: Model, dt: float, case_file: Path) -> None:
    """Refuse a checkpoint that is not this run's: another case, another version or rank
    count, arrays of other shapes, dtypes or values, or values out of range.

    Raises
    ------
    CaseError
        Naming the first key of the checkpoint that does not fit.
    """
    meta = ck.meta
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
        meta.get("case_hash") == model.settings.case_hash,
        f"must be the hash of the case in {case_file}: {ck.path} is another case's",
    )
    # the files it reads before what depends on them (a reordered point file, another dt)
    _check_inputs(meta.get("inputs"), model, ck.path)
    need("ranks", meta.get("ranks") == comm.size, f"must be {comm.size}, the ranks resuming it")
    need("rank", meta.get("rank") == comm.rank, f"must be {comm.rank}, its file's rank")
    for key, want in (
        ("particles", model.n),
        ("entries", int(model.bonds.state0.size)),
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
    path = loop.get("path") if isinstance(loop, dict) else None
    if path is not None:
        need(
            "loop.path",
            set(PATH_KEYS) <= set(path) <= set(PATH_KEYS + PATH_OPTIONAL)
            and all(_is_real(path[k]) and math.isfinite(path[k]) for k in path),
            f"must give the path's {PATH_KEYS} (and may give {PATH_OPTIONAL}), finite numbers",
        )
    run_dir = Path(case_file).parent
    rows, written = read_history(run_dir, meta.get("history", MISSING))
    searching = isinstance(loop.get("search"), dict) and not loop["search"].get("done")
    _check_steps(rows, meta, searching)
    check_loops(loop, model, dt, step)
    _check_rows(rows, meta, model, loop, searching)
    frames = meta.get("frames")
    suffix = "pvtu" if model.distributed else "vtu"
    need(
        "frames",
        isinstance(frames, list)
        and all(
            isinstance(f, list)
            and len(f) == 2
            and _is_real(f[0])
            and math.isfinite(f[0])
            and f[1] == FRAME.format(k, suffix)
            for k, f in enumerate(frames)
        ),
        f"must list the frames written, [time, {FRAME.format(0, suffix)!r}] ...",
    )
    _check_frames(frames, model, run_dir, step * dt, searching)
    ck.history = (rows, written)
    history = history_shapes(model.material.damage, model.n, model.bonds.n_entries)
    checkpoint.check_arrays(
        ck,
        floats=(model.n, model.dim),
        bond_state0=model.bonds.state0,
        required=required_arrays(model, dt, loop),
        shapes={
            "impactors": (len(model.settings.impactors), 2 * model.dim + 1),
            FACTOR_WEIGHTS: (model.bonds.n_entries,),
            CONDENSED_ORDER: (model.n,),
            **history,
            **{f"saved_{k}": v for k, v in history.items()},  # the search's last stable one
        },
    )


def _refuse(key: str, value, allowed: str) -> CaseError:
    return CaseError(f"checkpoint.meta.{key}", value, allowed)


def _check_inputs(inputs: object, model: Model, ck_path: str) -> None:
    """The files the case reads against their hashes when the checkpoint was written
    (:func:`perifrac.output.checkpoint.input_hashes`): a changed one is refused, naming its
    key and file."""
    settings = model.settings
    files = checkpoint.input_files(settings.geometry, settings.output)
    if not (
        isinstance(inputs, dict)
        and set(inputs) == set(files)
        and all(isinstance(v, dict) and set(v) == {"file", "sha256"} for v in inputs.values())
    ):
        raise _refuse(
            "inputs",
            MISSING if inputs is None else inputs,
            f"must give the sha256 of each file the case reads: {sorted(files)}",
        )
    for key, path in files.items():
        then, now = inputs[key]["sha256"], checkpoint.file_hash(path)
        if then is None or then != now:
            raise CaseError(
                key,
                path,
                f"changed since {ck_path} was written (its sha256 then {str(then)[:12]}..., "
                f"now {str(now)[:12]}...): a run resumes only on the files it started from",
            )


#: the loop positions of each loop (the solvers' ``recorder.loop``), key -> "int" (an integer
#: >= 0) or "bool"; the equilibrate loop's are the solver's own
_FIELDS = {
    "explicit": {"step": "int"},
    "loading": {"m": "int"},
    "apply": {"k": "int", "broken": "int", "iterations": "int"},
    "post_failure": {"start_step": "int"},
}
_EQUILIBRATE = {
    "damped": {"start": "int", "broken": "int"},
    "adr": {"start": "int", "broken": "int", "first": "bool"},
    "static": {"broken": "int", "solves": "int", "rounds": "int"},
}
#: the search's position before its end ({"done": true} after it)
_SEARCH = ("units", "step", "first_damage", "first_at", "last_stable", "before", "saved")


def loops_of(spec) -> tuple[set[str], str]:
    """The loops a checkpoint of a run with solver ``spec`` may hold, and the one every
    checkpoint of it holds (the solver's or loading's outermost)."""
    if solver_class(spec).pseudo_period is None:  # steps in physical time: explicit
        return {"explicit"}, "explicit"
    if getattr(spec, "control", None) is not None:
        return {"path"}, "path"
    if spec.load_control is not None:
        post = {"post_failure"} if spec.post_failure is not None else set()
        return {"search", "apply", "equilibrate"} | post, "search"
    return {"loading", "apply", "equilibrate"}, "loading"


def check_loops(loop: dict, model: Model, dt: float, step: int) -> None:
    """Every loop position of a checkpoint against the case and the checkpoint's ``step``:
    only the loops of the case's solver and loading, each with its own keys, integers of
    their loop's range (an increment of the loading's, a step at most ``step`` and at most a
    load's steps before it ...), so that a resumed run takes up the loop where it stopped.

    Raises
    ------
    CaseError
        Naming the first position that does not fit, ``checkpoint.meta.loop.<loop>.<key>``.
    """
    spec = model.settings.solver
    kind = solver_class(spec)
    allowed, always = loops_of(spec)
    if set(loop) - allowed or always not in loop:
        raise _refuse(
            "loop",
            sorted(loop),
            f"must hold the {always!r} loop and no other than {sorted(allowed)} (the case's "
            "solver and loading)",
        )
    if "equilibrate" in loop and "apply" not in loop:
        raise _refuse("loop", sorted(loop), "holds 'equilibrate' only within 'apply'")
    bonds = model.entries_global // 2

    def check(name: str, pos: dict, fields: dict[str, str]) -> None:
        if set(pos) != set(fields):
            raise _refuse(f"loop.{name}", pos, f"must give {sorted(fields)}")
        for key, what in fields.items():
            v = pos[key]
            ok = isinstance(v, bool) if what == "bool" else _is_int(v) and v >= 0
            if not ok:
                kind_ = "true or false" if what == "bool" else "an integer >= 0"
                raise _refuse(f"loop.{name}.{key}", v, f"must be {kind_}")

    def within(key: str, v, lo, hi, why: str) -> None:
        if not lo <= v <= hi:
            raise _refuse(f"loop.{key}", v, f"must be from {lo} to {hi}{why}")

    for name in ("explicit", "loading", "apply", "post_failure"):
        if name in loop:
            check(name, loop[name], _FIELDS[name])
    if "explicit" in loop:
        within("explicit.step", loop["explicit"]["step"], 0, step, ": at most the step")
    if "loading" in loop:
        n = kind.increments(model, dt)
        within("loading.m", loop["loading"]["m"], 1, n, ", the increments of the loading")
    if "apply" in loop:
        pos = loop["apply"]
        within("apply.k", pos["k"], 1, _most_parts(model, dt), ", the parts of a load")
        within("apply.broken", pos["broken"], 0, bonds, ", the case's bonds")
        within("apply.iterations", pos["iterations"], 0, step, ": at most the step")
    fields = _EQUILIBRATE.get(spec.type)  # None: a solver of a plug-in, its own to check
    if "equilibrate" in loop and fields is not None:
        pos = loop["equilibrate"]
        check("equilibrate", pos, fields)
        within("equilibrate.broken", pos["broken"], 0, bonds, ", the case's bonds")
        if "start" in pos:  # a relaxation: the load's first step, at most a load's before
            per = kind.steps_per_part(spec)
            within("equilibrate.start", pos["start"], max(0, step - per), step,
                   f": a load takes at most {per} steps, up to the step {step}")  # fmt: skip
        else:  # the static solver: solves and breaking rounds
            within("equilibrate.solves", pos["solves"], 0, step, ": at most the step")
            rounds = spec.max_breaking_solves - 1
            within("equilibrate.rounds", pos["rounds"], 0, rounds, ", the breaking rounds")
    if "post_failure" in loop:
        most = math.ceil(spec.post_failure.duration / dt)
        within("post_failure.start_step", loop["post_failure"]["start_step"],
               max(0, step - most), step, f": the dynamics takes {most} steps, up to the "
               f"step {step}")  # fmt: skip
    if "search" in loop:
        _check_search(loop["search"], model, step)
    if "path" in loop:
        _check_path(loop["path"], spec.control)


def _most_parts(model: Model, dt: float) -> int:
    """The most parts one load of the case is split into (:func:`perifrac.loading._apply`):
    its widest increment over the smallest bound any solver splits it by."""
    spec = model.settings.solver
    kind = solver_class(spec)
    bound = kind.part_bound(model, dt)
    if not math.isfinite(bound):
        return 1
    lc = spec.load_control
    if lc is not None:
        widest = max(1, round(lc.coarse / lc.fine)) * lc.fine
    elif spec.load_factor is None:
        widest = 1.0 / kind.increments(model, dt)  # paper Eq. (16)
    else:
        factors = step_factors(spec, kind.increments(model, dt))
        widest = float(np.max(np.abs(np.diff(factors))))
    # the slack of one ulp-sized round-off in the division of loading._apply
    return math.floor(widest / bound * (1.0 + 1e-9)) + 1


def _check_search(pos: dict, model: Model, step: int) -> None:
    """The critical-load search's position (:func:`perifrac.loading.critical_load_search`)."""
    if pos == {"done": True}:
        return
    if set(pos) != set(_SEARCH):
        raise _refuse("loop.search", pos, f"must be {{'done': true}} or give {list(_SEARCH)}")
    lc = model.settings.solver.load_control
    coarse = max(1, round(lc.coarse / lc.fine))
    units, last = pos["units"], pos["last_stable"]
    most = math.ceil(lc.max / lc.fine)
    if not (_is_int(units) and 0 <= units <= most):
        raise _refuse("loop.search.units", units, f"must be an integer from 0 to {most}")
    if pos["step"] not in (1, coarse) or not _is_int(pos["step"]):
        raise _refuse("loop.search.step", pos["step"], f"must be 1 or {coarse} fine increments")
    if not (_is_real(last) and last == units * lc.fine):
        raise _refuse("loop.search.last_stable", last, f"must be units x fine, {units * lc.fine}")
    first = pos["first_damage"]
    if first is not None and not (_is_real(first) and 0.0 < first <= last):
        raise _refuse(
            "loop.search.first_damage", first, f"must be null or from 0 to last_stable {last}"
        )
    if (first is None) != (pos["first_at"] is None) or not (
        pos["first_at"] is None or isinstance(pos["first_at"], dict)
    ):
        raise _refuse("loop.search.first_at", pos["first_at"], "must be where first_damage is")
    before = pos["before"]
    bonds = model.entries_global // 2
    if before is not None and not (_is_int(before) and 0 <= before <= bonds):
        raise _refuse("loop.search.before", before, f"must be null or an integer to {bonds}")
    saved = pos["saved"]
    keys = {"step", "load_factor", "broken_entries", "extra"}
    if not (
        isinstance(saved, dict)
        and set(saved) == keys
        and _is_int(saved["step"])
        and 0 <= saved["step"] <= step
        and _is_real(saved["load_factor"])
        and math.isfinite(saved["load_factor"])
        and _is_int(saved["broken_entries"])
        and 0 <= saved["broken_entries"] <= model.entries_global
        and isinstance(saved["extra"], dict)
    ):
        raise _refuse(
            "loop.search.saved",
            saved,
            f"must be the last stable state's {sorted(keys)}, its step at most {step}",
        )


def _check_path(pos: dict, control) -> None:
    """A gauge-controlled path's position (:func:`perifrac.loading.gauge_following`); its
    keys are finite numbers (checked before)."""
    from perifrac.schema import GAUGE_HALVINGS

    most = path_attempts(control)
    top = control.increment * (1.0 + 1e-12)
    for key, ok, allowed in (
        ("steps", _is_int(pos["steps"]) and 0 <= pos["steps"] <= most,
         f"an integer from 0 to {most}, the gauge steps a path may try"),
        ("halvings", _is_int(pos["halvings"]) and 0 <= pos["halvings"] <= GAUGE_HALVINGS,
         f"an integer from 0 to {GAUGE_HALVINGS}"),
        ("step", 0.0 < pos["step"] <= top, f"above 0, at most control.increment {top:g}"),
        ("dg", 0.0 <= pos["dg"] <= top, f"from 0 to control.increment {top:g}"),
        ("peak", pos["peak"] >= 0.0, "at least 0"),
    ):  # fmt: skip
        if not ok:
            raise _refuse(f"loop.path.{key}", pos[key], f"must be {allowed}")


def _check_steps(rows: list[dict], meta: dict, searching: bool) -> None:
    """The steps the history rows read back from ``history.csv`` were sampled at: integers,
    at most the checkpoint's step where the step only grows (not while a critical-load
    search, which steps back, runs)."""
    step = meta["step"]
    steps = [r.get("step") for r in rows]
    if not all(_is_int(s) for s in steps):
        raise _refuse("history", meta["history"], "must stand for rows with integer steps")
    last = max(steps)
    if not searching and last > step:
        raise _refuse(
            "step",
            step,
            f"must be at least {last}, the step of the last history row in history.csv",
        )


def _check_rows(rows: list[dict], meta: dict, model: Model, loop: dict, searching: bool) -> None:
    """The history rows read back from ``history.csv`` against the checkpoint's loops: as
    many rows as the loading's increments or the path's steps so far have given, the
    explicit loop's last row at its stretch's start or end, and the last history tick one of
    the rows' steps, a past one."""
    step = meta["step"]
    steps = [r["step"] for r in rows]
    last = max(steps)
    if "explicit" in loop and steps[-1] not in (loop["explicit"]["step"], step):
        raise _refuse(
            "step",
            step,
            f"must be the step of the last history row ({steps[-1]}) or the stretch's end",
        )
    given = {"loading": ("m", 0), "path": ("steps", 1)}
    for name, (key, extra) in given.items():
        if name in loop and len(rows) < loop[name][key] + extra:
            raise _refuse(
                f"loop.{name}.{key}",
                loop[name][key],
                f"must be at most {len(rows) - extra}: history.csv holds the checkpoint's "
                f"{len(rows)} rows, one per {name} step and the initial state's",
            )
    tick = meta["last_tick"]
    if not model.settings.output.history_every and tick != 0:
        raise _refuse("last_tick", tick, "must be 0: the case asks for no output.history_every")
    if tick > last or (not searching and tick > step):
        raise _refuse(
            "last_tick", tick, f"must be at most the last history row's step {last} (a past one)"
        )


#: a frame of ``series.pvd`` as :func:`perifrac.output.writers.write_pvd` writes it
_PVD_FRAME = re.compile(r'<DataSet timestep="([^"]*)" group="" part="0" file="([^"]*)"/>')
#: the largest series.pvd read back, bytes (a line of about 80 per frame)
PVD_MAX_BYTES = 64 * 2**20


def _check_frames(frames: list, model: Model, run_dir: Path, now: float, searching: bool) -> None:
    """The frames a checkpoint lists against the files on disk: none without
    ``output.vtk``, else at least the initial state's, each one's file there, and the start
    of ``series.pvd`` (written at the checkpoint) whose frames before the checkpoint's time
    ``now`` it lists all (where time only grows: not while a critical-load search runs)."""
    if not model.settings.output.vtk:
        if frames:
            raise _refuse("frames", frames, "must be []: the case writes no VTK frames")
        return
    if not frames:
        raise _refuse("frames", frames, "must list at least the initial state's frame")
    for _, name in frames:
        if not (run_dir / name).is_file() or (run_dir / name).is_symlink():
            raise _refuse(
                "frames", name, f"must name frames on disk: {run_dir / name} is not a file"
            )
    pvd = run_dir / "series.pvd"
    listed = _PVD_FRAME.findall(_read_small(pvd, PVD_MAX_BYTES, len(frames)))
    mine = [(f"{t:.9g}", name) for t, name in frames]
    if listed[: len(mine)] != mine:
        raise _refuse(
            "frames", len(frames), f"must be the first frames of {pvd} ({len(listed)} there)"
        )
    if searching:
        return
    times = []
    for t, _ in listed:
        try:
            times.append(float(t))
        except ValueError:
            raise _refuse("frames", len(frames), f"{pvd} holds a time {t[:20]!r}") from None
    past = [t for t in times if t < float(f"{now:.9g}")]
    if len(past) > len(mine) or any(t > now * (1.0 + 1e-12) for t, _ in frames):
        raise _refuse(
            "frames",
            len(frames),
            f"must list the {len(past)} frames of {pvd} before the checkpoint's time "
            f"{now:.9g} s, and none after it",
        )


def _read_small(path: Path, most: int, value) -> str:
    """The first ``most`` bytes of the regular file ``path`` as text, never through a link;
    a refusal naming ``checkpoint.meta.frames`` (got ``value``) where it cannot be read."""
    try:
        f, _ = open_regular(path)
    except NotRegularFile:
        raise _refuse("frames", value, f"{path} is not a regular file") from None
    except OSError as exc:
        raise _refuse("frames", value, f"{path} cannot be read ({exc.strerror})") from None
    with f:
        return f.read(most).decode("utf-8", "replace")


def required_arrays(model: Model, dt: float, loop: dict) -> tuple[str, ...]:
    """The arrays a checkpoint at loop positions ``loop`` must hold: the kept arrays of the
    solver's state dataclass (:meth:`~perifrac.solvers.interface.Solver.init`), of the
    central-difference state once the post-failure dynamics runs, and while the critical-load
    search runs its last stable state's, prefixed ``saved_``."""
    state = solver_class(model.settings.solver).init(model, dt)
    keys = list(kept_arrays(state))
    if "post_failure" in loop:
        keys = list(kept_arrays(CentralState.at_rest(state)))
    search = loop.get("search")
    if search is not None and not search.get("done"):
        keys += list(kept_arrays(state, prefix="saved_"))
    path = loop.get("path")
    if path is not None and path.get("dg"):
        keys.append(PATH_STEP)  # the last step, the next one's predictor
    return tuple(keys)
