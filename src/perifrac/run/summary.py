"""What a run leaves behind: ``summary.json``, the closed-form comparisons, and the files
written at its end (history, series, plots)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from perifrac.build.registry import calibrated_factor
from perifrac.contact import impactor_units
from perifrac.errors import CaseError
from perifrac.gauges import gauge_column, gauge_units
from perifrac.geometry.lattice import integrate
from perifrac.loading import load_reference, platen_drive
from perifrac.material import softening
from perifrac.model import Model
from perifrac.output import crack_path, curves, overlay, plots, style, writers
from perifrac.output.rundir import RunDir
from perifrac.process import peak_rss_mb
from perifrac.reference.closed_forms import timoshenko_tip_deflection
from perifrac.run.observables import COMPONENTS, total_load
from perifrac.run.recorder import Recorder
from perifrac.schema import Case
from perifrac.solvers.forcing import count_broken
from perifrac.solvers.load_path import load_path
from perifrac.solvers.registry import solver_class
from perifrac.solvers.state import State
from perifrac.version import __version__


def compare_rows(case: Case, model: Model, state: State, probes: dict) -> list[dict]:
    """Probe readings beside the closed forms ``case`` asks for, at the final load."""
    rows = []
    for cmp in case.compare:
        # timoshenko_cantilever: beam along x, clamped at the left, loaded in y at the tip
        applied = model.conditions.applied_force(state.load_factor, model.weights)
        force = float(model.comm.sum(applied)[1])
        ref = timoshenko_tip_deflection(
            force,
            case.geometry.size[0],
            case.geometry.size[1],
            case.material.youngs_modulus,
            model.material.poisson,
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


def column_kinds(model: Model) -> dict[str, str]:
    """The unit of each gauge and impactor history column of the model."""
    kinds = gauge_units(model.settings.gauges, model.dim)
    kinds.update(impactor_units(model.settings.impactors, model.dim))
    return kinds


def peak_force(
    rows: list[dict], ref: float, unit: str, name: str | None = None, column_unit: str = "N"
) -> dict | None:
    """The largest force over the history's rows, and the row it was reached at: its load
    (the prescribed displacement, in the load's ``unit``), load factor and step; None
    without one. The force is the column ``name`` (``output.peak_force``, its gauge's column,
    a leading - negating it), else the drive's (``drive_force``, N: positive where the body
    resists the drive, :func:`perifrac.loading.drive_force`)."""
    sign, column = curves.signed(name) if name is not None else (1.0, "drive_force")
    values = [sign * r.get(column, math.nan) for r in rows]
    if not values or not np.any(np.isfinite(values)):
        return None
    k = int(np.nanargmax(values))
    row = rows[k]
    out = {
        "value": float(values[k]),
        "unit": column_unit,
        "load": float(row["load"]),
        "load_unit": unit,
        "load_factor": float(row["load_factor"]),
        "step": int(row["step"]),
    }
    if name is not None:
        out["column"] = name
    return out


def summarize(
    case: Case,
    model: Model,
    state: State,
    dmg: np.ndarray,
    status: str,
    wall: float,
    recorder: Recorder,
    error: Exception | None,
) -> dict:
    """What ``summary.json`` holds: the run of ``case`` on ``model`` that ended in ``state``
    (collective)."""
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
        "partial_volume": case.material.partial_volume,
        **model.material.summary(),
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
        "compare": compare_rows(case, model, state, probes),
    }
    named = model.settings.output.peak_force
    column_unit = "N"
    if named is not None:  # the column a gauge's name stands for, and its unit
        sign, bare = curves.signed(named)
        bare = gauge_column(bare, model.settings.gauges)
        named = ("-" if sign < 0 else "") + bare
        column_unit = curves.column_unit(bare, load_reference(model)[1], column_kinds(model))
    peak = peak_force(recorder.rows, *load_reference(model), named, column_unit)
    if peak is not None:
        s["peak_force"] = peak
    if model.growth:  # perifrac.build.growth: what growing each grown tip did
        s["grown_tips"] = [g.summary() for g in model.growth]
    for key in ("increments", "solver_info", "post_failure", "stop_reason"):
        if key in state.extra:
            s[key] = state.extra[key]
    if model.distributed:
        halo = model.partition.halo
        s["parallel"] = {
            "ranks": model.comm.size,
            "owned_particles": model.comm.concat([own]),
            "ghost_particles": model.comm.concat([halo.ghost_rows]),
            "messages_per_exchange": model.comm.concat([halo.messages]),
            "peak_rss_mb": model.comm.concat([rss]),  # each rank's (rank 0's above)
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
    roles: np.ndarray | None,
    curve: dict,
) -> None:
    """history.csv, series.pvd, summary.json and, where ``points`` is given, the plots of the
    whole body (``points``, ``u``, ``dmg``, ``roles``: shapes (n, d), (n, d), (n,), (n,), the
    last :func:`perifrac.output.overlay.roles`); ``curve`` is :func:`curve_inputs`. Each file
    is named in ``run``'s manifest before it is written."""
    if recorder.rows:
        writers.write_history(run.path("history.csv"), recorder.rows)
    if recorder.frames:
        writers.write_pvd(run.path("series.pvd"), recorder.frames)
    if points is not None and model.settings.output.crack_path:
        write_crack_path(run, model, points, dmg, summary)
    if points is not None and model.settings.output.plots:
        scene = overlay.model_scene(model, roles)
        when = moment(model, state)
        plots.plot_damage(run.path("damage.png"), points, dmg, scene, when)
        for k, window in enumerate(model.settings.output.zoom or [], start=1):
            plots.plot_damage(run.path(f"damage_zoom{k}.png"), points, dmg, scene, when, window)
        plots.plot_displacement(
            run.path("displacement.png"),
            points,
            u,
            scene,
            when,
            model.settings.output.deformation_scale,
        )
        _plot_cohesive(run, model, summary)
        skipped = _plot_history(run, model, recorder.rows, curve, state.dt)
        if skipped is not None:
            summary["load_curve"] = f"not plotted: {skipped}"
            recorder.note(f"load_curve.png not plotted: {skipped}")
    writers.write_summary(run.path("summary.json"), summary)


