"""Crack paths as data (issue 32, item 3): polylines from synthetic damage fields of known
geometry, their files, the crack-tip gauge that follows a crack, and the refusals of
``perifrac crack`` and of the output keys."""

from __future__ import annotations

import json
import math

import meshio
import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.cli import main
from perifrac.errors import CaseError
from perifrac.gauges import Gauges
from perifrac.output import crack_path, overlay
from perifrac.output.rundir import MANIFEST, RunDir
from perifrac.run import prepare
from perifrac.verify import crack_paths
from tests.conftest import plate_case
from tests.robustness.conftest import notched_bar
from tests.unit.verify.test_crack_paths import (
    BRANCH_ANGLE,
    CENTRE,
    DX,
    FORK,
    HORIZON,
    SIDE,
    TIP,
    cut_damage,
    ray,
    y_damage,
)

#: cracked particles lie within 0.7 dx of a cut (the threshold's distance, module docstring of
#: perifrac.output.crack_path), so a band's ends reach up to 0.7 dx past each end of its cut
BAND_END = 0.7 * DX
#: a local direction fitted over two horizons or more on a straight band: the lattice's
#: staircase moves it by under 0.8 deg (measured on the -70 deg cut: -70.77 to -69.71)
FIT_TOLERANCE = 1.5


@pytest.fixture(scope="module")
def points() -> np.ndarray:
    """Cell centres of the SIDE x SIDE plate at DX, shape (n, 2), m."""
    centres = (np.arange(round(SIDE / DX)) + 0.5) * DX
    x, y = np.meshgrid(centres, centres, indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()])


def test_the_thresholds_and_the_angle_are_one_public_module():
    assert overlay.CRACK_DAMAGE == crack_path.CRACK_DAMAGE == crack_paths.DAMAGE_THRESHOLD
    assert crack_paths.crack_angle is crack_path.crack_angle
    assert crack_paths.clusters is crack_path.clusters


def test_a_straight_cut_is_one_polyline_at_zero_degrees(points):
    length = 0.06  # m: 30 DX from the notch tip along +x
    damage = cut_damage(points, [ray(TIP, 0.0, length)])
    for threshold in (0.25, 0.35):
        (crack,) = crack_path.extract(points, damage, DX, HORIZON, threshold, starts=TIP[None])
        assert len(crack.paths) == 1  # the band's two rows make no branch
        assert np.linalg.norm(crack.start - TIP) <= DX  # from the tip's nearest particles
        assert abs(crack.length - length) <= 2.0 * BAND_END
        for s in (2.0 * HORIZON, 5.0 * HORIZON):
            for r in crack_path.RADII:
                # the band is symmetric about its line: its principal axis is +x exactly
                assert abs(crack_path.direction(crack.main, points, s, r * HORIZON)) < 1e-9
            assert abs(crack_path.secant(crack.main, s)) < 1e-9
    # no particle of a clean cut between two rows reaches 0.5 (they have 0.39)
    assert crack_path.extract(points, damage, DX, HORIZON, 0.5, starts=TIP[None]) == []


@pytest.mark.parametrize("angle", [-70.0, 30.0])
def test_a_kinked_cut_reads_its_angle(points, angle):
    damage = cut_damage(points, [ray(TIP, angle, 0.06)])
    (crack,) = crack_path.extract(points, damage, DX, HORIZON, starts=TIP[None])
    assert len(crack.paths) == 1
    for s in (2.0 * HORIZON, 5.0 * HORIZON):
        for r in (2.0, 3.0):
            got = crack_path.direction(crack.main, points, s, r * HORIZON)
            assert abs(got - angle) <= FIT_TOLERANCE


