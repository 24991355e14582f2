"""The K-field calibration problem of the toughness factor (perifrac.calibration.kfield) and
its shipped table (perifrac.material.toughness)."""

import json
import math

import numpy as np
import pytest

from perifrac.calibration.kfield import (
    KFieldProblem,
    balanced,
    solve,
    williams_displacement,
    williams_stress,
)
from perifrac.material.constants import POISSON

E = 22.0e9  # the paper's E, section 4


@pytest.mark.parametrize("mode", ["I", "II"])
def test_williams_stress_is_hookes_law_of_williams_displacement(mode):
    # an independent check of both tables: differentiate the displacement numerically and
    # apply plane-stress Hooke's law with the bond-based nu = 1/3
    nu = POISSON["plane_stress"]
    rng = np.random.default_rng(1)
    r = rng.uniform(0.01, 0.1, 20)
    theta = rng.uniform(-0.9 * math.pi, 0.9 * math.pi, 20)
    pts = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    h = 1e-7  # m: central differences, error O(h^2 / r^2) ~ 1e-10 relative
    grad = np.empty((20, 2, 2))
    for b in range(2):
        step = np.zeros(2)
        step[b] = h
        up = williams_displacement(pts + step, mode, 1.0e6, E, "plane_stress")
        down = williams_displacement(pts - step, mode, 1.0e6, E, "plane_stress")
        grad[:, :, b] = (up - down) / (2 * h)
    exx, eyy = grad[:, 0, 0], grad[:, 1, 1]
    gxy = grad[:, 0, 1] + grad[:, 1, 0]
    f = E / (1 - nu * nu)
    hooke = np.column_stack([f * (exx + nu * eyy), f * (eyy + nu * exx), E / (2 * (1 + nu)) * gxy])
    sigma = williams_stress(pts, mode, 1.0e6)
    assert np.allclose(hooke, sigma, rtol=1e-6, atol=1e-6 * np.abs(sigma).max())


def test_the_crack_faces_are_free_of_traction():
    # theta = +-pi: sigma_yy = sigma_xy = 0 in both modes (the crack along -x)
    faces = np.array([[-0.05, 1e-12], [-0.05, -1e-12]])
    for mode in ("I", "II"):
        s = williams_stress(faces, mode, 1.0e6)
        assert np.allclose(s[:, 1:], 0.0, atol=1e-3)


def test_balanced_forces_have_no_net_force_or_moment():
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, (50, 2))
    f = balanced(rng.normal(size=(50, 2)), pts)
    c = pts - pts.mean(axis=0)
    assert np.allclose(f.sum(axis=0), 0.0, atol=1e-12)
    assert abs(np.sum(c[:, 0] * f[:, 1] - c[:, 1] * f[:, 0])) < 1e-12


SMALL = {"radius_horizons": 5.0, "coarse": 0.1, "fine": 0.01}  # 30 x 30 particles


def test_the_factor_does_not_depend_on_dx():
    # the problem is self-similar in dx at fixed m (module docstring): the same bonds break at
    # the same load factors, up to the geometric nonlinearity of the stretch (~1e-3 strain)
    a = solve(KFieldProblem(dx=0.004, **SMALL))
    b = solve(KFieldProblem(dx=0.002, **SMALL))
    assert a.critical is not None and a.first_damage < a.critical
    assert b.critical == a.critical
    # the first damage sits at a bond on the edge of breaking: one search step either way
    assert abs(b.first_damage - a.first_damage) <= SMALL["fine"] * (1 + 1e-9)


def test_dividing_s0_by_the_factor_puts_the_failure_at_k_ref():
    # the load that breaks the bonds scales with s0 (linear until a bond breaks): s0 / f
    # fails at f / f = 1, to the search's resolution
    plain = solve(KFieldProblem(dx=0.004, **SMALL))
    calibrated = solve(KFieldProblem(dx=0.004, stretch_divisor=plain.critical, **SMALL))
    assert calibrated.critical == pytest.approx(1.0, abs=SMALL["fine"])


def _calibrated(**material):
    from tests.conftest import plate_case

    data = plate_case()
    data["material"].update(material, critical_stretch={"source": "calibrated"})
    return data


def test_calibrated_s0_is_the_papers_over_the_tabulated_factor(build):
    from perifrac.material.toughness import load_table

    entry = load_table()["plane_stress/quartic/m=3/paper-current/I"]
    plain = _calibrated()
    plain["material"]["critical_stretch"] = {"source": "paper"}  # the same plate, Eq. 14
    calibrated = build(_calibrated()).material.critical_stretch
    assert calibrated * entry["factor"] == pytest.approx(
        build(plain).material.critical_stretch, rel=1e-12
    )


