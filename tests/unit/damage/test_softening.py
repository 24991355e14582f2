"""Softening bonds (perifrac.damage.softening): the laws' envelopes and energies against their
closed forms, the force loop's secant, irreversibility and compression on a chain of bonds
through the parallel kernels, and the case keys."""

import math

import numba as nb
import numpy as np
import pytest
from scipy.integrate import quad

from perifrac.bonds.arrays import BROKEN, INTACT, UNBREAKABLE
from perifrac.case import from_mapping
from perifrac.damage.interface import NO_MEMORY, bond_fails, damaged_coef, new_history
from perifrac.damage.softening import (
    HORDIJK_DECAY,
    LAWS,
    MAX_STRETCH,
    PETERSSON_KNEE,
    Softening,
    sliced,
)
from perifrac.errors import CaseError
from perifrac.schema import GaugeControl

SY, SC = 1.0e-4, 2.0e-3  # a law's s_y and s_c for the unit tests (any s_c > s_y will do)


def _law(name: str) -> Softening:
    return Softening(name, SY, SC)


def _work(law: Softening, top: float) -> float:
    """int_0^top of the envelope by quadrature, split at s_y and trilinear's knee."""
    knee = SY + PETERSSON_KNEE[1] * (law.critical - SY)
    cuts = [p for p in (SY, knee) if p < top]
    value, _ = quad(lambda s: float(law.envelope(s)), 0.0, top, points=cuts or None, limit=200)
    return value


@pytest.mark.parametrize("name", LAWS)
def test_the_envelope_is_elastic_then_falls_to_zero_at_s_c(name):
    law = _law(name)
    s = np.array([0.0, 0.5 * SY, SY, 0.5 * (SY + SC), SC, 2.0 * SC])
    f = law.envelope(s)
    assert f[0] == 0.0 and f[1] == 0.5 * SY and f[2] == pytest.approx(SY, rel=1e-12)
    assert 0.0 < f[3] < SY  # softening
    assert f[4] == pytest.approx(0.0, abs=1e-12 * SY) and f[5] == 0.0
    grid = np.linspace(SY, SC, 2001)
    assert np.all(np.diff(law.envelope(grid)) <= 1e-18)  # never rises past the peak


@pytest.mark.parametrize("name", LAWS)
def test_the_bond_energy_has_the_closed_form_of_s_c(name):
    """int_0^s_c envelope ds = s0^2 / 2 for the s_c of energy_stretch (the module's closed
    form, s_y (s_y + 2 a (s_c - s_y)) = s0^2), integrated by quadrature."""
    s0 = 6.0e-4
    sc = Softening.energy_stretch(name, SY, s0)
    law = Softening(name, SY, sc)
    assert _work(law, sc) == pytest.approx(0.5 * s0 * s0, rel=1e-9)
    assert Softening.energy_stretch("bilinear", SY, s0) == pytest.approx(s0 * s0 / SY)


def test_the_defaults_name_their_sources():
    assert PETERSSON_KNEE == (1.0 / 3.0, 2.0 / 9.0)
    # Petersson's bilinear curve: w_c = 3.6 G_F / f_t, so the area a of the branch is 1 / 3.6
    assert Softening.branch_area("trilinear") == pytest.approx(1.0 / 3.6)
    assert HORDIJK_DECAY == 6.93


@pytest.mark.parametrize("name", LAWS)
def test_dissipation_is_the_work_less_the_secant_energy(name):
    law = _law(name)
    m = np.array([0.5 * SY, 2.0 * SY, 0.5 * (SY + SC), 0.9 * SC, SC])
    state = np.array([INTACT, INTACT, INTACT, INTACT, BROKEN], dtype=np.uint8)
    got = law.dissipated_stretch_energy({MAX_STRETCH: m}, state)
    for k in range(4):
        work = _work(law, m[k])
        stored = 0.5 * law.envelope(m[k]) * m[k]  # the secant's triangle
        assert got[k] == pytest.approx(max(work - stored, 0.0), rel=1e-8, abs=1e-20)
    assert got[4] == pytest.approx(_work(law, SC), rel=1e-8)
    dmg = law.bond_damage({MAX_STRETCH: m}, state)
    assert dmg[0] == 0.0 and dmg[4] == 1.0 and 0.0 < dmg[2] < 1.0


