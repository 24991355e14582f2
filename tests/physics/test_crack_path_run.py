"""Crack paths of a run (issue 32, item 3): the mode I plate of examples/mode1_plate.yaml at
dx = 8 mm (50 x 50 particles, the critical-load search alone, about 4 s), whose crack runs
straight ahead of the notch, at 0 deg (paper Eq. 31 with K_II = 0). Its run writes
crack_path.csv and .vtu, a frame at each accepted load, a zoom of its damage map and two crack
tip gauges; ``perifrac crack`` reads the angle and its sensitivity."""

from __future__ import annotations

import contextlib
import io
import json

import meshio
import numpy as np
import pytest

from perifrac.case import load_case
from perifrac.cli import main
from perifrac.output import crack_path
from perifrac.output.rundir import MANIFEST
from perifrac.run import run_case

EXAMPLE = "examples/mode1_plate.yaml"
TIP = [0.2, 0.2]  # m: the notch tip, the example's pre-crack end (a = 200 mm)
DX = 0.008  # m: coarse, 50 x 50 particles
#: the run's angle is 0 deg at every threshold and radius where a crack is read; a coarse
#: lattice band may step by one row (8 mm) over 48 mm: atan(8 / 48) / 2 ~ 5 deg at most at
#: 2 horizons; measured 0.0 to 1.3 deg
ANGLE_TOLERANCE = 2.0


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("mode1") / "run"
    case = load_case(
        EXAMPLE,
        [
            f"discretization.dx={DX}",
            "solver.post_failure=null",  # the search alone: the crack at the failing load
            "output.frames={each_load: true}",
            "output.zoom=[[0.15, 0.15], [0.3, 0.25]]",
            f"gauges=[{{name: tip, type: crack_tip, from: {TIP}}}, "
            f"{{name: up, type: crack_tip, from: {TIP}, direction: [0.0, 1.0]}}]",
        ],
    )
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        result = run_case(case, out)
    return result, out, err.getvalue()


def test_the_run_writes_its_crack_path_and_names_it(run):
    result, out, _ = run
    manifest = json.loads((out / MANIFEST).read_text())["files"]
    for name in (crack_path.CSV_NAME, crack_path.VTK_NAME, "damage_zoom1.png"):
        assert manifest[name] is not None and (out / name).is_file()
    (crack,) = crack_path.read_csv(out / crack_path.CSV_NAME)
    assert np.linalg.norm(crack.start - TIP) <= 2.0 * DX  # from the notch tip
    heading = crack.main.tip - crack.start
    assert abs(np.degrees(np.arctan2(heading[1], heading[0]))) < 10.0  # ahead of the notch
    mesh = meshio.read(out / crack_path.VTK_NAME)
    assert mesh.cells_dict["line"].shape[0] == crack.main.points.shape[0] - 1
    (summary,) = result.summary["crack_path"]["cracks"]
    assert np.isclose(summary["length"], crack.length, rtol=1e-12)


def test_a_search_writes_a_frame_at_each_accepted_load(run):
    result, out, _ = run
    frames = sorted(p.name for p in (out / "vtk").iterdir())
    rows = len(result.history["step"])  # a row at lambda = 0, at each load, at the failure
    assert len(frames) == rows > 3  # a frame at each (vtk_frames alone: 2 for the search)
    manifest = json.loads((out / MANIFEST).read_text())["files"]
    assert all(f"vtk/{f}" in manifest for f in frames)


def test_the_followed_gauge_reads_the_crack_and_a_wrong_guess_is_warned(run):
    result, out, err = run
    last = meshio.read(out / "vtk" / sorted(p.name for p in (out / "vtk").iterdir())[-1])
    cracked = last.points[last.point_data["damage"] >= crack_path.CRACK_DAMAGE, :2]
    reach = float(np.linalg.norm(cracked - TIP, axis=1).max())
    assert result.history["gauge:tip"][-1] == pytest.approx(reach, rel=1e-12)
    # the crack runs along x: the "up" gauge reads its band's half-width; warned once
    assert result.history["gauge:up"][-1] <= DX
    assert err.count("perifrac: warning: gauge 'up' (crack_tip)") == 1
    assert "gauge 'tip'" not in err


def test_crack_reads_the_angle_and_its_spread(run, capsys):
    _, out, _ = run
    capsys.readouterr()
    assert main(["crack", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    (crack,) = rep["cracks"]
    at = rep["at"]  # 1, 2 and 4 horizons
    first = at.index(min(at))
    read = 0
    for row in crack["sensitivity"]:
        for values in row["direction"].values():
            if values[first] is not None:
                assert abs(values[first]) <= ANGLE_TOLERANCE
                read += 1
    assert read >= 6  # thresholds 0.25 and 0.35 at every radius (0.5: none at this dx)
    assert crack["spread"][first] <= 2.0 * ANGLE_TOLERANCE
    assert main(["crack", str(out), "--from", "0.2,0.2"]) == 0
    text = capsys.readouterr().out
    assert "crack 0: length" in text and "spread" in text
