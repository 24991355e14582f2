"""The static solver with softening bonds under gauge control (issue 30, first step): a notched
concrete bar pulled in tension, the opening across the notch raised step by step, the load
factor an unknown. Checked against the equations the solver must meet, not its own output:
the gauge's constraint, damage irreversibility (each converged step's largest stretches are
max(previous, own stretch), so no iterate leaves damage behind), and the energy balance
(external work = elastic energy + dissipated energy, within 1 %, the issue's bound).

The bar: tests.conftest.softening_notched_bar; measured: the load rises to 4.12 kN at an
opening of 6 um, 1.6 kN of it past the first softening (at 2 um).
"""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.damage.softening import MAX_STRETCH
from perifrac.gauges import ControlGauge
from perifrac.run import prepare, run_case
from perifrac.solvers.forcing import dissipated_energy
from perifrac.solvers.static import StaticSolve
from tests.conftest import PATH_STEP as STEP
from tests.conftest import PATH_TOP as TOP
from tests.conftest import softening_notched_bar


class _Quiet:
    """What the solver reports to a recorder, dropped."""

    def tick(self, state):
        pass

    def status(self, state, broken, work):
        pass


def test_each_step_meets_its_gauge_and_keeps_its_damage():
    model, dt = prepare(from_mapping(softening_notched_bar()))
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    gauge = ControlGauge(model, "cmod")
    rows, cols = model.bonds.rows(), model.bonds.indices
    length = model.bonds.arrays.length
    softened = 0
    for target in np.arange(1, round(TOP / STEP) + 1) * STEP:
        m_before = state.history[MAX_STRETCH].copy()
        out = solver.equilibrate_gauge(state, gauge, target, _Quiet())
        assert out.converged, out.reason
        assert gauge.value(state.u) == pytest.approx(target, rel=1e-5)
        m = state.history[MAX_STRETCH]
        assert np.all(m >= m_before)  # irreversible
        y = model.lattice.points + state.u
        s = np.linalg.norm(y[cols] - y[rows], axis=1) / length - 1.0
        # the converged damage is the step's own: m = max(m before, s) (numpy's s against the
        # kernel's, to round-off)
        np.testing.assert_allclose(m, np.maximum(m_before, s), rtol=1e-9, atol=1e-15)
        softened = int(np.count_nonzero(m > model.material.damage.onset_stretch))
    assert softened > 0  # the path went past the first softening


def test_the_path_balances_its_energy_and_writes_its_history():
    result = run_case(from_mapping(softening_notched_bar()), None)
    h = result.history
    np.testing.assert_allclose(h["gauge:cmod"], np.arange(h["step"].size) * STEP, atol=1e-11)
    load = h["reaction_right_x"]
    assert np.all(np.diff(load) > 0.0) and load[-1] > 4.0e3  # rising to 4.12 kN (measured)
    assert h["dissipated_energy"][-1] > 0.0
    assert np.all(np.diff(h["dissipated_energy"]) >= 0.0)
    stored = h["strain_energy"] + h["dissipated_energy"]
    work = h["external_work"]
    np.testing.assert_allclose(stored[1:], work[1:], rtol=0.01)
    assert result.state.extra["path"]["steps"] == round(TOP / STEP)
    assert dissipated_energy(result.model, result.state) == h["dissipated_energy"][-1]


#: the explicit panel's peak at dx = 10 mm, kN (examples/l_panel.yaml under explicit dynamics
#: at 20 mm/s, docs/verification.md "Softening bonds (issue 29): measured")
EXPLICIT_PEAK_10MM = 7.59