@pytest.mark.parametrize(
    "material, why",
    [
        ({"calibration": "lattice"}, "continuum calibration"),
        ({"kernel": "constant", "partial_volume": "none"}, "no toughness factor"),
        (
            {"kernel": "constant", "partial_volume": "none", "surface_correction": "energy"},
            "cut tips, surface_correction energy.*kfield --surface-correction energy adds",
        ),
    ],
)
def test_calibrated_without_a_table_entry_is_one_line(build, material, why):
    from perifrac.errors import CaseError

    with pytest.raises(CaseError, match=why) as exc:
        build(_calibrated(**material))
    assert exc.value.key == "material.critical_stretch.source"


def test_calibrated_with_the_surface_correction_reads_the_rows_measured_with_it(build):
    # the K-field problem with material.surface_correction: energy has rows of its own
    # (".../surface=energy"); its s0 is the corrected model's paper s0 over their factor
    from perifrac.material.toughness import load_table

    entry = load_table()["plane_stress/quartic/m=3/paper-current/I/surface=energy"]
    assert entry["surface_correction"] == "energy"
    plain = _calibrated(surface_correction="energy")
    plain["material"]["critical_stretch"] = {"source": "paper"}
    calibrated = build(_calibrated(surface_correction="energy")).material.critical_stretch
    assert calibrated * entry["factor"] == pytest.approx(
        build(plain).material.critical_stretch, rel=1e-12
    )


def test_info_names_the_surface_corrected_row(tmp_path, capsys):
    import yaml

    from perifrac.cli import main
    from perifrac.material.toughness import load_table

    key = "plane_stress/quartic/m=3/paper-current/I/surface=energy"
    factor = load_table()[key]["factor"]
    case = tmp_path / "plate.yaml"
    case.write_text(yaml.safe_dump(_calibrated(surface_correction="energy")))
    assert main(["info", str(case)]) == 0
    assert f"toughness factor {factor:.4g}) (the table's surface-corrected factor)" in (
        capsys.readouterr().out
    )