@nb.njit(parallel=True)
def _loop(damage, memory, state, dl2, den, allow_break, out):
    """The material loops' use of the seam (perifrac.material.bond_based), over entries."""
    for k in nb.prange(state.size):
        st = state[k]
        brk = bond_fails(damage, memory, st, k, dl2[k], den[k], allow_break)
        state[k] = BROKEN if brk else st
        coef = (
            0.0 if (st == BROKEN) | brk else damaged_coef(damage, memory, k, dl2[k], den[k], 1.0)
        )
        out[k] = coef


def _stretched(law, stretches, state, memory, allow_break=1):
    s = np.asarray(stretches, dtype=float)
    out = np.empty(s.size)
    _loop(law.kernel_params({}), memory, state, s, np.ones_like(s), allow_break, out)
    return out


@pytest.mark.parametrize("name", LAWS)
def test_the_loop_softens_unloads_on_the_secant_and_never_heals(name):
    """A parallel loop over entries (the memory is an array argument: its stores land)."""
    law = _law(name)
    n = 6
    state = np.full(n, INTACT, dtype=np.uint8)
    memory = np.zeros(n)
    peak = np.array([0.5 * SY, 2.0 * SY, 0.3 * SC, 0.7 * SC, 0.9 * SC, 1.1 * SC])
    g = _stretched(law, peak, state, memory)
    np.testing.assert_array_equal(memory, peak)  # m follows the stretch
    assert np.all(state[:5] == INTACT) and state[5] == BROKEN
    np.testing.assert_allclose(g[:5], law.envelope(peak[:5]) / peak[:5], rtol=1e-12)
    assert g[0] == 1.0 and g[5] == 0.0
    # unloading to half: the secant of m (the same g), m kept
    g_half = _stretched(law, 0.5 * peak, state, memory)
    np.testing.assert_array_equal(memory, peak)
    np.testing.assert_array_equal(g_half[:5], g[:5])
    # compression: the full elastic force whatever the damage
    g_comp = _stretched(law, -peak, state, memory)
    np.testing.assert_array_equal(g_comp[:5], np.ones(5))
    np.testing.assert_array_equal(memory, peak)


def test_an_evaluation_and_an_unbreakable_entry_leave_the_memory():
    law = _law("bilinear")
    state = np.array([INTACT, UNBREAKABLE], dtype=np.uint8)
    memory = np.zeros(2)
    g = _stretched(law, [0.5 * SC, 0.5 * SC], state, memory, allow_break=0)
    np.testing.assert_array_equal(memory, [0.0, 0.0])
    np.testing.assert_array_equal(g, [1.0, 1.0])  # the secant of m = 0
    g = _stretched(law, [0.5 * SC, 2.0 * SC], state, memory)
    assert memory[0] == 0.5 * SC and memory[1] == 0.0 and g[1] == 1.0
    assert state[1] == UNBREAKABLE


def test_with_s_y_equal_to_s_c_the_bilinear_law_is_the_brittle_rule():
    """g = 1 exactly on every entry not broken: the force is the brittle one bit for bit."""
    law = Softening("bilinear", SC, SC)
    s = np.linspace(-SC, 1.2 * SC, 97)
    state = np.full(s.size, INTACT, dtype=np.uint8)
    g = _stretched(law, s, state, np.zeros(s.size))
    np.testing.assert_array_equal(g, np.where(s >= SC, 0.0, 1.0))
    np.testing.assert_array_equal(state == BROKEN, s >= SC)