@pytest.mark.slow
@pytest.mark.parametrize("iteration", ["condensed", "events"])
def test_the_l_panel_path_goes_through_its_peak_and_down(iteration):
    """examples/l_panel_static.yaml (10 mm, gauge control across the corner): the peak within
    3 % of the explicit panel's (the issue's bound; measured 7.63 kN, +0.5 %, and 7.60 kN
    with the event steps), and the load down the softening branch to below half of it by the
    gauge's end (measured 2.42 kN, 2.21 kN with the event steps; 2.98 and 2.30 kN under
    earlier iterations: the branch after the peak depends on the iteration, the static path
    is not unique there, docs/solvers.md)."""
    from perifrac.case import load_case

    overrides = ["output.vtk=false", "output.plots=false", f"solver.path_iteration={iteration}"]
    case = load_case("examples/l_panel_static.yaml", overrides)
    result = run_case(case, None)
    assert result.state.extra.get("stop_reason") is None
    load = result.history["reaction_load_y"] / 1e3
    assert load.max() == pytest.approx(EXPLICIT_PEAK_10MM, rel=0.03)
    assert load[-1] < 0.5 * load.max()
    gauge = result.history["gauge:corner"]
    assert np.all(np.diff(gauge) > 0.0)  # halved steps where needed, never back
    assert gauge[-1] == pytest.approx(case.solver.control.max, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("iteration", ["condensed", "events"])
def test_the_petersson_beam_peaks_with_its_cohesive_reference(iteration):
    """examples/petersson_beam.yaml (10 mm) against perifrac.reference.cohesive run with the
    traction-separation curve the same bonds carry across a lattice plane (from its peak on:
    the reference's crack is rigid until ft): the peak within 3 % (the issue's bound;
    measured 831 N against 843.8 N, -1.5 %), and the PD curve within 5 % of the peak of the
    reference's up to the path's end, a CMOD of 1 mm (measured 2.0 %); the same with the
    event steps (solver.path_iteration: events; measured 831.4 N, -1.5 %)."""
    from perifrac.case import load_case
    from perifrac.material.softening import family, traction_separation
    from perifrac.reference.cohesive import NotchedBeam, cohesive_beam

    overrides = ["output.vtk=false", "output.plots=false", f"solver.path_iteration={iteration}"]
    case = load_case("examples/petersson_beam.yaml", overrides)
    result = run_case(case, None)
    assert result.state.extra.get("stop_reason") is None
    cmod = result.history["gauge:cmod"]
    load = -result.history["reaction_load_y"]  # pushed down: the reaction is negative
    mat = result.model.material
    law = mat.damage
    m = case.discretization.horizon_factor
    w = np.linspace(0.0, 1.1 * law.critical * m * m * case.discretization.dx, 4001)
    t = traction_separation(mat, family(mat, 2, m), law, m, w)
    k = int(np.argmax(t))
    beam = NotchedBeam(span=2.0, depth=0.2, thickness=0.05, notch=0.1,
                       youngs_modulus=30e9, poissons_ratio=0.2)  # fmt: skip
    ref = cohesive_beam(beam, (w[k:] - w[k], t[k:]), h=0.2 / 128, cmods=cmod[1:])
    assert load.max() == pytest.approx(ref.peak_load, rel=0.03)
    assert np.abs(load[1:] - ref.load[1:]).max() <= 0.05 * ref.peak_load


def test_a_long_path_fits_the_step_bound_its_checkpoints_are_checked_against():
    """A checkpoint's step count is checked against the case's bound
    (perifrac.run.checks.step_bound): for a path, every gauge step may take max_iterations
    corrections, so a path of 1000 steps needs a bound of at least 1000 x (max_iterations +
    1), beyond the one load of step loading's (which was the bound before)."""
    from perifrac.run import step_bound

    data = softening_notched_bar()
    data["solver"]["control"] |= {"increment": 1e-6, "max": 1e-3}
    model, dt = prepare(from_mapping(data))
    assert step_bound(model, dt) >= 1000 * (model.settings.solver.max_iterations + 1)


def _long_bar(solver: dict) -> dict:
    """tests.conftest.softening_notched_bar made long: 2.0 x 0.1 m, 100 mm thick, dx = 10 mm,
    a 30 mm edge notch at mid-length; the right grip pulled along x (0.1 mm at lambda = 1).
    Its elastic length stores more than the notch's ligament can take while softening, so
    the end displacement snaps back after the peak (the bar's recovery, about 35 um per
    metre per 9 kN of load lost, against some 20 um of opening over the law's first branch:
    the estimate the case was chosen by)."""
    data = softening_notched_bar()
    data["geometry"] |= {
        "size": [2.0, 0.1],
        "cracks": [{"points": [[1.0, 0.0], [1.0, 0.03]]}],
    }
    data["discretization"] = {"dx": 0.01, "horizon_factor": 3}
    data["gauges"] = [
        {"name": "cmod", "type": "distance", "points": [[0.995, 0.005], [1.005, 0.005]]}
    ]
    data["material"]["no_fail"] = ["left", "right"]
    data["solver"] = solver
    return data


@pytest.mark.slow
def test_a_snap_back_is_traced_on_the_gauge_where_displacement_control_stops():
    """The long notched bar: on the CMOD (2 um steps to 100 um) the end displacement rises to
    its peak and falls back while the load keeps falling (a snap-back; measured: 96.8 um at
    the peak, down to 81.5 um at 5.6 kN); under displacement control (50 increments to
    0.1 mm) the static solver follows the same curve to the peak and then finds no
    equilibrium nearby: the path jumps, and the run stops as not converged at the first
    increment past the snap-back's turning point (measured: 96 um held, 98 um not)."""
    control = {"type": "gauge", "gauge": "cmod", "increment": 2e-6, "max": 1e-4}
    path = run_case(from_mapping(_long_bar({"type": "static", "control": control})), None)
    assert path.state.extra.get("stop_reason") is None
    u_end = path.history["load_factor"] * 1e-4
    load = path.history["reaction_right_x"]
    k = int(np.argmax(load))
    turn = int(np.argmin(u_end[k:])) + k
    assert u_end[turn] < 0.9 * u_end[k]  # the end comes back by more than a tenth
    assert load[turn] < 0.6 * load[k]
    assert np.all(np.diff(path.history["gauge:cmod"]) > 0.0)

    steps = run_case(from_mapping(_long_bar({"type": "static", "increments": 50})), None)
    assert steps.summary["status"] == "not_converged"
    ok = steps.history["residual"] <= 5e-7  # the default beta (paper Eq. 19): loads held
    assert not ok[-1]  # the last row is the load that failed
    held = steps.history["load_factor"][ok] * 1e-4
    assert u_end[k] - 2e-6 <= held.max() <= u_end[k:turn].max()  # up to the turning point
    # where both hold, the two controls find the same equilibria
    on_path = np.interp(held, u_end[: k + 1], load[: k + 1])
    assert np.allclose(steps.history["reaction_right_x"][ok], on_path, rtol=0.02, atol=50.0)


def test_a_body_cut_between_its_drive_and_its_supports_is_separated():
    """loading.separated, the path's third stop rule: the notched bar whole, with the bonds
    across its notch's plane broken only below the top row (still joined), and with all of
    them broken (separated)."""
    from perifrac.bonds.arrays import BROKEN
    from perifrac.loading import separated

    model, dt = prepare(from_mapping(softening_notched_bar()))
    state = StaticSolve.init(model, dt)
    assert not separated(model, state)
    x = model.lattice.points
    i, j = model.bonds.rows(), model.bonds.arrays.indices
    across = (x[i, 0] - 0.075) * (x[j, 0] - 0.075) < 0.0  # the notch's plane, x = 75 mm
    top = (x[i, 1] > 0.02) & (x[j, 1] > 0.02)  # the bonds between the top rows
    state.bond_state[across & ~top] = BROKEN
    assert not separated(model, state)
    state.bond_state[across] = BROKEN
    assert separated(model, state)


def test_the_opening_gauge_is_the_most_stretched_softening_bond():
    # the constraint of a path's local steps (perifrac.loading._local_step): the bond on its
    # softening branch with the largest stretch; a step on it raises that stretch to its
    # target and opens the case's own gauge
    from perifrac.bonds.arrays import INTACT

    model, dt = prepare(from_mapping(softening_notched_bar()))
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    gauge = ControlGauge(model, "cmod")
    assert solver.opening_gauge(state) is None  # nothing softens at rest
    for target in np.arange(1, round(TOP / STEP) + 1) * STEP:
        assert solver.equilibrate_gauge(state, gauge, target, _Quiet()).converged
    opening = solver.opening_gauge(state)
    damage = model.material.damage
    s = solver._stretches(state.u)
    soft = (state.bond_state == INTACT) & (s > damage.elastic_limit) & (s < damage.critical)
    assert opening.value(state.u) == pytest.approx(s[soft].max(), rel=1e-12)
    before = gauge.value(state.u)
    out = solver.equilibrate_gauge(state, opening, 1.05 * s[soft].max(), _Quiet(), False)
    assert out.converged, out.reason
    assert opening.value(state.u) == pytest.approx(1.05 * s[soft].max(), rel=1e-6)
    assert gauge.value(state.u) > before  # the crack opened


def _softened_bar():
    """The notched bar at the top of its path (tests.conftest.softening_notched_bar): its
    model, solver, state and CMOD gauge, with bonds on their softening branches."""
    model, dt = prepare(from_mapping(softening_notched_bar()))
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    gauge = ControlGauge(model, "cmod")
    for target in np.arange(1, round(TOP / STEP) + 1) * STEP:
        assert solver.equilibrate_gauge(state, gauge, target, _Quiet()).converged
    return model, solver, state, gauge


def test_a_dissipation_step_dissipates_its_energy_and_opens_the_crack():
    # the constraint of a path's dissipation steps (perifrac.loading._local_step): the
    # energy the bonds dissipate from the step's start, over the entries past the condensed
    # iteration's margin; a converged step has dissipated that energy in the body's own
    # account (the dissipated_energy column), and the crack opened
    from perifrac.gauges import DissipationGauge
    from perifrac.solvers.condensed import ACTIVE_MARGIN

    model, solver, state, gauge = _softened_bar()
    start, before = dissipated_energy(model, state), gauge.value(state.u)
    assert start > 0.0
    control = DissipationGauge.near_softening(model, state, ACTIVE_MARGIN)
    # 0 at its start but for the round-off of numpy's stretches against the kernel's m
    assert abs(control.value(state.u)) <= 1e-9 * start
    target = 0.05 * start  # a small step along the path
    out = solver.equilibrate_gauge(state, control, target, _Quiet(), False)
    assert out.converged, out.reason
    # the gauge on its target to beta of it (the path's merit; measured 1.6e-11), read off
    # the body's whole account
    spent = dissipated_energy(model, state) - start
    assert spent == pytest.approx(target, rel=model.settings.solver.beta)
    assert gauge.value(state.u) > before


@pytest.mark.parametrize("dx", [0.01, 0.005, 0.0025])
def test_the_petersson_beam_rests_on_one_particle_at_each_support_at_any_dx(dx):
    # examples/petersson_beam.yaml: a support that grows with the lattice (a box of fixed
    # size: 2 x 2 particles at 5 mm, 4 x 4 at 2.5 mm) holds the beam's end against rotation,
    # which raised the 5 mm curve's tail from 32 to 104 N at a CMOD of 1 mm (docs/solvers.md);
    # the supports are the lower corners' particles and the load one row, at every dx
    from perifrac.build.lattice import case_lattice
    from perifrac.build.sets import named_sets
    from perifrac.case import load_case

    case = load_case("examples/petersson_beam.yaml", [f"discretization.dx={dx}"])
    lattice = case_lattice(case)
    sets = named_sets(case, lattice, {})
    for name, x in (("left", dx / 2), ("right", 2.0 - dx / 2)):
        (only,) = np.flatnonzero(sets[name])
        np.testing.assert_allclose(lattice.points[only], [x, dx / 2], atol=1e-12)
    load = lattice.points[sets["load"]]
    assert np.allclose(load[:, 1], 0.2 - dx / 2)  # the top row
    assert np.abs(load[:, 0] - 1.0).max() <= 0.015 + 1e-9  # within 15 mm of midspan