def test_a_y_crack_gives_its_stem_and_branch_as_two_polylines(points):
    start = np.array([0.0, CENTRE])  # the stem starts at the left edge
    (crack,) = crack_path.extract(points, y_damage(points), DX, HORIZON, starts=start[None])
    assert len(crack.paths) == 2
    main, branch = crack.paths
    # a branch from FORK at 30 deg leaves the plate by its right edge: (SIDE - FORK_x) / cos 30
    arm = (SIDE - FORK[0]) / math.cos(math.radians(BRANCH_ANGLE))
    assert abs(main.length - (FORK[0] + arm)) <= 2.0 * BAND_END + DX  # + the stem's edge row
    assert abs(branch.length - arm) <= 2.0 * BAND_END + DX
    # the branch's distances run on from the stem's at the fork
    assert abs(branch.distance[0] - FORK[0]) <= 2.0 * DX
    assert branch.parent == 0
    # past the fork, one path runs along each arm: +-30 deg, fitted over two horizons
    past = branch.distance[0] + 3.0 * HORIZON
    arms = sorted(crack_path.direction(p, points, past, 2.0 * HORIZON) for p in (main, branch))
    assert np.allclose(arms, [-BRANCH_ANGLE, BRANCH_ANGLE], atol=FIT_TOLERANCE)
    assert crack_path.direction(main, points, 0.5 * FORK[0], 2.0 * HORIZON) == 0.0  # the stem
    tips = sorted(round(t[1] / DX) for t in crack.tips)
    ends = CENTRE + np.array([-1.0, 1.0]) * (SIDE - FORK[0]) * math.tan(math.radians(30.0))
    assert np.allclose(np.array(tips) * DX, ends, atol=2.0 * DX)