def test_per_entry_stretches():
    sy = np.array([SY, 2.0 * SY])
    sc = np.array([SC, 3.0 * SC])
    law = Softening("bilinear", sy, sc)
    assert law.critical_stretch == SC and law.onset_stretch == SY
    state = np.full(2, INTACT, dtype=np.uint8)
    memory = np.zeros(2)
    g = _stretched(law, [1.5 * SY, 1.5 * SY], state, memory)
    assert g[0] < 1.0 and g[1] == 1.0  # the second entry is still elastic


def test_the_history_is_one_float_per_bond_entry():
    law = _law("exponential")
    h = new_history(law, 3, 8)
    assert h[MAX_STRETCH].shape == (8,) and not h[MAX_STRETCH].any()
    assert NO_MEMORY.size == 0


@pytest.mark.parametrize(
    ("bad", "law"),
    [((2.0 * SY, SY), "bilinear"), ((SY, SY), "trilinear"), ((0.0, SC), "exponential")],
)
def test_stretches_out_of_order_are_refused(bad, law):
    with pytest.raises(ValueError, match="s_c|positive"):
        Softening(law, *bad)


def _case(damage: dict, **material) -> dict:
    return {
        "name": "bar",
        "geometry": {"size": [0.1, 0.02]},
        "discretization": {"dx": 0.005},
        "material": {
            "youngs_modulus": 3e10,
            "density": 2400.0,
            "tensile_strength": 3e6,
            "fracture_energy": 100.0,
            "damage": damage,
        }
        | material,  # fmt: skip
        "sets": {"left": {"boundary": "left"}, "right": {"boundary": "right"}},
        "boundary_conditions": [
            {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
            {"type": "displacement", "set": "right", "ux": 1e-5},
        ],
        "solver": {"type": "adr", "increments": 2},
    }


@pytest.mark.parametrize(
    ("damage", "material", "match"),
    [
        ({"law": "brittle", "elastic_limit": 1e-4}, {}, "is for a softening law"),
        ({"law": "bilinear", "knee": [0.3, 0.2]}, {}, "knee is for law trilinear"),
        ({"law": "trilinear", "knee": [0.6, 0.5]}, {}, "convex"),
        (
            {"law": "exponential", "decay": 5.0, "critical_stretch": 1e-4, "elastic_limit": 2e-4},
            {},
            "must exceed",
        ),  # fmt: skip
        ({"law": "bilinear"}, {"critical_stretch": {"source": "strength"}}, "brittle law's s0"),
        ({"law": "bilinear"}, {"tensile_strength": None}, "needs material.tensile_strength"),
    ],
)
def test_bad_damage_keys_are_refused_in_one_line(damage, material, match):
    data = _case(damage, **material)
    data["material"] = {k: v for k, v in data["material"].items() if v is not None}
    with pytest.raises(CaseError, match=match) as exc:
        from_mapping(data)
    assert "\n" not in str(exc.value)


def test_the_static_solver_refuses_lps_softening_and_lammps_refuses_softening():
    from perifrac.run import prepare

    data = _case({"law": "bilinear"})
    data["solver"] = {"type": "static", "increments": 2}
    prepare(from_mapping(data))  # bond-based: its secant is a sum over bonds
    data["material"] |= {"model": "lps", "poissons_ratio": 0.2}
    with pytest.raises(CaseError, match="with the bond-based model only"):
        prepare(from_mapping(data))
    data = _case({"law": "bilinear"}, breaking="lammps")
    data["solver"] = {"type": "explicit", "duration": 1e-6}
    with pytest.raises(CaseError, match="LAMMPS's brittle rule"):
        prepare(from_mapping(data))


def test_a_case_calibrates_both_stretches():
    from perifrac.build import build_model

    model = build_model(from_mapping(_case({"law": "bilinear"})))
    law = model.material.damage
    assert isinstance(law, Softening)
    assert law.sources == ("uniaxial peak at ft", "from G0")
    assert law.elastic_limit < 3e6 / 3e10 < law.critical  # s_y below ft / E, s_c far above
    assert math.isfinite(law.critical)


@pytest.mark.parametrize(
    "extra",
    [{}, pytest.param({"model": "lps", "poissons_ratio": 0.2}, marks=pytest.mark.slow)],
    ids=["bond", "lps"],
)
def test_a_3d_body_softens_and_its_forces_balance(extra):
    """3D: a small block of the bond-based model (and, slow, of LPS) with the bilinear law,
    pulled past s_y: bonds soften (the history grows, the damage field counts it) and the
    internal forces still sum to zero (Newton's third law, each bond's two entries the same
    g)."""
    from perifrac.run import run_case
    from perifrac.solvers.forcing import evaluate_force, particle_damage

    data = _case({"law": "bilinear", "elastic_limit": 1e-4, "critical_stretch": 2e-3},
                 **extra)  # fmt: skip
    data["dimension"] = "3d"
    data["geometry"] = {"size": [0.06, 0.02, 0.02]}
    data["boundary_conditions"][1]["ux"] = 3e-5  # strain 5e-4, five times s_y
    # explicit dynamics over 200 steps, the pull ramped in (about 4 wave transits)
    data["solver"] = {"type": "explicit", "steps": 200,
                      "load_factor": {"type": "ramp", "duration": 1.0e-4}}  # fmt: skip
    data["output"] = {"vtk": False, "plots": False}
    result = run_case(from_mapping(data), None)
    state, model = result.state, result.model
    assert state.history[MAX_STRETCH].max() > 1e-4  # past s_y
    dmg = particle_damage(model, state)
    assert 0.0 < dmg.max() < 1.0  # partial damage, nothing broken through
    f = evaluate_force(model, state.u, state.bond_state, state.history) * model.volume
    assert np.abs(f.sum(axis=0)).max() <= 1e-10 * np.abs(f).sum()


@pytest.mark.parametrize("law", ["bilinear", "trilinear", "exponential"])
def test_tangent_weights_are_the_derivative_of_the_bond_force(law):
    """The static solver's Newton tangent: d(f / c)/ds of h(s) = g(max(m, s)) s (the force
    kernel's law), against central differences of the law's own envelope and secant
    (numpy), on every branch: elastic, loading past s_y, back on the secant below m,
    compressed, past s_c; and 0 for a broken entry, 1 for a no-fail one."""

    sy, sc = 1e-4, 2e-3  # a law of s_c / s_y = 20, the branches all wide against h
    soft = Softening(law, sy, sc)
    before = np.array([0.0, 0.0, 6e-4, 6e-4, 1.2e-3, 0.0, 0.0, 0.0, 0.0])
    s = np.array([5e-5, 3e-4, 7e-4, 4e-4, 1.5e-3, -2e-4, 2.5e-3, 3e-4, 3e-4])
    state = np.full(s.size, INTACT, dtype=np.uint8)
    state[-2], state[-1] = BROKEN, UNBREAKABLE
    h = 1e-9

    def force(x):  # h(s) over c on the branch of each entry
        top = np.maximum(before, x)
        return np.where(x > 0.0, soft.secant(top) * x, x)

    expected = (force(s + h) - force(s - h)) / (2.0 * h)
    expected[-2], expected[-1] = 0.0, 1.0
    w = soft.tangent_weights(s, before, state)
    assert w == pytest.approx(expected, rel=1e-6, abs=1e-9)
    assert w[1] < 0.0  # softening: a negative tangent
    assert w[3] == pytest.approx(soft.secant(6e-4))  # unloading on the secant


def test_path_following_needs_a_softening_law_and_a_distance_gauge():
    from perifrac.run import prepare

    control = {"type": "gauge", "gauge": "opening", "increment": 1e-6, "max": 1e-5}
    gauge = {"name": "opening", "type": "distance", "points": [[0.0475, 0.01], [0.0525, 0.01]]}
    data = _case({"law": "brittle"})
    data["solver"] = {"type": "static", "control": control}
    data["gauges"] = [gauge]
    with pytest.raises(CaseError, match="path following needs a softening law"):
        prepare(from_mapping(data))
    data = _case({"law": "bilinear"})
    data["solver"] = {"type": "static", "control": control | {"gauge": "nothing"}}
    data["gauges"] = [gauge]
    with pytest.raises(CaseError, match="must name a distance gauge"):
        prepare(from_mapping(data))
    data["solver"] = {"type": "static", "control": control, "load_control": {
        "coarse": 0.1, "fine": 0.01, "max": 1.0}}  # fmt: skip
    with pytest.raises(CaseError, match="excludes load_control"):
        from_mapping(data)


def test_progress_is_the_place_on_the_softening_branch():
    """(m - s_y) / (s_c - s_y), clipped to [0, 1], and 1 for a broken bond: the measure of
    the path's accuracy rule (solver.control.softening_increment)."""
    law = Softening("bilinear", 1e-4, 1e-3)
    m = np.array([0.0, 1e-4, 5.5e-4, 1e-3, 2e-3, 2e-4])
    state = np.array([INTACT, INTACT, INTACT, INTACT, INTACT, BROKEN], dtype=np.uint8)
    x = law.progress({MAX_STRETCH: m}, state)
    assert np.allclose(x, [0.0, 0.0, 0.5, 1.0, 1.0, 1.0])


def test_a_softening_increment_outside_its_range_is_refused():
    control = {"type": "gauge", "gauge": "g", "increment": 1e-6, "max": 1e-5}
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="softening_increment"):
            GaugeControl(**(control | {"softening_increment": bad}))