def test_info_and_summary_name_the_factor(tmp_path, capsys):
    import json

    import yaml

    from perifrac.cli import main
    from perifrac.material.toughness import load_table

    factor = load_table()["plane_stress/quartic/m=3/paper-current/I"]["factor"]
    case = tmp_path / "plate.yaml"
    case.write_text(yaml.safe_dump(_calibrated()))
    assert main(["info", str(case)]) == 0
    assert f"toughness factor {factor:.4g}" in capsys.readouterr().out
    assert main(["run", str(case), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["toughness_factor"] == factor


def test_merge_replaces_the_same_run_and_keeps_checks_apart():
    from perifrac.calibration.kfield import merge

    table = {"setup": {"radius_horizons": 40.0, "dx": 0.004}, "entries": [], "checks": []}
    run = {
        "dimension": "plane_stress",
        "kernel": "quartic",
        "horizon_factor": 3.0,
        "partial_volume": "paper-current",
        "mode": "I",
        "radius_horizons": 40.0,
        "dx": 0.004,
        "factor": 1.3,
    }
    table = merge(table, run)
    table = merge(table, {**run, "factor": 1.31})  # a rerun replaces the first
    table = merge(table, {**run, "radius_horizons": 80.0, "factor": 1.32})
    assert [e["factor"] for e in table["entries"]] == [1.31]
    assert [e["factor"] for e in table["checks"]] == [1.32]
    # the surface-corrected model's run sits beside the plain one, and replaces its own
    table = merge(table, {**run, "surface_correction": "energy", "factor": 1.4})
    table = merge(table, {**run, "surface_correction": "energy", "factor": 1.41})
    assert [e["factor"] for e in table["entries"]] == [1.31, 1.41]


def test_richardson_is_exact_for_an_error_in_one_over_r():
    from perifrac.calibration.kfield import richardson

    def f(r):  # a factor converging as 1 / R to 1.23
        return 1.23 - 0.6 / r

    assert richardson(f(20.0), f(40.0), 20.0, 40.0) == pytest.approx(1.23, rel=1e-14)
    assert richardson(f(10.0), f(40.0), 10.0, 40.0) == pytest.approx(1.23, rel=1e-14)


def test_a_tip_extrapolated_in_r_is_run_at_both_radii_and_filed_as_their_limit(
    tmp_path, monkeypatch
):
    # the LPS grown setup (extrapolate_from): the command runs each variant at 20 and at
    # 40 delta, files the 20 delta run as a check and the entry with the limit; the search
    # itself is replaced by a stand-in that fails at 1.23 - 0.6 / R
    from perifrac.calibration import kfield

    def fake(problem):
        r = problem.radius_horizons
        return kfield.KFieldResult(problem, 1.23 - 0.6 / r, None, 1.1, 100, 1e-3, 0.0)

    monkeypatch.setattr(kfield, "solve", fake)
    out = tmp_path / "table.json"
    argv = ["--model", "lps", "--nu", "0.25", "--tip", "grown", "--out", str(out)]
    assert kfield.main(argv) == 0
    table = json.loads(out.read_text())
    (entry,) = table["entries"]
    (check,) = table["checks"]
    assert (entry["radius_horizons"], check["radius_horizons"]) == (40.0, 20.0)
    assert entry["tip"] == check["tip"] == "grown"
    assert entry["fine"] == 0.0025
    assert entry["factor"] == pytest.approx(1.23, abs=1e-6)
    assert entry["measured"] == {"20": check["factor"], "40": pytest.approx(1.23 - 0.015)}
    assert table["setup"]["grown"]["extrapolate_from"] == 20.0
    # a check at another R is that R's own measurement
    assert kfield.main([*argv, "--radius", "80"]) == 0
    table = json.loads(out.read_text())
    (late,) = [e for e in table["checks"] if e["radius_horizons"] == 80.0]
    assert late["factor"] == pytest.approx(1.23 - 0.6 / 80.0) and "measured" not in late


def test_merge_puts_a_grown_tip_at_its_own_setup_in_the_entries():
    # a table whose grown tips are measured at another R (the LPS table's setup["grown"])
    from perifrac.calibration.kfield import merge

    setup = {"radius_horizons": 20.0, "dx": 0.004, "grown": {"radius_horizons": 40.0}}
    table = {"setup": setup, "entries": [], "checks": []}
    run = {"mode": "I", "dx": 0.004, "model": "lps", "poissons_ratio": 0.25}
    table = merge(table, {**run, "tip": "cut", "radius_horizons": 20.0, "factor": 1.14})
    table = merge(table, {**run, "tip": "grown", "radius_horizons": 40.0, "factor": 1.2})
    table = merge(table, {**run, "tip": "grown", "radius_horizons": 20.0, "factor": 1.19})
    table = merge(table, {**run, "tip": "cut", "radius_horizons": 40.0, "factor": 1.18})
    assert [e["factor"] for e in table["entries"]] == [1.14, 1.2]
    assert [e["factor"] for e in table["checks"]] == [1.19, 1.18]


#: a small K-field problem for the grown tip and the R-curve (R = 10 delta: 14,400 particles)
GROWN_SMALL = {"radius_horizons": 10.0, "dx": 0.004, "coarse": 0.05, "fine": 0.005}


@pytest.mark.parametrize("angle", [0.0, 30.0])
def test_the_rotated_field_is_williams_in_the_cracks_axes(angle):
    """kfield_load at an angle: balanced (no net force or moment), and the pre-crack runs
    from the square's left side to the tip along the angle."""
    from perifrac.calibration.kfield import build, kfield_load

    problem = KFieldProblem(angle=angle, **GROWN_SMALL)
    case, model, _ = build(problem)
    force = kfield_load(problem, model.lattice)
    # balanced: no net force or moment about the centroid
    x = model.lattice.points - model.lattice.points.mean(axis=0)
    scale = np.abs(force).sum()
    assert abs(force.sum(axis=0)).max() <= 1e-12 * scale
    moment = np.sum(x[:, 0] * force[:, 1] - x[:, 1] * force[:, 0])
    assert abs(moment) <= 1e-12 * scale * np.abs(x).max()
    # the crack runs from the left side to the tip along the angle
    p0, p1 = np.asarray(problem.crack_points(-case.geometry.origin[0]))
    assert math.degrees(math.atan2(*(p1 - p0)[::-1])) == pytest.approx(angle)


def test_a_grown_tip_breaks_first_where_its_crack_runs():
    """The K-field problem with a grown tip: the first damage is the critical load (within the
    search's fine step; R = 10 delta), where the cut tip's is 10 % below it."""
    grown = solve(KFieldProblem(tip="grown", **GROWN_SMALL))
    cut = solve(KFieldProblem(**GROWN_SMALL))
    assert grown.growth is not None and grown.growth["bonds"] > 0
    assert grown.critical - grown.first_damage <= GROWN_SMALL["fine"] + 1e-12
    assert cut.first_damage < 0.9 * cut.critical


def test_the_r_curve_of_a_cut_tip_climbs_one_step_to_the_grown_tips_start(tmp_path):
    """perifrac.calibration.kfield --r-curve: the cut tip's first event lies well below its
    teeth, the grown tip's at them (R = 10 delta, 1.5 horizons of growth)."""
    import json

    from perifrac.calibration import kfield

    cut = kfield.r_curve(KFieldProblem(**GROWN_SMALL), horizons=1.5)
    grown = kfield.r_curve(KFieldProblem(tip="grown", **GROWN_SMALL), horizons=1.5)
    for curve in (cut, grown):
        assert np.all(np.diff(curve["events"][:, 0]) >= 0.0)  # the extension only grows
        assert curve["teeth"].shape[0] >= 2
    plateau = cut["teeth"][-1, 1]
    assert cut["arrest"] < 0.9 * plateau
    assert abs(grown["arrest"] / plateau - 1.0) < 0.03
    # the command writes the curves and their figure
    out = tmp_path / "rcurve.json"
    argv = ["--r-curve", str(out), "--kernels", "quartic", "--m", "3", "--radius", "5"]
    assert kfield.main(argv) == 0
    records = json.loads(out.read_text())
    assert [r["problem"]["tip"] for r in records] == ["cut", "grown"]
    assert out.with_suffix(".png").stat().st_size > 0
