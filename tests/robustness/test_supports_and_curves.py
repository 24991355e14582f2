"""A static case the pins would hold is refused; load_curve.png is right or absent."""

import json

from perifrac.case import from_mapping
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.run import run_case
from tests.conftest import EXAMPLE, plate_case
from tests.robustness.conftest import DAMPED, notched_bar

COARSE = ["--set", "discretization.dx=0.02", "--quiet"]  # the cantilever at 20 mm: 600 particles


def _run(tmp_path, *sets, name="run"):
    out = tmp_path / name
    args = ["run", EXAMPLE, "--out", str(out), *COARSE]
    for s in sets:
        args += ["--set", s]
    return main(args), out


def test_a_static_case_without_its_clamp_is_refused_and_writes_nothing(tmp_path, capsys):
    # the clamp removed: only the rigid-body pins would hold the 1 kN tip load
    code, out = _run(
        tmp_path, "boundary_conditions=[{type: force, set: tip_layer, total: [0, -1000]}]"
    )
    assert code == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("perifrac: error: boundary_conditions:")
    assert "-1000" in err and "pins" in err
    assert not out.exists()


def test_a_clamp_that_leaves_the_loaded_motion_free_is_refused(tmp_path, capsys):
    # ux held, uy free: the downward tip load moves the beam rigidly in y
    code, out = _run(tmp_path, "boundary_conditions[0].uy=null")
    assert code == EXIT_BAD_INPUT and not out.exists()
    assert "boundary_conditions" in capsys.readouterr().err


def test_a_support_that_holds_the_loaded_motions_runs(tmp_path):
    # uy held on the clamp columns holds y and the rotation; x is free, but no load works on it
    code, out = _run(tmp_path, "boundary_conditions[0].ux=null")
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["solver_info"]["pinned_dofs"] == 1  # x translation, pinned at one particle
    assert s["solver_info"]["pin_reaction"] < 1e-6  # no load on it: round-off only


def _balanced_plate():
    # a free plate pulled up on top and down at the bottom (the paper's mode I plates)
    data = plate_case(solver={"type": "static", "increments": 2})
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": [0.0, 1.0e6]},
        {"type": "traction", "boundary": "bottom", "traction": [0.0, -1.0e6]},
    ]
    data["probes"] = [{"name": "top", "point": [0.02, 0.02]}]
    data["output"] = {"vtk": False, "plots": True}
    return data


def test_the_balanced_plate_has_no_load_curve_and_says_why(tmp_path):
    out = tmp_path / "plate"
    result = run_case(from_mapping(_balanced_plate()), out)
    assert result.summary["status"] == "completed"
    assert result.summary["solver_info"]["pinned_dofs"] == 3  # 3-2-1 in 2D
    assert not (out / "load_curve.png").exists()
    s = json.loads((out / "summary.json").read_text())
    assert "balance" in s["load_curve"]


def test_a_displacement_driven_bar_plots_its_reaction(tmp_path):
    data = notched_bar(DAMPED)
    data["output"] = {"vtk": False, "plots": True}
    data["probes"] = [{"name": "mid", "point": [0.025, 0.01]}]
    out = tmp_path / "bar"
    result = run_case(from_mapping(data), out)
    assert (out / "load_curve.png").is_file()
    assert "load_curve" not in result.summary
    # the curve's data: the right end's reaction grows with its prescribed ux (2e-5 m per unit)
    rows = (out / "history.csv").read_text().splitlines()
    col = rows[0].split(",").index("reaction_right_end_x")
    values = [float(r.split(",")[col]) for r in rows[1:]]
    assert values[-1] > 0.0 and values == sorted(values)


def test_the_cantilever_plots_its_tip_and_without_a_probe_says_why(tmp_path):
    code, out = _run(tmp_path, "solver.increments=2")
    assert code == 0 and (out / "load_curve.png").is_file()
    code, out = _run(tmp_path, "solver.increments=2", "probes=[]", "compare=[]", name="b")
    assert code == 0 and not (out / "load_curve.png").exists()
    assert "probe" in json.loads((out / "summary.json").read_text())["load_curve"]