def test_the_control_types_spell_the_search_and_step_loading():
    """solver.control: {type: load | displacement | gauge} (issue 30): type load is the
    critical-load search (load_control's keys), type displacement step loading of the drive
    (increments, load_factor); the same resolved case either way, each spelling once, and an
    unknown type or key refused in one line naming what is allowed."""
    search = {"coarse": 0.1, "fine": 0.01, "max": 1.0}
    for spelled, plain in (
        ({"type": "load", **search}, {"load_control": search}),
        ({"type": "displacement", "increments": 20}, {"increments": 20}),
    ):
        a = from_mapping(
            _case({"law": "bilinear"}) | {"solver": {"type": "static", "control": spelled}}
        )
        b = from_mapping(_case({"law": "bilinear"}) | {"solver": {"type": "static", **plain}})
        assert a.model_dump() == b.model_dump()
    for control, extra, match in (
        ({"type": "loadd"}, {}, "control.type: got 'loadd'; allowed: gauge, load, displacement"),
        (
            {"type": "displacement", "coarse": 0.1},
            {},
            "control.coarse: control of type displacement takes increments and load_factor",
        ),  # fmt: skip
        ({"type": "load", **search}, {"load_control": search}, "the same loading twice"),
        ({"type": "displacement", "increments": 5}, {"increments": 5}, "the same loading twice"),
    ):
        data = _case({"law": "bilinear"}) | {"solver": {"type": "static", "control": control,
                                                        **extra}}  # fmt: skip
        with pytest.raises(CaseError, match=match):
            from_mapping(data)


def test_the_law_of_some_entries_is_the_whole_laws_there():
    """Per-entry s_y and s_c (material blocks): the law of some entries (``sliced``, the
    condensed path's and a dissipation gauge's) has the whole law's weights on them."""
    rng = np.random.default_rng(5)
    sy = rng.uniform(1e-4, 2e-4, 40)
    whole = Softening("bilinear", sy, 3.0 * sy)
    entries = np.array([2, 7, 8, 31])
    sub = sliced(whole, entries)
    stretch = rng.uniform(0.0, 5e-4, 40)
    before = rng.uniform(0.0, 3e-4, 40)
    state = np.ones(40, dtype=np.uint8)
    full = whole.tangent_weights(stretch, before, state)[entries]
    part = sub.tangent_weights(stretch[entries], before[entries], state[entries])
    np.testing.assert_array_equal(part, full)
    assert sliced(Softening("bilinear", 1e-4, 3e-4), entries).critical == 3e-4
