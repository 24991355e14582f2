"""Gauges: a distance gauge reads the change in length between two particles, a force gauge
the force through a section or on a set (equilibrium: the reactions'), a crack-tip gauge how
far the damage reaches; bad gauges are refused on one line."""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.gauges import Gauges
from perifrac.run import prepare, run_case
from tests.robustness.conftest import notched_bar

UX = 2.0e-5  # m: the bar's end pull at lambda = 1 (notched_bar), elastic (s0 = 1e-3)
GAUGES = [
    {"name": "mouth", "type": "distance", "points": [[0.049, 0.019], [0.051, 0.019]]},
    {"name": "span", "type": "distance", "points": [[0.015, 0.005], [0.085, 0.005]]},
    {"name": "section", "type": "force", "plane": {"point": [0.025, 0.0], "normal": [1.0, 0.0]}},
    {"name": "clamp", "type": "force", "set": "left_end"},
    {"name": "tip", "type": "crack_tip", "direction": [0.0, -1.0], "from": [0.05, 0.01]},
]


@pytest.fixture(scope="module")
def pulled():
    data = notched_bar({"type": "static", "increments": 1})
    data["gauges"] = GAUGES
    data["output"] = {"vtk": False, "plots": False}
    return run_case(from_mapping(data), None)


def _nearest(model, point):
    return int(np.argmin(np.linalg.norm(model.lattice.points - point, axis=1)))


def test_a_distance_gauge_reads_the_change_in_length(pulled):
    m, u = pulled.model, pulled.state.u
    for g in GAUGES[:2]:
        p, q = (_nearest(m, np.asarray(x)) for x in g["points"])
        ref = m.lattice.points[q] - m.lattice.points[p]
        want = np.linalg.norm(ref + u[q] - u[p]) - np.linalg.norm(ref)
        got = pulled.history[f"gauge:{g['name']}"][-1]
        assert np.isclose(got, want, rtol=1e-9, atol=0.0)  # |y| - |x| cancels ~9 digits
    assert pulled.history["gauge:mouth"][-1] > 0.0  # the notch opens
    # the span's two points are 70 mm apart on the 100 mm bar: of the order of 0.7 UX
    assert 0.3 * UX < pulled.history["gauge:span"][-1] < UX


def test_force_gauges_carry_the_reactions(pulled):
    h = pulled.history
    reaction = h["reaction_left_end_x"][-1]
    assert reaction < 0.0  # the clamp holds the bar back
    # the clamp set's bond force is minus the support's reaction (no body force on it)
    assert np.isclose(h["gauge:clamp_x"][-1], -reaction, rtol=1e-12)
    # the section transmits the end pull: the left part's free particles are in balance to
    # Eq. (19), beta = 5e-7 (paper section 4) of the force densities' norm
    assert np.isclose(h["gauge:section_x"][-1], -reaction, rtol=1e-4)
    assert abs(h["gauge:section_y"][-1]) < 1e-4 * abs(reaction)


def test_a_crack_tip_gauge_reads_how_far_the_damage_reaches(pulled):
    m = pulled.model
    gauges = Gauges(m)
    dmg = np.zeros(m.n)
    assert gauges.read(pulled.state.u, np.zeros_like(pulled.state.u), dmg)["gauge:tip"] == 0.0
    y = m.lattice.points[:, 1]
    below = (np.abs(m.lattice.points[:, 0] - 0.051) < 1e-9) & (y > 0.004) & (y < 0.01)
    dmg[below] = 0.5  # cracked from the notch tip (y = 10 mm) down to y = 5 mm
    assert np.isclose(gauges.read(pulled.state.u, pulled.state.force, dmg)["gauge:tip"], 0.005)
    assert pulled.history["gauge:tip"][-1] == 0.0  # the elastic pull breaks nothing


@pytest.mark.parametrize(
    ("gauge", "key"),
    [
        ({"name": "a", "type": "distance", "points": [[0.001, 0.001]]}, "gauges[0].points"),
        (
            {"name": "a", "type": "distance", "points": [[0.001, 0.001], [0.0011, 0.001]]},
            "gauges[0].points",
        ),  # fmt: skip
        ({"name": "a", "type": "distance", "points": [[0.5, 0.0], [0.0, 0.0]]}, "points"),
        ({"name": "a", "type": "force", "set": "nowhere"}, "gauges[0].set"),
        (
            {"name": "a", "type": "force", "plane": {"point": [0.0, 0.0], "normal": [0.0, 0.0]}},
            "gauges[0].plane.normal",
        ),  # fmt: skip
        (
            {"name": "a", "type": "crack_tip", "direction": [1.0], "from": [0.0, 0.0]},
            "gauges[0].direction",
        ),  # fmt: skip
    ],
)
def test_a_bad_gauge_is_refused_on_one_line(gauge, key, build):
    data = notched_bar({"type": "static"})
    data["gauges"] = [gauge]
    with pytest.raises(CaseError, match=r"gauges\[0\]") as err:
        build(data)
    assert "\n" not in str(err.value) and key in str(err.value)