def crack_starts(model: Model) -> np.ndarray | None:
    """Where cracks start, for the crack paths: the end points of the case's pre-cracks (a
    3D pre-crack's four corners), shape (k, d), m; None without a pre-crack."""
    geometry = model.settings.geometry
    ends = []
    for c in [] if geometry is None else geometry.cracks:
        p = np.asarray(c.points, dtype=float)
        ends += list(p) if p.shape[0] == 2 else [*p, p[1] + p[2] - p[0]]
    return np.array(ends) if ends else None


def write_crack_path(run: RunDir, model: Model, points: np.ndarray, dmg: np.ndarray,
                     summary: dict) -> None:  # fmt: skip
    """``crack_path.csv`` and ``crack_path.vtu`` of the whole body's damage (``points`` (n, d)
    m, ``dmg`` (n,)), at :data:`perifrac.output.crack_path.CRACK_DAMAGE`, each crack from the
    pre-crack end nearest it (:func:`perifrac.output.crack_path.extract`); what they hold goes
    to ``summary['crack_path']``."""
    cracks = crack_path.extract(
        points, dmg, model.lattice.dx, model.horizon, starts=crack_starts(model)
    )
    files = crack_path.write_files(run, cracks, model.dim)
    summary["crack_path"] = crack_path.summary(cracks, crack_path.CRACK_DAMAGE, files)


#: openings of the cohesive curve, in units of the opening that breaks the flattest bond,
#: s_c m^2 dx (a bond one row across stretches by about w dx / |xi|^2), and how many
COHESIVE_END = 1.1
COHESIVE_POINTS = 400


def _plot_cohesive(run: RunDir, model: Model, summary: dict) -> None:
    """``traction_separation.png`` of a softening law on a pairwise material (bond-based):
    its cohesive curve across a lattice plane; its area goes to summary.json."""
    material, damage = model.material, model.material.damage
    if not getattr(damage, "softening", False) or not hasattr(material, "pair_forces"):
        return
    m = model.horizon / model.lattice.dx
    fam = softening.family(material, model.dim, m)
    w = np.linspace(0.0, COHESIVE_END * damage.critical_stretch * m * m * material.dx,
                    COHESIVE_POINTS)  # fmt: skip
    t = softening.traction_separation(material, fam, damage, m, w)
    summary["cohesive_energy"] = float(np.trapezoid(t, w))
    summary["cohesive_strength"] = float(t.max())
    plots.plot_traction_separation(
        run.path("traction_separation.png"), w, t,
        f"{overlay.model_scene(model).label()}: {damage.law} bonds, traction-separation",
    )  # fmt: skip


def moment(model: Model, state: State) -> str:
    """When a plot shows the body, for its title: the time of an explicit run, and the load
    (``load_reference`` times the load factor, in its unit). A quasi-static run's time is a
    pseudo-time of its relaxation, not shown."""
    reference, unit = load_reference(model)
    load = state.load_factor * reference
    # a solver that counts steps runs in physical time (explicit dynamics); the quasi-static
    # ones count loads, and their time is a pseudo-time of the relaxation
    dynamic = solver_class(model.settings.solver).progress_unit == "step"
    parts = [f"t = {style.si(state.time, 's')}"] if dynamic else []
    if unit == "1":
        parts.append(f"load factor {style.number(state.load_factor)}")
    else:
        parts.append(f"load {style.si(load, unit)}")
    return ", ".join(parts)


