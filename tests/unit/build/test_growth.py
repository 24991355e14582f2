"""Grown pre-crack tips (perifrac.build.growth): the linear stage, its state, its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import plate_case

#: the edge-cracked plate's traction, Pa per unit load factor (the load factor reads in MPa)
TRACTION = 1.0e6


def edge_plate(dimension: str = "plane_stress", **crack) -> dict:
    """A 60 x 40 mm plate (x 8 mm in 3D) at dx = 2 mm with a 30 mm edge crack at mid-height,
    pulled on its top and bottom: mode I, symmetric about the crack."""
    three = dimension == "3d"
    data = plate_case(dimension)
    data["geometry"]["size"] = [0.06, 0.04, 0.008] if three else [0.06, 0.04]
    points = (
        [[0.0, 0.02, 0.0], [0.03, 0.02, 0.0], [0.0, 0.02, 0.008]]
        if three
        else [[0.0, 0.02], [0.03, 0.02]]
    )
    data["geometry"]["cracks"] = [{"points": points, "tip": "grown", **crack}]
    # 3D: s0 from G0 by Eq. (13)'s 3D counterpart (paper is 2D only)
    data["material"]["critical_stretch"] = {"source": "energy" if three else "paper"}
    pull = [0.0, TRACTION] + ([0.0] if three else [])
    push = [0.0, -TRACTION] + ([0.0] if three else [])
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": pull},
        {"type": "traction", "boundary": "bottom", "traction": push},
    ]
    # fine: 0.1 % of the plate's critical load factor, about 1.8 (measured)
    data["solver"] = {"type": "static", "load_control": {"coarse": 0.1, "fine": 0.002, "max": 5}}
    return data


def _crossing(model, crack):
    from perifrac.geometry.cracks import Crack

    x = model.lattice.points
    rows, cols = model.bonds.rows(), model.bonds.arrays.indices
    return Crack(crack).cuts(x[rows], x[cols])


def test_grown_bonds_lie_across_the_grown_part_and_hold_its_length(build):
    model = build(edge_plate())
    (g,) = model.growth
    broken = model.bonds.state0 == 0
    grown_part = ((0.03 - g.length, 0.02), (0.03 + model.horizon + 0.002, 0.02))
    assert broken.any()
    # every broken entry crosses the crack's line over the grown part or just past the tip
    assert np.all(_crossing(model, grown_part)[broken])
    # both entries of each bond break together
    assert np.count_nonzero(broken) == 2 * g.bonds
    # the grown length: within dx of the asked one (the arrest state nearest it)
    assert abs(g.grown - g.length) <= model.lattice.dx
    # default growth: two horizons (perifrac.build.cracks.GROWTH_HORIZONS)
    assert g.length == pytest.approx(2.0 * model.horizon)


def test_a_cut_tip_breaks_nothing_and_grows_nothing(build):
    data = edge_plate()
    data["geometry"]["cracks"][0]["tip"] = "cut"
    model = build(data)
    assert model.growth == ()
    assert not np.any(model.bonds.state0 == 0)


def test_the_restricted_inverse_is_the_dense_one():
    """(I - G D)^{-1} kept by Woodbury updates equals the dense inverse after many events."""
    from perifrac.build.cracks import case_cracks
    from perifrac.build.growth import LinearStage
    from perifrac.case import from_mapping
    from perifrac.run import prepare

    case = from_mapping(edge_plate())
    model, _ = prepare(case, grow=False)
    stage = LinearStage(model, case_cracks(case, model.lattice)[1])
    entries = stage.candidates[0]
    for _ in range(12):
        lam = np.where(stage.broken[entries], np.inf, stage._loads(entries))
        stage._break(entries[lam <= lam.min() * 1.000001])
    dense = np.linalg.inv(np.eye(stage.p) - stage.g @ stage.dmat)
    assert np.abs(stage.m - dense).max() <= 1e-12 * np.abs(dense).max()


def test_the_restricted_solve_is_the_whole_bodys():
    """The stretches of the linear stage at the grown state equal a whole-body linear solve's
    with those bonds broken (the static solver's factor of that body)."""
    from perifrac.build.cracks import case_cracks
    from perifrac.build.growth import LinearStage
    from perifrac.case import from_mapping
    from perifrac.run import prepare
    from perifrac.solvers.static import StaticSolve

    case = from_mapping(edge_plate())
    model, dt = prepare(case, grow=False)
    stage = LinearStage(model, case_cracks(case, model.lattice)[1])
    entries = stage.candidates[0]
    lam = stage._loads(entries)
    first = entries[np.argsort(lam)[:8]]
    stage._break(first)
    ours = stage._loads(entries)
    # the same body, solved whole
    model.bonds.state0[first] = 0
    solver = StaticSolve(model)
    state = StaticSolve.init(model, dt)
    r, _, _ = solver._residual(state, 1.0)
    u = state.u.reshape(-1).copy()
    u[solver.free] += solver._solve(state, r[solver.free], 1e-12)
    u = u.reshape(model.n, 2)
    x, rows, cols = model.lattice.points, model.bonds.rows(), model.bonds.arrays.indices
    xi = x[cols[entries]] - x[rows[entries]]
    s = np.sum(xi * (u[cols[entries]] - u[rows[entries]]), axis=1) / np.sum(xi * xi, axis=1)
    open_ = ~np.isin(entries, first) & (s > 0)
    whole = model.material.damage.s0 / s[open_]
    # the whole-body residual is of the current configuration: second order in the strain
    np.testing.assert_allclose(ours[open_], whole, rtol=1e-6)


def test_a_grown_tip_starts_to_break_at_the_load_it_needs_to_run(build):
    """The static critical-load search on the grown plate: its first damage is the linear
    stage's arrest load, and the crack runs within 2 % of it (the fine step is 0.1 %)."""
    from perifrac.case import from_mapping
    from perifrac.run import prepare, run_case

    case = from_mapping(edge_plate())
    model, dt = prepare(case)
    (g,) = model.growth
    cl = run_case(case, None, prepared=(model, dt)).summary["critical_load"]
    first, critical = cl["first_damage"] / TRACTION, cl["value"] / TRACTION
    # the search solves the nonlinear body (the stretch of Eq. 4 on the current positions):
    # its first break lies 0.66 % above the linear stage's on this plate (measured: 1.888
    # against 1.8756; 0.2 % on the K-field problem), bounded here at 1 %
    assert g.arrest_load <= first <= 1.01 * g.arrest_load
    assert critical <= 1.02 * first


def test_a_cut_tip_of_the_same_plate_starts_far_below_its_failing_load():
    """The reason for grown tips, on the same plate: a cut tip breaks first well below its
    critical load (the K-field problem's 1.142 against 1.312)."""
    from perifrac.case import from_mapping
    from perifrac.run import run_case

    data = edge_plate()
    data["geometry"]["cracks"][0]["tip"] = "cut"
    cl = run_case(from_mapping(data), None).summary["critical_load"]
    assert cl["first_damage"] < 0.95 * cl["value"]


def test_a_straight_front_grows_across_the_thickness_in_3d():
    """3D, a front through the 8 mm plate's thickness: the grown bonds cross the crack's
    plane over the grown part, every layer of the front has some, the length is within dx,
    and the grown plate starts to break where the linear stage says and runs at once."""
    from perifrac.case import from_mapping
    from perifrac.run import prepare, run_case

    case = from_mapping(edge_plate("3d"))
    model, dt = prepare(case)
    (g,) = model.growth
    broken = model.bonds.state0 == 0
    plane = ((0.03 - g.length, 0.02, 0.0), (0.03 + model.horizon + 0.002, 0.02, 0.0))
    plane += ((0.03 - g.length, 0.02, 0.008),)
    assert broken.any() and np.all(_crossing(model, plane)[broken])
    x, rows = model.lattice.points, model.bonds.rows()
    layers = np.unique(np.round(x[rows[broken], 2] / model.lattice.dx - 0.5))
    assert layers.size == 4  # 8 mm at dx = 2 mm
    assert abs(g.grown - g.length) <= model.lattice.dx
    cl = run_case(case, None, prepared=(model, dt)).summary["critical_load"]
    first, critical = cl["first_damage"] / TRACTION, cl["value"] / TRACTION
    assert g.arrest_load <= first <= 1.01 * g.arrest_load  # as in 2D (the nonlinear search)
    assert critical <= 1.02 * first


def test_growth_is_one_line_where_it_cannot_be_grown(build):
    from perifrac.errors import CaseError

    with pytest.raises(CaseError, match="shorter than the crack") as exc:
        build(edge_plate(growth=0.04))
    assert exc.value.key == "geometry.cracks[0].growth"


def test_growth_without_a_grown_tip_is_refused(build):
    from perifrac.errors import CaseError

    data = edge_plate(growth=0.01)
    data["geometry"]["cracks"][0]["tip"] = "cut"
    with pytest.raises(CaseError, match="tip: grown"):
        build(data)


def test_an_lps_tip_grows_on_the_whole_body_and_starts_at_its_arrest_load():
    """LPS (nu = 0.25): its stiffness is not a sum over bonds, so each event is a whole-body
    solve (WholeStage). The plate's search then starts to break at the stage's arrest load
    (measured 1.528 against 1.5262: the nonlinear body, as in bond-based), and its crack runs
    at 1.562, 2.2 % above: an LPS grown tip starts below where it runs, by up to the K-field
    problem's gap (nu = 1/3, R = 40 delta: 1.1475 against 1.215, 5.9 %; docs/verification.md,
    "LPS with grown tips"), where the bond-based one starts within 2 %."""
    from perifrac.case import from_mapping
    from perifrac.run import prepare, run_case

    data = edge_plate()
    data["material"].update(model="lps", poissons_ratio=0.25)
    case = from_mapping(data)
    model, dt = prepare(case)
    (g,) = model.growth
    assert g.bonds > 0 and abs(g.grown - g.length) <= model.lattice.dx
    assert g.unknowns > 1000  # every free unknown of the 600-particle plate: solved whole
    cl = run_case(case, None, prepared=(model, dt)).summary["critical_load"]
    first, critical = cl["first_damage"] / TRACTION, cl["value"] / TRACTION
    assert g.arrest_load <= first <= 1.01 * g.arrest_load
    assert first <= critical <= (1.215 / 1.1475) * first


def test_a_calibrated_lps_s0_with_grown_tips_takes_the_grown_factor(build):
    """The LPS table's grown rows: a grown tip with the calibrated LPS s0 takes the energy s0
    over the grown tip's factor, and a mix of cut and grown tips is refused (one s0)."""
    from perifrac.errors import CaseError
    from perifrac.material.lps_toughness import lps_toughness_factor

    data = edge_plate()
    data["material"].update(model="lps", poissons_ratio=1.0 / 3.0)
    data["material"]["critical_stretch"] = {"source": "calibrated"}
    calibrated = build(data).material.critical_stretch
    data["material"]["critical_stretch"] = {"source": "energy"}
    energy = build(data).material.critical_stretch
    args = ("plane_stress", 1.0 / 3.0, "constant", "isotropic", 3.0, "paper-current")
    assert energy / calibrated == pytest.approx(lps_toughness_factor(*args, "grown"), rel=1e-12)
    assert lps_toughness_factor(*args, "grown") != lps_toughness_factor(*args, "cut")
    data["material"]["critical_stretch"] = {"source": "calibrated"}
    data["geometry"]["cracks"].append({"points": [[0.06, 0.01], [0.05, 0.01]]})
    with pytest.raises(CaseError, match="the same") as exc:
        build(data)
    assert exc.value.key == "material.critical_stretch.source"


def test_info_names_the_grown_tips_factor(tmp_path, capsys):
    import yaml

    from perifrac.cli import main
    from perifrac.material.lps_toughness import lps_toughness_factor

    data = edge_plate()
    data["material"].update(model="lps", poissons_ratio=1.0 / 3.0)
    data["material"]["critical_stretch"] = {"source": "calibrated"}
    case = tmp_path / "edge.yaml"
    case.write_text(yaml.safe_dump(data))
    assert main(["info", str(case)]) == 0
    args = ("plane_stress", 1.0 / 3.0, "constant", "isotropic", 3.0, "paper-current")
    factor = lps_toughness_factor(*args, "grown")
    out = capsys.readouterr().out
    assert f"toughness factor {factor:.4g}) (the table's grown-tip factor)" in out


def test_the_summary_and_the_cli_report_the_growth(tmp_path, capsys):
    import json

    import yaml

    from perifrac.cli import main

    case = tmp_path / "edge.yaml"
    data = edge_plate()
    data["solver"]["load_control"]["max"] = 0.2  # no failure: the report is what is tested
    case.write_text(yaml.safe_dump(data))
    assert main(["run", str(case), "--out", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out
    assert "crack 0 grown" in out
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    (g,) = summary["grown_tips"]
    assert g["bonds"] > 0 and g["events"] >= g["bonds"] // 2
    assert summary["broken_bonds"] == g["bonds"]  # nothing else broke at 0.2


def test_a_load_that_does_not_open_the_crack_is_one_line(build):
    """Compression across the crack (the plate pushed on its top and bottom): no bond across
    the crack is stretched, and the growth says why in one line."""
    from perifrac.errors import CaseError

    data = edge_plate()
    for bc in data["boundary_conditions"]:
        bc["traction"] = [-v for v in bc["traction"]]
    with pytest.raises(CaseError, match="do not open this crack") as exc:
        build(data)
    assert exc.value.key == "geometry.cracks[0].tip"