def test_a_crack_through_a_3d_plate_is_read_on_its_mid_plane():
    centres = (np.arange(40) + 0.5) * DX
    layers = (np.arange(3) + 0.5) * DX
    x, y, z = np.meshgrid(centres, centres, layers, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    tip = np.array([0.02, 0.04, 0.0])
    damage = cut_damage(pts[:, :2], [ray(tip[:2], 0.0, 0.03)])
    (crack,) = crack_path.extract(pts, damage, DX, HORIZON, starts=tip[None])
    assert crack.main.points.shape[1] == 3
    assert np.all(crack.main.points[:, 2] == layers[1])  # the middle layer
    assert abs(crack.length - 0.03) <= 2.0 * BAND_END


def test_the_files_hold_the_polylines_and_are_in_the_manifest(points, tmp_path):
    cracks = crack_path.extract(points, y_damage(points), DX, HORIZON, starts=TIP[None])
    run = RunDir.claim(tmp_path / "run")
    try:
        names = crack_path.write_files(run, cracks, 2)
    finally:
        run.close()
    manifest = json.loads((tmp_path / "run" / MANIFEST).read_text())["files"]
    assert all(manifest[n] is not None for n in names)  # named, with a fingerprint
    back = crack_path.read_csv(tmp_path / "run" / crack_path.CSV_NAME)
    assert [len(c.paths) for c in back] == [len(c.paths) for c in cracks]
    for c, b in zip(cracks, back, strict=True):
        for p, q in zip(c.paths, b.paths, strict=True):
            assert np.array_equal(p.points, q.points)  # repr: the same bits
            assert np.array_equal(p.distance, q.distance)
    mesh = meshio.read(tmp_path / "run" / crack_path.VTK_NAME)
    segments = sum(p.points.shape[0] - 1 for c in cracks for p in c.paths)
    assert mesh.cells_dict["line"].shape == (segments, 2)
    assert set(mesh.cell_data) == {"crack", "branch"}
    assert mesh.point_data["distance"].size == sum(
        p.points.shape[0] for c in cracks for p in c.paths
    )


def test_no_crack_writes_the_csv_header_alone(points, tmp_path):
    assert crack_path.extract(points, np.zeros(points.shape[0]), DX, HORIZON) == []
    run = RunDir.claim(tmp_path / "run")
    try:
        assert crack_path.write_files(run, [], 2) == [crack_path.CSV_NAME]
    finally:
        run.close()
    text = (tmp_path / "run" / crack_path.CSV_NAME).read_text()
    assert text == "crack,branch,point,x,y,distance\n"
    assert not (tmp_path / "run" / crack_path.VTK_NAME).exists()


# -- the crack-tip gauge --------------------------------------------------------------------------
NOTCH_TIP = [0.05, 0.01]  # m: the notched bar's notch tip (tests/robustness/conftest.py)


def _bar_gauges(build, gauges):
    data = notched_bar({"type": "static", "increments": 1})
    data["gauges"] = gauges
    return Gauges(build(data))


def test_a_crack_tip_gauge_without_a_direction_follows_the_crack(build):
    gauges = _bar_gauges(build, [{"name": "tip", "type": "crack_tip", "from": NOTCH_TIP}])
    m = gauges.model
    pts = m.lattice.points
    u = np.zeros_like(pts)
    dmg = np.zeros(m.n)
    assert gauges.read(u, u, dmg)["gauge:tip"] == 0.0
    # a kinked crack: down 4 mm from the notch tip, then along +x 20 mm
    down = (np.abs(pts[:, 0] - 0.051) < 1e-9) & (pts[:, 1] > 0.005) & (pts[:, 1] < 0.01)
    along = (np.abs(pts[:, 1] - 0.005) < 1e-9) & (pts[:, 0] > 0.05) & (pts[:, 0] < 0.072)
    dmg[down | along] = 0.5
    far = pts[down | along]
    want = float(np.linalg.norm(far - NOTCH_TIP, axis=1).max())
    assert gauges.read(u, u, dmg)["gauge:tip"] == want
    # damage away from the crack (an edge torn by a support) is not the crack's
    dmg[(np.abs(pts[:, 1] - 0.001) < 1e-9) & (pts[:, 0] < 0.01)] = 0.6
    assert gauges.read(u, u, dmg)["gauge:tip"] == want


def test_a_wrong_direction_is_warned_about_once(build):
    spec = {"name": "tip", "type": "crack_tip", "from": NOTCH_TIP, "direction": [1.0, 0.0]}
    gauges = _bar_gauges(build, [spec])
    seen = []
    gauges.warn = seen.append
    pts = gauges.model.lattice.points
    u = np.zeros_like(pts)
    dmg = np.zeros(gauges.model.n)
    dmg[(np.abs(pts[:, 0] - 0.051) < 1e-9) & (pts[:, 1] < 0.01)] = 0.5  # straight down
    for _ in range(3):
        reading = gauges.read(u, u, dmg)["gauge:tip"]
    assert len(seen) == 1 and "'tip'" in seen[0] and "leave out direction" in seen[0]
    assert np.isclose(reading, 0.001)  # the projection the old gauge read in silence
    # along the crack's own direction: no warning
    gauges = _bar_gauges(build, [dict(spec, direction=[0.0, -1.0])])
    gauges.warn = seen.append
    assert np.isclose(gauges.read(u, u, dmg)["gauge:tip"], 0.01 - 0.001)  # to y = 1 mm
    assert len(seen) == 1


# -- refusals -------------------------------------------------------------------------------------
def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("perifrac: error: ")
    return err


def test_crack_refuses_what_is_not_a_run_directory(tmp_path, capsys):
    assert main(["crack", str(tmp_path / "missing")]) == 2
    assert "RUN_DIR" in _one_line(capsys)
    assert main(["crack", str(tmp_path)]) == 2  # no summary.json
    assert "summary.json" in _one_line(capsys)
    (tmp_path / "summary.json").write_text(json.dumps({"dx": 0.002, "horizon": 0.006}))
    assert main(["crack", str(tmp_path)]) == 2  # no frames, no crack_path.csv
    assert "no frames" in _one_line(capsys)
    assert list(p.name for p in tmp_path.iterdir()) == ["summary.json"]  # nothing written


def test_crack_refuses_a_bad_from_or_at(tmp_path, capsys):
    (tmp_path / "summary.json").write_text(json.dumps({"dx": 0.002, "horizon": 0.006}))
    (tmp_path / crack_path.CSV_NAME).write_text("crack,branch,point,x,y,distance\n")
    for args, key in ((["--from", "1"], "--from"), (["--from", "a,b"], "--from"),
                      (["--at", "0.01,-1"], "--at"), (["--at", "x"], "--at")):  # fmt: skip
        assert main(["crack", str(tmp_path), *args]) == 2
        assert key in _one_line(capsys)
    assert main(["crack", str(tmp_path), "--json"]) == 0  # a csv alone: read, no crack
    assert json.loads(capsys.readouterr().out)["cracks"] == []


@pytest.mark.parametrize(
    ("output", "key"),
    [
        ({"zoom": [[0.03, 0.0], [0.01, 0.02]]}, "output.zoom"),  # corners swapped
        ({"zoom": [[0.0, 0.0], [0.01, 0.01, 0.01]]}, "output.zoom"),  # a 3D corner
        ({"frames": {}}, "output.frames"),
        ({"frames": {"broken_bonds": 0}}, "output.frames.broken_bonds"),
        ({"frames": {"each": "load"}}, "output.frames"),
    ],
)
def test_bad_frames_and_zoom_are_refused_on_one_line(output, key):
    data = plate_case()
    data["output"] = output
    with pytest.raises(CaseError) as err:
        from_mapping(data)
    assert "\n" not in str(err.value) and key in str(err.value)


@pytest.mark.parametrize(
    ("output", "key"),
    [
        ({"vtk": True, "frames": {"each_load": True}}, "output.frames.each_load"),  # explicit
        ({"vtk": False, "frames": {"broken_bonds": 10}}, "output.frames"),
        ({"zoom": [[1.0, 1.0], [2.0, 2.0]]}, "output.zoom[0]"),  # off the 40 x 20 mm plate
    ],
)
def test_frames_and_zoom_that_cannot_be_kept_are_refused_before_the_run(output, key):
    data = plate_case()
    data["output"] = output
    with pytest.raises(CaseError) as err:
        prepare(from_mapping(data))
    assert "\n" not in str(err.value) and str(err.value).startswith(key)


@pytest.mark.parametrize("angle", [-70.0, 30.0])
def test_crack_reads_the_kink_from_the_pre_crack_it_starts_at(points, angle):
    from perifrac.output import crack_report

    # a pre-crack that ends at TIP pointing at 20 deg (it came from the lower left), a crack
    # from TIP at ``angle``: the kink is angle - 20 deg, counter-clockwise positive
    damage = cut_damage(points, [ray(TIP, angle, 0.06)])
    data = {"horizon": HORIZON, "spacing": DX, "points": points, "damage": damage,
            "starts": TIP[None], "ends": [(TIP, 20.0), (TIP - 0.05, -160.0)],
            "source": "synthetic", "cracks": None}  # fmt: skip
    rep = crack_report.report(data, None, None)
    (crack,) = rep["cracks"]
    assert crack["pre_crack"]["direction"] == 20.0
    at = rep["at"]  # 1, 2 and 4 horizons: the kink's local direction from 2 horizons on
    for k, s in enumerate(at):
        if s >= 2.0 * HORIZON:
            assert abs(crack["kink"][k] - (angle - 20.0)) <= FIT_TOLERANCE
            # the secant starts at the band's first particle, up to BAND_END off the cut's
            # line: atan(BAND_END / s) off at most (measured 3.5 deg at 2 horizons)
            off = math.degrees(math.atan(BAND_END / s))
            assert abs(crack["kink_secant"][k] - (angle - 20.0)) <= off
    assert "kink from the pre-crack" in crack_report.text(rep)
    # a crack that starts farther than a horizon from every pre-crack end has no kink
    far = dict(data, ends=[(TIP + 3.0 * HORIZON, 20.0)])
    (crack,) = crack_report.report(far, None, None)["cracks"]
    assert "kink" not in crack and "pre_crack" not in crack