def curve_inputs(model: Model) -> dict:
    """What :func:`perifrac.output.curves.load_displacement` needs of the conditions, summed
    over every rank (collective): the net and summed-magnitude scaled loads at lambda = 1,
    shape (d,), N, and per driven set its largest prescribed displacement (m) and velocity
    (m/s) at lambda = 1 per component, shape (d,) each."""
    c = model.conditions

    def largest(values: np.ndarray) -> dict[str, np.ndarray]:
        out = {}
        for name, dof in c.supports.items():
            u = np.where(dof, values, 0.0)
            top = model.comm.max(u.max(axis=0) if u.size else np.zeros(model.dim))
            low = model.comm.min(u.min(axis=0) if u.size else np.zeros(model.dim))
            out[name] = np.where(top >= -low, top, low)
        return out

    platen = platen_drive(model)
    return {
        "load": total_load(model),
        "magnitudes": model.comm.sum(integrate(np.abs(c.b_load), model.weights)),
        "drives": largest(c.u_fix_load),
        "rates": largest(c.u_fix_rate),
        "platen": None if platen is None else model.settings.impactors[platen].name,
    }


def _plot_history(
    run: RunDir, model: Model, rows: list[dict], inputs: dict, dt: float
) -> str | None:
    """``load_curve.png`` of the pair ``output.load_curve`` names, or where it names none of
    the load-displacement pair the case names (:mod:`perifrac.output.curves`); returns the
    reason when there is none. ``dt`` is the run's time step, s."""
    _, unit = load_reference(model)
    pair = model.settings.output.load_curve
    if pair is not None:
        kinds = column_kinds(model)
        (sx, nx), (sy, ny) = curves.signed(pair.x), curves.signed(pair.y)
        x, y = (gauge_column(name, model.settings.gauges) for name in (nx, ny))
        labels = tuple(
            ("-" if sign < 0 else "") + curves.column_label(col, unit, kinds)
            for sign, col in ((sx, x), (sy, y))
        )
        curve = curves.chosen(rows, x, y, labels, (sx, sy))
        title = f"{curves.readable(pair.y)} against {curves.readable(pair.x)}"
    else:
        integrals = None
        if any(np.any(v) for v in inputs["rates"].values()):  # explicit: v Lambda(t)
            steps = np.array([r["step"] for r in rows], dtype=np.int64)
            integrals = load_path(model.settings.solver.load_factor).integrals(steps, dt)
        curve = curves.load_displacement(
            rows, inputs["load"], inputs["magnitudes"], list(model.probes), inputs["drives"],
            unit, inputs["rates"], integrals, inputs.get("platen"),
        )  # fmt: skip
        title = "load against displacement"
    if isinstance(curve, str):
        return curve
    scene = overlay.model_scene(model)
    plots.plot_load_curve(
        run.path("load_curve.png"),
        curve.load,
        curve.displacement,
        curve.displacement_label,
        curve.load_label,
        f"{scene.label()}: {title}",
        reference_curve(model.settings.output.reference_curve),
    )
    return None


def reference_curve(spec) -> tuple[np.ndarray, np.ndarray, str] | None:
    """The curve of ``output.reference_curve`` (x, y in SI units, its label), or None."""
    if spec is None:
        return None
    xy = read_reference(spec.file)
    return xy[:, 0] * spec.x_scale, xy[:, 1] * spec.y_scale, spec.label


def read_reference(path: str) -> np.ndarray:
    """The two columns of a reference CSV (``#`` comments and a header of names skipped),
    shape (k, 2); raises :class:`CaseError` on a file that is not one."""
    key = "output.reference_curve.file"
    try:
        lines = Path(path).read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(key, path, f"must be a readable CSV file ({exc})") from None
    rows = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if rows and not _numeric(rows[0]):
        rows = rows[1:]  # a header of column names
    try:
        xy = np.array([[float(v) for v in ln.split(",")[:2]] for ln in rows])
    except ValueError:
        xy = np.empty((0, 0))
    if xy.ndim != 2 or xy.shape[0] < 2 or xy.shape[1] != 2 or not np.isfinite(xy).all():
        raise CaseError(key, path, "must hold two finite numeric columns x, y in 2 rows or more")
    return xy


def _numeric(line: str) -> bool:
    try:
        [float(v) for v in line.split(",")[:2]]
    except ValueError:
        return False
    return True
