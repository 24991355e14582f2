"""A static case the pins would hold is refused; load_curve.png is right or absent."""

import json

import numpy as np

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


def _captured(monkeypatch):
    """The arguments of every load_curve.png drawn, as (x, y, x label, y label)."""
    from perifrac.output import plots

    seen = []
    real = plots.plot_load_curve

    def capture(path, load, probe, probe_label, load_label, title, reference=None):
        seen.append((probe, load, probe_label, load_label))
        real(path, load, probe, probe_label, load_label, title, reference)

    monkeypatch.setattr(plots, "plot_load_curve", capture)
    return seen


def _plate_pulled_in_x():
    # the plate pulled in x: a traction on the right side, the left side clamped
    data = plate_case(solver={"type": "static", "increments": 3})
    data["sets"] = {"clamp": {"boundary": "left"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "clamp", "ux": 0.0, "uy": 0.0, "scale": "none"},
        {"type": "traction", "boundary": "right", "traction": [1.0e6, 0.0]},
    ]
    data["probes"] = [{"name": "end", "point": [0.04, 0.01]}]
    data["output"] = {"vtk": False, "plots": True}
    return data


def test_a_plate_pulled_in_x_plots_its_force_against_ux(tmp_path, monkeypatch):
    seen = _captured(monkeypatch)
    run_case(from_mapping(_plate_pulled_in_x()), tmp_path / "plate")
    (x, y, xlabel, ylabel) = seen[0]
    assert xlabel == "end ux (m)" and ylabel == "applied force Fx (N)"
    # 1 MPa on the 20 mm side (t = 1 m): 20 kN at lambda = 1, in 3 increments
    assert np.allclose(y, [0.0, 2.0e4 / 3, 4.0e4 / 3, 2.0e4], rtol=1e-12)
    assert np.all(np.diff(x) > 0.0)


def _three_point_bend():
    # a beam on two supports, pushed down at mid-span by a prescribed displacement
    data = plate_case(solver={"type": "static", "increments": 3})
    data["geometry"] = {"size": [0.08, 0.02]}
    data["sets"] = {
        "left": {"box": {"lower": [0.0, 0.0], "upper": [0.004, 0.002]}},
        "right": {"box": {"lower": [0.076, 0.0], "upper": [0.08, 0.002]}},
        "roller": {"box": {"lower": [0.036, 0.018], "upper": [0.044, 0.02]}},
    }
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
        {"type": "displacement", "set": "right", "uy": 0.0, "scale": "none"},
        {"type": "displacement", "set": "roller", "uy": -1.0e-6},
    ]
    mouth = [[0.039, 0.001], [0.041, 0.001]]  # m: across mid-span on the bottom fibre
    data["gauges"] = [{"name": "cmod", "type": "distance", "points": mouth}]
    data["output"] = {"vtk": False, "plots": True}
    return data


def test_a_displacement_driven_bend_plots_its_reaction_against_the_drive(tmp_path, monkeypatch):
    seen = _captured(monkeypatch)
    run_case(from_mapping(_three_point_bend()), tmp_path / "bend")
    (x, y, xlabel, ylabel) = seen[0]
    assert xlabel == "roller: prescribed -uy (m)" and ylabel == "reaction on roller, -Fy (N)"
    assert np.allclose(x, [0.0, 1.0e-6 / 3, 2.0e-6 / 3, 1.0e-6], rtol=1e-12)
    # elastic: the reaction grows in proportion to the drive (no noise), up to the model's
    # nonlinearity of the order of the strain (the bond stretch and the current-length
    # partial volumes, Eq. 21): 1 um over the 20 mm depth is 5e-5, so within 1e-4
    assert y[-1] > 0.0 and np.allclose(y[1:] / x[1:], y[-1] / x[-1], rtol=1e-4)


def test_a_chosen_pair_plots_the_gauge(tmp_path, monkeypatch):
    seen = _captured(monkeypatch)
    data = _three_point_bend()
    data["output"]["load_curve"] = {"x": "cmod", "y": "reaction_roller_y"}
    run_case(from_mapping(data), tmp_path / "bend")
    (x, _, xlabel, ylabel) = seen[0]
    assert xlabel == "cmod (m)" and ylabel == "reaction roller y (N)"
    assert x[-1] > 0.0  # the bottom fibre opens under the roller


def test_a_chosen_pair_must_name_columns(tmp_path, capsys):
    data = _three_point_bend()
    data["output"]["load_curve"] = {"x": "cmd", "y": "reaction_roller_y"}
    path = tmp_path / "bend.yaml"
    path.write_text(json.dumps(data))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "output.load_curve.x" in err and "'cmd'" in err
    assert not (tmp_path / "out").exists()


def test_a_velocity_driven_bar_plots_its_reaction_against_v_t(tmp_path, monkeypatch):
    seen = _captured(monkeypatch)
    data = plate_case(solver={"type": "explicit", "steps": 200})
    data["sets"] = {"clamp": {"boundary": "left"}, "end": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "clamp", "ux": 0.0, "uy": 0.0, "scale": "none"},
        {"type": "velocity", "set": "end", "vx": 0.1},
    ]
    data["output"] = {"vtk": False, "plots": True, "history_every": 50}
    result = run_case(from_mapping(data), tmp_path / "bar")
    (x, _, xlabel, _) = seen[0]
    assert xlabel == "end: prescribed ux (m)"
    assert np.allclose(x, 0.1 * result.history["time"], rtol=1e-12, atol=0.0)
