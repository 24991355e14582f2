"""Step-by-step loading (paper Eq. 16) and the critical-load search (paper section 4).

Both drive a quasi-static solver through its ``equilibrate(state, lam, recorder, cap)``.

Critical-load search (``solver.load_control``): load-factor increments ``coarse`` until the
first bond breaks, then ``fine`` ones. A coarse increment that breaks the first bond is taken
back and retried in fine increments from the last load that held. At each load the solver
relaxes or re-solves, bonds breaking as they will:

- **stable**: breaking stops and Eq. (19) holds again: the load held;
- **failed**: the breaking runs away. The rule: more than ``max_new_broken`` bonds break at
  one load (default: half the bonds that cross the body's mid-section normal to its longest
  side, i.e. a crack through half the section), or the solver cannot get back to Eq. (19)
  within its budget (steps or solves). Both are signs of an unstable crack; the first stops a
  runaway early, the second catches slow tearing.

The critical load is the first load that failed; ``last_stable`` the largest that held.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.contact import Contact, platen_rows
from perifrac.solvers.condensed import ACTIVE_MARGIN
from perifrac.solvers.forcing import (
    Outcome,
    check_finite,
    count_broken,
    dissipated_energy,
    evaluate_force,
    particle_damage,
    softening_count,
)
from perifrac.solvers.pace import Pace, paced_advance
from perifrac.solvers.state import CentralState, State, kept_arrays, kept_scalars, put_kept

if TYPE_CHECKING:
    from perifrac.model import Model

#: fraction of the mid-section's bonds that may break at one load before it counts as runaway
RUNAWAY_SECTION_FRACTION = 0.5


def load_reference(model: Model) -> tuple[float, str]:
    """The load that lambda = 1 stands for, and its unit: the conditions' (the largest
    traction in Pa, total force in N or prescribed displacement in m,
    :func:`perifrac.conditions.load_reference`), or where they scale nothing and a platen
    drives a quasi-static run (:func:`platen_drive`), its travel |v| T (m,
    T the solver's ``pseudo_period``); where ``load_control.reference`` and ``unit`` do not
    override it.
    """
    value, unit = model.conditions.reference
    if unit == "1" and model.settings.impactors:
        k = platen_drive(model)
        if k is not None:
            period = model.conditions.period
            speed = float(np.linalg.norm(model.settings.impactors[k].velocity))
            value, unit = speed * period, "m"
    lc = getattr(model.settings.solver, "load_control", None)
    if lc is not None and lc.reference is not None:
        value = lc.reference
    if lc is not None and lc.unit is not None:
        unit = lc.unit
    return value, unit


def section_bonds(model: Model) -> int:
    """Bonds crossing the mid-plane normal to the body's longest side (counted once)."""
    lat = model.lattice
    axis = int(np.argmax(lat.upper - lat.lower))
    mid = 0.5 * (lat.lower[axis] + lat.upper[axis])
    rows = model.bonds.rows()
    xa = lat.points[rows, axis]
    xb = lat.points[model.bonds.indices, axis]
    return model.comm.sum(int(np.count_nonzero((xa < mid) & (xb > mid))))


def _apply(
    relaxer, state: State, lam_from: float, lam_to: float, recorder, cap: int | None
) -> Outcome:
    """Go from lam_from to lam_to, in sub-increments where the solver bounds the increment."""
    bound = relaxer.increment_bound(state)  # on |dlambda|: unloading is bounded alike
    parts = 1 if not math.isfinite(bound) else math.floor(abs(lam_to - lam_from) / bound) + 1
    resume = recorder.take("apply")
    k0 = resume["k"] if resume else 1
    total = Outcome(True, resume["broken"], resume["iterations"]) if resume else Outcome(True)
    for k in range(k0, parts + 1):
        lam = lam_from + (lam_to - lam_from) * k / parts
        recorder.loop["apply"] = {"k": k, "broken": total.broken, "iterations": total.iterations}
        recorder.broken_base = count_broken(relaxer.model, state)  # for the progress status
        out = relaxer.equilibrate(
            state, lam, recorder, None if cap is None else cap - total.broken
        )
        recorder.loop.pop("equilibrate", None)
        total = Outcome(
            out.converged, total.broken + out.broken, total.iterations + out.iterations, out.reason
        )
        if not out.converged:
            break
    recorder.loop.pop("apply", None)
    return total


def step_loading(model: Model, state: State, recorder, relaxer, factors: list[float]) -> str:
    """lambda through ``factors`` (lambda_0 = 0, then one per increment: paper Eq. 16's
    equal increments, or a table's, :func:`perifrac.solvers.quasi_static.step_factors`),
    each load relaxed to Eq. (19)."""
    increments = len(factors) - 1
    resume = recorder.take("loading")
    if resume is None:
        recorder.sample(state, frame=True)
    m0 = resume["m"] if resume else 1
    recorder.start(increments, load_reference(model))
    recorder.progress(m0 - 1)
    stride = max(1, increments // model.settings.output.vtk_frames)
    for m in range(m0, increments + 1):
        recorder.loop["loading"] = {"m": m}
        out = _apply(relaxer, state, factors[m - 1], factors[m], recorder, None)
        recorder.sample(state, frame=m % stride == 0 or m == increments, load=True)
        recorder.progress(m)
        if not out.converged:
            state.extra["stop_reason"] = out.reason
            return "not_converged"
        recorder.loop["loading"] = {"m": m + 1}
        if m < increments:  # none after the last: a signal then leaves the run completed
            recorder.safe_point(state)
    return "completed"


#: the prefix of the search's last stable state's arrays in a checkpoint
SAVED = "saved_"


def _saved_state(state: State, recorder, meta: dict) -> State:
    """The search's last stable state, rebuilt from a checkpoint."""
    saved = state.copy()
    put_kept(saved, recorder.resume_arrays, meta, prefix=SAVED)
    return saved


def _keep(saved: State, recorder) -> dict:
    """Register the last stable state with the checkpoints; returns its scalar part."""
    recorder.arrays.update(kept_arrays(saved, prefix=SAVED))
    return kept_scalars(saved)


def _damaged_region(model: Model, state: State) -> dict:
    """Where the damage is: centroid and bounding box (m) of the particles with a broken bond."""
    comm = model.comm
    dmg = particle_damage(model, state)[: model.n_owned]
    pts = model.lattice.points[: model.n_owned][dmg > 0]
    count = comm.sum(int(pts.shape[0]))
    d = model.dim
    big = np.full(d, np.inf)
    return {
        "particles": count,
        "centroid": (comm.sum(pts.sum(axis=0)) / count).tolist(),
        "lower": comm.min(pts.min(axis=0) if pts.size else big).tolist(),
        "upper": comm.max(pts.max(axis=0) if pts.size else -big).tolist(),
    }


def critical_load_search(model: Model, state: State, recorder, relaxer) -> str:
    """The paper's load-probing procedure; fills ``state.extra['critical_load']``."""
    lc = model.settings.solver.load_control
    ref, unit = load_reference(model)
    cap = lc.max_new_broken or max(1, int(RUNAWAY_SECTION_FRACTION * section_bonds(model)))
    resume = recorder.take("search")
    if resume is not None and resume.get("done"):
        recorder.loop["search"] = resume
        return "completed"  # resumed after the search, in the post-failure dynamics
    # load factors on an integer grid of fine increments, so no round-off accumulates
    coarse_units = max(1, round(lc.coarse / lc.fine))
    if resume is None:
        units, step, first_damage, last_stable, before = 0, coarse_units, None, 0.0, None
        first_at = None
        saved = state.copy()
        recorder.sample(state, frame=True)
    else:
        units, step = resume["units"], resume["step"]
        first_damage, last_stable, before = (
            resume["first_damage"],
            resume["last_stable"],
            resume["before"],
        )
        first_at = resume.get("first_at")
        saved = _saved_state(state, recorder, resume["saved"])
    saved_meta = _keep(saved, recorder)
    failed = None
    reason = ""
    recorder.start(math.ceil(lc.max / lc.fine), (ref, unit), bounded=True)
    recorder.progress(units)
    while (units + step) * lc.fine <= lc.max * (1.0 + 1e-12):
        lam_from = units * lc.fine
        lam_to = (units + step) * lc.fine
        if before is None:
            before = count_broken(model, state)
        recorder.loop["search"] = {
            "units": units,
            "step": step,
            "first_damage": first_damage,
            "first_at": first_at,
            "last_stable": last_stable,
            "before": before,
            "saved": saved_meta,
        }
        # a coarse increment before any damage is taken back at its first broken bond (see
        # below), so it stops there instead of growing the damage it will discard
        probing = first_damage is None and step > 1
        t_load = time.perf_counter()
        out = _apply(relaxer, state, lam_from, lam_to, recorder, 0 if probing else cap)
        broken = count_broken(model, state)
        new = broken - before
        before = None
        if new > 0 and first_damage is None and step > 1:
            verdict = f"first bonds broke: back to {lam_from * ref:.6g} {unit}, fine steps"
        else:
            verdict = "held" if out.converged else f"failed ({out.reason})"
        recorder.note(
            f"  load {lam_to * ref:.6g} {unit}: {verdict}, {broken} broken bonds (+{new}), "
            f"{time.perf_counter() - t_load:.1f} s"
        )
        if new > 0 and first_damage is None and step > 1:
            state.restore(saved)  # the first damage is found at the fine resolution
            step = 1
            continue
        if new > 0 and first_damage is None:
            first_damage = lam_to
            first_at = _damaged_region(model, state)
        if out.converged:
            units += step
            last_stable = lam_to
            saved = state.copy()
            saved_meta = _keep(saved, recorder)
            if first_damage is not None:
                step = 1
            recorder.sample(state, load=True)  # a frame where output.frames asks
            recorder.progress(units)
            recorder.loop["search"] = {
                "units": units,
                "step": step,
                "first_damage": first_damage,
                "first_at": first_at,
                "last_stable": last_stable,
                "before": None,
                "saved": saved_meta,
            }
            if (units + step) * lc.fine <= lc.max * (1.0 + 1e-12):  # not after the last
                recorder.safe_point(state)
            continue
        failed = lam_to
        reason = out.reason
        recorder.sample(state, frame=True)
        break

    def loads(lam):  # a load factor k * fine shown without the round-off of the product
        return None if lam is None else float(f"{lam * ref:.12g}")

    state.extra["critical_load"] = {
        "value": loads(failed),
        "last_stable": loads(last_stable),
        "first_damage": loads(first_damage),
        "first_damage_region": first_at,
        "unit": unit,
        "failure_rule": reason or None,
        "max_new_broken": cap,
    }
    state.extra["failed_load_factor"] = failed
    recorder.loop["search"] = {"done": True}
    for key in kept_arrays(saved, prefix=SAVED):
        recorder.arrays.pop(key, None)
    return "completed"


#: a path step that converged in at most this many corrections lets the next gauge step grow
#: back (doubled, up to ``control.increment``)
EASY_STEP = 4
#: the last halvings of a gauge step, whose solves are the patient secant iteration (the
#: others: Newton, giving up after PATH_ITERATIONS; perifrac.solvers.static): a step that
#: halvings do not untangle still converges (the L-panel just past its peak)
PATIENT_HALVINGS = 3


def drive_top(model: Model) -> float:
    """The largest prescribed displacement that lambda scales, |u_drive|max over the whole
    body, m; 0 where no displacement drives the body (collective)."""
    c = model.conditions
    drive = np.where(c.fixed.astype(bool), c.u_fix_load, 0.0)[: model.n_owned]
    return model.comm.max(float(np.abs(drive).max()) if drive.size else 0.0)


def platen_drive(model: Model) -> int | None:
    """The index of the impactor that drives a quasi-static run, where it is the only
    drive: no displacement or load scaled by lambda, and exactly one impactor of nonzero
    velocity (a platen; the others, if any, stand still); None otherwise. Its force along
    its motion is then the run's ``drive_force`` (:func:`platen_drive_force`; collective)."""
    specs = model.settings.impactors
    if not specs or model.conditions.period is None:  # explicit: impactors move in time
        return None
    moving = [k for k, s in enumerate(specs) if np.any(np.asarray(s.velocity, float))]
    loaded = model.comm.max(float(np.abs(model.conditions.b_load).max(initial=0.0)))
    if len(moving) != 1 or drive_top(model) > 0.0 or loaded > 0.0:
        return None
    return moving[0]


#: the travel of a platen-driven path's seating load, in dx: a gauge path needs the gauge to
#: move with the load factor, and a platen that only touches the body has no contact
#: stiffness (K p^2 at p = 0), so the path starts where the platen has moved 1e-3 dx, a
#: penetration of micrometres at most (a laboratory's seating load)
SEAT_TRAVEL = 1e-3


#: the halvings after which a failing gauge step is tried on the crack's opening instead
#: (:func:`_local_step`), and that step's growth of the opening, relative: at dx = 2.5 mm the
#: Petersson beam's CMOD steps stall from 30 um, where the notch tip's pair of rows has a
#: mode of negative stiffness that the CMOD, 100 mm below, does not hold (its exact
#: tangent's one negative eigenvalue, -2e-3 of the mean diagonal, on those particles); steps
#: of 5 % of the tip bond's stretch converge there in 5-10 corrections (measured). After 2
#: (after 4 until 2026-12-25, when the condensed iteration made a failed try cheap): the
#: 2.5 mm beam then reached a CMOD of 89 um in 5 min against 71 um (1 thread each, side by
#: side, the predictor then kept after every local step; as now, 97 um in 10 min); a local
#: step may move the case's gauge back by up to an increment (a local snap-back), where
#: before it had to move it on. The full iteration keeps 4: there a try
#: costs a back-substitution per correction, and after 2 its Petersson beam at 5 mm took
#: 329 s against 217 s (its paths at 10 mm never halve 4 times and stay as they were)
LOCAL_AFTER = 2
LOCAL_AFTER_FULL = 4
LOCAL_GROWTH = 0.05
#: halvings of that growth a local step may try: past the peak at 2.5 mm (a CMOD of 61 um)
#: 5 % and 2 % of the notch tip's stretch did not converge and 1 % did (measured)
LOCAL_HALVINGS = 3


def _local_step(solver, state: State, gauge, value: float, increment: float, energy: float,
                recorder):  # fmt: skip
    """A path step on another control than the case's gauge, the load factor found with u:
    the energy the bonds dissipate (:class:`~perifrac.gauges.DissipationGauge`), ``energy``
    J, where that is positive; else the crack's opening, the most stretched softening
    bond's stretch (:meth:`~perifrac.solvers.static.StaticSolve.opening_gauge`) raised by
    :data:`LOCAL_GROWTH`. Either is halved up to :data:`LOCAL_HALVINGS` times where it does
    not converge. Taken where the case's gauge then moves by less than one ``increment``, on
    or back (a larger jump is another branch); the step's outcome, with ``state`` at its
    equilibrium, else None and ``state`` as it was."""
    from perifrac.gauges import DissipationGauge

    if energy > 0.0:
        # the entries past the condensed iteration's margin: both their particles are then
        # active, where its iterates move u (with a wider set, 0.5 s_y, its entries reaching
        # unknowns that the iterates hold read another energy than the body's: measured)
        control = DissipationGauge.near_softening(solver.model, state, ACTIVE_MARGIN)
        start, scale = 0.0, energy

        def what(target):
            return f"the energy the bonds dissipate ({target:.4g} J)"
    else:
        control = solver.opening_gauge(state)
        if control is None:
            return None
        start = control.value(state.u)
        scale = start * LOCAL_GROWTH

        def what(target):
            return f"the opening of the bond {control.i}-{control.j} (stretch {target:.4g})"

    saved = state.copy()
    for k in range(LOCAL_HALVINGS + 1):
        target = start + scale * 0.5**k
        out = solver.equilibrate_gauge(state, control, target, recorder, False)
        moved = gauge.value(state.u) - value
        if out.converged and -increment < moved <= increment:
            recorder.note(f"  gauge {value:.6g} m: a step on {what(target)} instead, the gauge "
                          f"{moved:+.3g} m")  # fmt: skip
            return out
        state.restore(saved)
    return None


def platen_seat(model: Model) -> float:
    """The load factor of a platen-driven path's seating (:data:`SEAT_TRAVEL`), 0 where no
    platen alone drives the run (:func:`platen_drive`)."""
    k = platen_drive(model)
    if k is None:
        return 0.0
    speed = float(np.linalg.norm(model.settings.impactors[k].velocity))
    return SEAT_TRAVEL * model.lattice.dx / (speed * model.conditions.period)


def platen_drive_force(model: Model, forces: np.ndarray) -> float:
    """The driving platen's force (:func:`platen_drive`) along its motion, N: -F . v / |v|,
    F the force on it (``forces``, (m, d), :meth:`Contact.forces`). Positive where the body
    resists (a platen pressing down is pushed back up), as :func:`drive_force`
    of a displacement drive."""
    k = platen_drive(model)
    v = np.asarray(model.settings.impactors[k].velocity, float)
    return float(-forces[k] @ v / np.linalg.norm(v))


def drive_force(model: Model, state: State, force: np.ndarray | None = None) -> float:
    """The force of the displacement drive, N: the force the driven supports exert on the
    body along the drive, sum over the driven degrees of freedom of R . u_drive / |u_drive|max
    with R = -V L u (``force``: L u, the state's own by default). Positive where the body
    resists the drive (a beam pushed down pushes back up: the drive's force is down, along
    the drive), whatever the drive's direction. NaN where no displacement drives the body
    (collective)."""
    top = drive_top(model)
    if top == 0.0:
        return math.nan
    c = model.conditions
    own = model.n_owned
    drive = np.where(c.fixed.astype(bool), c.u_fix_load, 0.0)[:own]
    f = state.force if force is None else force
    ext = -f[:own] * np.reshape(model.weights, (-1, 1))[:own]
    return model.comm.sum(float(np.sum(ext * drive))) / top


def drive_load(model: Model, state: State) -> float:
    """The load of a path, N (or the load unit): :func:`drive_force` where lambda scales a
    displacement drive, the platen's force along its motion where one alone drives the run
    (:func:`platen_drive_force`), else lambda times the conditions' reference load."""
    value = drive_force(model, state)
    if not math.isnan(value):
        return value
    if platen_drive(model) is not None:
        rows = platen_rows(
            model.settings.impactors, model.dim, state.load_factor, model.conditions.period
        )
        return platen_drive_force(model, Contact(model, short_range=False).forces(state.u, rows))
    return state.load_factor * load_reference(model)[0]


def _external_force(model: Model, state: State) -> np.ndarray:
    """The external forces on every degree of freedom at an equilibrium, -V L u (loads on the
    free ones, reactions on the held ones), N."""
    return -state.force * np.reshape(model.weights, (-1, 1))


def separated(model: Model, state: State) -> bool:
    """True where no chain of unbroken bonds joins a particle of the displacement drive
    (fixed, moved by lambda) to a support (fixed, not moved by lambda): the body has come
    apart between them, and the path's load can only fall to zero. False where the case has
    no drive or no support (one process)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    c = model.conditions
    fixed = c.fixed.astype(bool).any(axis=1)
    driven = fixed & np.any(c.u_fix_load != 0.0, axis=1)
    support = fixed & ~driven
    if not (driven.any() and support.any()):
        return False
    b = model.bonds.arrays
    keep = state.bond_state != BROKEN
    rows = model.bonds.rows()[keep]
    graph = csr_matrix((np.ones(rows.size), (rows, b.indices[keep])), shape=(model.n, model.n))
    _, labels = connected_components(graph, directed=False)
    return not np.intersect1d(labels[driven], labels[support]).size


def softening_advance(model: Model, before: State, after: State) -> float:
    """The furthest any bond went along its softening branch from ``before`` to ``after``:
    the largest change of (m - s_y) / (s_c - s_y) (0 elastic, 1 broken;
    :meth:`~perifrac.damage.softening.Softening.progress`), over the whole body."""
    law = model.material.damage
    x0 = law.progress(before.history, before.bond_state)
    x1 = law.progress(after.history, after.bond_state)
    return model.comm.max(float(np.max(x1 - x0, initial=0.0)))


#: the checkpoint's array of the path's last step (its predictor)
PATH_STEP = "path_step_u"


def gauge_following(model: Model, state: State, recorder, solver) -> str:
    """Path following on a gauge (``solver.control``, :class:`perifrac.schema.GaugeControl`):
    the gauge grows by the increment each step, lambda found with u
    (:meth:`~perifrac.solvers.static.StaticSolve.equilibrate_gauge`), each step predicted
    from the last one scaled to the new increment. A step that does not converge is taken
    back and halved; easy steps grow back. The external work sums the trapezoids of the
    external forces over the displacement steps (``state.extra['external_work']``)."""
    from perifrac.gauges import ControlGauge
    from perifrac.schema import GAUGE_HALVINGS

    spec = model.settings.solver.control
    gauge = ControlGauge(model, spec.gauge)
    value = gauge.value(state.u)
    resume = recorder.take("path")
    previous = None  # (du, dlambda, dgauge) of the last step: the predictor
    if resume is None:
        step, peak, halvings, steps = spec.increment, 0.0, 0, 0
        rate = 0.0  # the energy the last step that dissipated any took per m of the gauge
        state.extra.setdefault("external_work", 0.0)
        recorder.sample(state, frame=True)
        seat = platen_seat(model)
        if seat > 0.0:  # a platen-driven path starts from its platen seated on the body
            force0 = _external_force(model, state)
            u0 = state.u.copy()
            out = solver.equilibrate(state, seat, recorder, None)
            if not out.converged:
                state.extra["stop_reason"] = f"the platen's seating load failed ({out.reason})"
                return "not_converged"
            work = 0.5 * float(np.sum((force0 + _external_force(model, state)) * (state.u - u0)))
            state.extra["external_work"] += work
            value = gauge.value(state.u)
            recorder.sample(state, load=True)
    else:
        step, peak, halvings, steps = (resume[k] for k in ("step", "peak", "halvings", "steps"))
        rate = resume.get("rate", 0.0)
        if resume["dg"]:
            previous = (recorder.resume_arrays[PATH_STEP].copy(), resume["dlam"], resume["dg"])
        state.force[:] = evaluate_force(model, state.u, state.bond_state, state.history)
        solver.resume_path(recorder.resume_arrays)
    local_after = LOCAL_AFTER if getattr(solver, "condensed", None) else LOCAL_AFTER_FULL
    events = getattr(solver, "events", None)  # the event-by-event predictor, where it serves
    total = math.ceil(spec.max / spec.increment)
    recorder.start(total, (1.0, ""))
    recorder.progress(min(total, round(value / spec.increment)))
    stride = max(1, total // max(1, model.settings.output.vtk_frames))
    force0 = _external_force(model, state)
    dissipated = dissipated_energy(model, state)
    while value < spec.max * (1.0 - 1e-12):
        dg = min(step, spec.max - value)
        saved = state.copy()  # the step's start, taken back where it fails
        local_step = False
        out = None
        predicted = False  # the step's predictor followed the bonds' events
        if events is not None and solver.condensed is not None:
            reached = events.predict(state, gauge, value + dg, spec.increment)
            if reached is not None:
                out = solver.equilibrate_gauge(state, gauge, reached, recorder, False)
                predicted = out.converged
                if predicted:
                    events.converged(state)
            if not predicted:
                events.failures += 1
                state.restore(saved)
                out = None
        # quick to give up on a step that may still be halved, patient with the last ones
        patient = halvings >= GAUGE_HALVINGS - PATIENT_HALVINGS
        if out is None and previous is not None:  # the secant predictor: the last step scaled
            du, dlam, dg_last = previous
            state.u += (dg / dg_last) * du
            state.load_factor += (dg / dg_last) * dlam
        if out is None:
            out = solver.equilibrate_gauge(state, gauge, value + dg, recorder, patient)
        if not out.converged:
            state.restore(saved)
            local = None
            if halvings >= local_after:
                local = _local_step(solver, state, gauge, value, spec.increment, rate * dg,
                                    recorder)  # fmt: skip
            if local is not None:  # a step on the energy or the crack's opening instead
                out, dg = local, gauge.value(state.u) - value
                local_step = True
        if not out.converged:
            halvings += 1
            recorder.note(f"  gauge {value + dg:.6g} m: {out.reason}; the step halved")
            if halvings > GAUGE_HALVINGS:
                state.extra["stop_reason"] = (
                    f"the gauge step did not converge after {GAUGE_HALVINGS} halvings at "
                    f"{value:.6g} m ({out.reason})"
                )
                recorder.write_frame(state, particle_damage(model, state))
                return "not_converged"
            step *= 0.5
            continue
        # a predicted step followed each bond's branch: the accuracy rule has nothing to halve
        advance = 0.0 if predicted else softening_advance(model, saved, state)
        if advance > spec.softening_increment and halvings < GAUGE_HALVINGS:
            state.restore(saved)  # too coarse a step of the path: its bonds' history
            halvings += 1
            recorder.note(
                f"  gauge {value + dg:.6g} m: a bond went {advance:.3g} of its softening "
                f"branch (more than {spec.softening_increment:g}); the step halved"
            )
            step *= 0.5
            continue
        spent = dissipated_energy(model, state)
        moved = gauge.value(state.u) - value
        if spent is not None and spent > dissipated and moved > 0.0:
            rate = (spent - dissipated) / moved  # J per m of the gauge, of the last step on
        dissipated = spent
        force1 = _external_force(model, state)
        work = 0.5 * float(np.sum((force0 + force1) * (state.u - saved.u)))
        state.extra["external_work"] += work
        force0 = force1
        value = gauge.value(state.u)
        steps += 1
        if out.iterations <= EASY_STEP and advance <= 0.5 * spec.softening_increment and halvings:
            halvings -= 1
            step = min(2.0 * step, spec.increment)
        load = drive_load(model, state)
        peak = max(peak, abs(load))
        fallen = spec.load_fraction is not None and abs(load) < spec.load_fraction * peak
        apart = not fallen and separated(model, state)
        last = fallen or apart or value >= spec.max * (1.0 - 1e-12)
        recorder.sample(state, frame=steps % stride == 0 or last, load=True)
        recorder.progress(min(total, round(value / spec.increment)))
        recorder.note(
            f"  step {steps}: gauge {value:.6g} m, load {load:.6g}, {out.iterations} solves, "
            f"{softening_count(model, state)} bonds softening, "
            f"{count_broken(model, state)} broken"
        )
        if fallen:
            state.extra["stop_reason"] = (
                f"the load fell below {spec.load_fraction:g} of its peak {peak:.6g}"
            )
            break
        if apart:
            state.extra["stop_reason"] = (
                f"the body separated at {value:.6g} m: no chain of unbroken bonds joins the "
                "displacement drive to the supports"
            )
            break
        # the predictor: the last step scaled to the next one's gauge increment; none after
        # a local step whose gauge went back (the scale would turn the step round)
        back = local_step and dg <= 0.0
        previous = None if back else (state.u - saved.u, state.load_factor - saved.load_factor, dg)
        if value < spec.max * (1.0 - 1e-12):  # not after the last: a signal then completes it
            dlam_last, dg_last = (0.0, 0.0) if previous is None else previous[1:]
            recorder.loop["path"] = {"step": step, "peak": peak, "halvings": halvings,
                                     "steps": steps, "dlam": dlam_last, "dg": dg_last,
                                     "rate": rate}  # fmt: skip
            if previous is None:
                recorder.arrays.pop(PATH_STEP, None)
            else:
                recorder.arrays[PATH_STEP] = previous[0]
            recorder.arrays.update(solver.path_arrays())  # its factor's weights
            solver.publish(state)  # its counts so far, for a resumed run's summary
            recorder.safe_point(state)
    recorder.loop.pop("path", None)
    for key in (PATH_STEP, *solver.path_arrays()):
        recorder.arrays.pop(key, None)
    state.extra["path"] = {"steps": steps, "gauge": value, "peak_load": peak}
    return "completed"


#: longest stretch of post-failure steps between two safe points (checkpoints, interrupts)
POST_FAILURE_CHUNK = 1000


def post_failure(model: Model, state: State, recorder) -> None:
    """Explicit dynamics (C = 0) from the failing state at the failing load, with snapshots.

    The steps are central differences: a state without u^{n-1} (ADR, static: at rest after
    each load) runs them as a :class:`CentralState` at rest over its arrays, put back into
    ``state`` at the end (or on an interrupt)."""
    spec = model.settings.solver.post_failure
    lam = state.extra.get("failed_load_factor")
    if spec is None or lam is None:
        return
    resume = recorder.take("post_failure")
    dyn = CentralState.at_rest(state)
    if resume and dyn is not state:  # its u^{n-1} from the checkpoint
        put_kept(dyn, recorder.resume_arrays)
    try:
        _post_failure(model, dyn, recorder, spec, lam, resume)
    finally:
        if dyn is not state:
            state.restore(dyn)


def _post_failure(model: Model, state: CentralState, recorder, spec, lam: float, resume) -> None:
    """The steps of :func:`post_failure` (``spec`` its schema, ``resume`` its loop position
    or None)."""
    start_step = resume["start_step"] if resume else state.step
    start_time = start_step * state.dt
    total = math.ceil(spec.duration / state.dt - 1e-9)
    # snapshot steps; one that falls within a step of the end is the end
    marks = sorted(
        {max(1, round(t / state.dt)) for t in spec.snapshots if round(t / state.dt) < total}
        | {total}
    )
    pace = Pace(model)
    recorder.loop["post_failure"] = {"start_step": start_step}
    for before, mark in zip([0, *marks], marks, strict=False):
        while state.step - start_step < mark:
            done = state.step - start_step
            # blocks of POST_FAILURE_CHUNK steps from the last mark, in calls of bounded wall
            # time: a run resumed within a block checks divergence where an uninterrupted does
            n = min(POST_FAILURE_CHUNK - (done - before) % POST_FAILURE_CHUNK, mark - done)
            # the load factor stays at the failing load: lam0 = lam, rate 0
            recorder.keep_good(state)
            paced_advance(model, state, recorder, pace, n, 0.0, lam, 0.0, math.inf)
            check_finite(model, state)
            if state.step - start_step == mark:
                recorder.snapshot(state, state.time - start_time)
            if state.step - start_step < total:  # none after the last step
                recorder.safe_point(state)
    state.extra["post_failure"] = {
        "steps": state.step - start_step,
        "duration_s": state.time - start_time,
    }