def test_a_gauge_needs_its_own_name_and_one_place():
    data = notched_bar({"type": "static"})
    data["gauges"] = [{"name": "a", "type": "force"}]
    with pytest.raises(CaseError, match="set or plane"):
        from_mapping(data)
    data["gauges"] = [GAUGES[3], dict(GAUGES[3])]
    from perifrac.build import build_model

    with pytest.raises(CaseError, match="unique"):
        build_model(from_mapping(data))


def test_a_bond_stretch_gauge_reads_the_stretch_and_its_gradient():
    # the gauge of a path's local steps (perifrac.loading._local_step): (|y| - |xi|) / |xi|
    # and its gradient, against central differences (the stretch is smooth away from y = 0)
    from perifrac.gauges import BondStretchGauge

    rng = np.random.default_rng(7)
    points = np.array([[0.0, 0.0], [0.003, 0.001], [0.01, 0.0]])
    u = rng.normal(scale=1e-5, size=points.shape)
    g = BondStretchGauge(points, 0, 1)
    xi = points[1] - points[0]
    y = xi + u[1] - u[0]
    assert g.value(u) == pytest.approx(np.linalg.norm(y) / np.linalg.norm(xi) - 1.0, rel=1e-12)
    grad = g.gradient(u)
    h = 1e-9
    for p in range(3):
        for a in range(2):
            up, dn = u.copy(), u.copy()
            up[p, a] += h
            dn[p, a] -= h
            fd = (g.value(up) - g.value(dn)) / (2 * h)
            # central differences of a smooth function: round-off 1e-16 / h of the stretch
            assert grad[p, a] == pytest.approx(fd, abs=1e-6 * np.abs(grad).max())
    assert np.all(grad[2] == 0.0)  # a particle off the bond does not move it


def test_a_dissipation_gauge_reads_the_energy_the_judged_bonds_dissipate():
    # the gauge of a path's dissipation steps (perifrac.loading._dissipation_step): from a
    # state with softened bonds, its reading at u is what the bonds judged at u have
    # dissipated since (solvers.forcing.dissipated_energy, the history.csv column), and its
    # gradient is that of its reading (central differences: the reading is piecewise smooth,
    # with kinks where an entry starts to load, which a random direction at h = 1e-12 of the
    # random displacement's scale does not meet)
    from perifrac.gauges import DissipationGauge
    from perifrac.solvers.forcing import dissipated_energy
    from perifrac.solvers.static import StaticSolve
    from tests.conftest import softening_notched_bar

    model, _ = prepare(from_mapping(softening_notched_bar()))
    b = model.bonds.arrays
    rng = np.random.default_rng(3)

    def judged(state):  # the bonds' states and history at state.u, as the solver judges them
        law = model.material.law(state.history)
        model.kernels.break_bonds(model.lattice.points, state.u, b, state.bond_state, law,
                                  np.zeros(model.n, np.int64), model.workspace())  # fmt: skip

    state = StaticSolve.init(model, 1.0)
    state.u[:] = rng.normal(scale=2e-7, size=state.u.shape)  # softens some bonds (s_y 1e-4)
    judged(state)
    start = dissipated_energy(model, state)
    assert start > 0.0
    gauge = DissipationGauge(model, state.history, state.bond_state, np.arange(b.indices.size))
    later = state.copy()
    later.u += rng.normal(scale=1e-7, size=state.u.shape)
    reading = gauge.value(later.u)
    judged(later)
    assert reading > 0.0
    assert reading == pytest.approx(dissipated_energy(model, later) - start, rel=1e-9)
    grad = gauge.gradient(later.u)
    h = 1e-12
    for _ in range(4):
        way = rng.normal(size=later.u.shape)
        fd = (gauge.value(later.u + h * way) - gauge.value(later.u - h * way)) / (2 * h)
        # measured to 3e-6 (the differences' error at h = 1e-12 of a 1e-7 displacement)
        assert np.sum(grad * way) == pytest.approx(fd, rel=1e-4)
