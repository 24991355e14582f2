"""Preparing a run: every input check (case, resources, model build, time step, the solver's
own checks) before anything is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perifrac.build import build_model
from perifrac.build.inputs import finite_positive, refuse_derived
from perifrac.case import as_case
from perifrac.contact import check_contact
from perifrac.errors import CaseError
from perifrac.gauges import gauge_column
from perifrac.model import Model
from perifrac.output.curves import signed
from perifrac.parallel.comm import world
from perifrac.resources import check_resources, check_work, work_parts
from perifrac.run.checkpointer import INTERRUPT
from perifrac.run.history import column_names
from perifrac.run.summary import read_reference
from perifrac.schema import Case
from perifrac.solvers.forcing import resolve_dt
from perifrac.solvers.registry import solver_class


def prepare(
    case: Case, out_dir: Path | str | None = None, *, force: bool = False, grow: bool = True
) -> tuple[Model, float]:
    """Build and validate everything a run needs; raises CaseError on bad input. ``grow``:
    as :func:`perifrac.build.assembly.build_model`'s.

    Memory, disk and work are estimated from the case first (:mod:`perifrac.resources`), so a
    case that would not fit is refused before anything is allocated. ``case`` is taken as
    :func:`perifrac.case.as_case` takes it.

    :data:`perifrac.run.INTERRUPT` is cleared first: a flag that an earlier run of this
    process left is no signal to this one (the CLI installs its handlers after this).
    """
    INTERRUPT.clear()
    case = as_case(case)
    check_resources(case, None if out_dir is None else Path(out_dir), force=force)
    comm = world()
    kind = solver_class(case.solver)
    kind.check_ranks(case.solver, comm.size)
    # an input out of scale overflows in numpy here: no RuntimeWarning blocks, as the
    # stable step below sums every bond's stiffness (a NaN or inf one makes it non-finite)
    # and the loads are checked where they are built (perifrac.conditions)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        if comm.size > 1:
            from perifrac.parallel.partition import build_local_model

            model = build_local_model(case, comm)
        else:
            model = build_model(case, grow)
        stable = model.stable_dt()  # a reduction over every bond (and rank): once
    if not finite_positive(stable):  # an input out of scale, not solver.safety's doing
        raise refuse_derived(case, f"a stable time step of {stable:g} s")
    dt = resolve_dt(model, case.solver.dt, case.solver.safety, stable)
    _check_duration(case, model, dt, stable, force)
    check_contact(model, kind.takes_contact, case.solver.type, kind.takes_platens)
    kind.check(model, dt)
    _check_load_curve(model)
    _check_frames_and_zoom(model)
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
    increments = solver_class(spec).increments(model, dt)
    parts = work_parts(case, float(model.entries_global), dt=dt, increments=increments)
    check_work(parts, force=force)


def _check_load_curve(model: Model) -> None:
    """``output.load_curve`` and ``output.peak_force`` must name history columns (or scalar
    gauges) of this model, and ``output.reference_curve`` a readable CSV of two columns."""
    reference = model.settings.output.reference_curve
    if reference is not None:
        read_reference(reference.file)
    pair = model.settings.output.load_curve
    named = {} if pair is None else {f"output.load_curve.{a}": getattr(pair, a) for a in "xy"}
    if model.settings.output.peak_force is not None:
        named["output.peak_force"] = model.settings.output.peak_force
    if not named:
        return
    known = column_names(model)
    for key, name in named.items():
        if gauge_column(signed(name)[1], model.settings.gauges) not in known:
            raise CaseError(
                key,
                name,
                f"must name a history column, or one with a leading - (negated): {known}",
            )


def _check_frames_and_zoom(model: Model) -> None:
    """``output.frames`` needs VTK frames, and ``each_load`` loads that a run holds (not an
    explicit run's time steps); each ``output.zoom`` window must overlap the body's box."""
    out = model.settings.output
    if out.frames is not None and not out.vtk:
        raise CaseError("output.frames", out.frames.model_dump(exclude_defaults=True),
                        "asks for VTK frames, but output.vtk is false")  # fmt: skip
    if (
        out.frames is not None
        and out.frames.each_load
        and solver_class(model.settings.solver).pseudo_period is None  # physical time
    ):
        raise CaseError(
            "output.frames.each_load",
            True,
            "an explicit run holds no loads (its frames are output.vtk_frames over its "
            "duration); use broken_bonds: N, or a quasi-static solver",
        )
    if not out.zoom:
        return
    own = model.lattice.points[: model.n_owned, :2]
    big = np.full(2, np.inf)
    lower = model.comm.min(own.min(axis=0) if own.size else big)
    upper = model.comm.max(own.max(axis=0) if own.size else -big)
    for k, window in enumerate(out.zoom or []):
        (x0, y0), (x1, y1) = window
        if x1 < lower[0] or x0 > upper[0] or y1 < lower[1] or y0 > upper[1]:
            raise CaseError(
                f"output.zoom[{k}]",
                window,
                f"must overlap the body, x {lower[0]:g} to {upper[0]:g} m, "
                f"y {lower[1]:g} to {upper[1]:g} m",
            )
