"""Checkpoint validation: a checkpoint is resumed only if it is this run's."""

from __future__ import annotations

import math
from pathlib import Path

from perifrac.damage.interface import history_shapes
from perifrac.errors import MISSING, CaseError
from perifrac.loading import PATH_STEP
from perifrac.model import Model
from perifrac.output import checkpoint
from perifrac.run.frames import FRAME
from perifrac.solvers.registry import solver_class
from perifrac.solvers.state import CentralState, kept_arrays
from perifrac.solvers.static import FACTOR_WEIGHTS
from perifrac.version import __version__

#: the loops a checkpoint may hold positions of (the solvers' ``recorder.loop`` keys)
LOOPS = ("explicit", "loading", "apply", "equilibrate", "search", "post_failure", "path")
#: the position of a gauge-controlled path (perifrac.loading.gauge_following), numbers each
PATH_KEYS = ("step", "peak", "halvings", "steps", "dlam", "dg")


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
            set(path) == set(PATH_KEYS)
            and all(_is_real(path[k]) and math.isfinite(path[k]) for k in PATH_KEYS),
            f"must give the path's {PATH_KEYS}, finite numbers",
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
    history = history_shapes(model.material.damage, model.n, model.bonds.n_entries)
    checkpoint.check_arrays(
        ck,
        floats=(model.n, model.dim),
        bond_state0=model.bonds.state0,
        required=required_arrays(model, dt, loop),
        shapes={
            "impactors": (len(model.settings.impactors), 2 * model.dim + 1),
            FACTOR_WEIGHTS: (model.bonds.n_entries,),
            **history,
            **{f"saved_{k}": v for k, v in history.items()},  # the search's last stable one
        },
    )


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
