"""A run that blows up stops, names the step, keeps the last good state and exits non-zero."""

import json

import yaml

from perifrac.cli import EXIT_RUN_FAILED, main
from tests.conftest import plate_case


def test_runaway_run_stops_with_last_good_state(tmp_path, capsys):
    data = plate_case(
        solver={"type": "explicit", "steps": 400},
        output={"vtk": True, "plots": False, "history_every": 10},
    )
    # 2e4 m/s moves the plate ~9 mm per step (dt = 0.44 us): past its 45 mm diagonal within
    # the first ten-step sample
    data["initial_conditions"] = [{"set": "all", "velocity": [2.0e4, 0.0]}]
    case = tmp_path / "runaway.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    rc = main(["run", str(case), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == EXIT_RUN_FAILED
    assert len(err) == 1 and "diverged at step 10" in err[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert summary["steps"] == 0  # the last good state is the one before the failing chunk
    assert "step 10" in summary["error"]
    assert (out / "series.pvd").exists()
