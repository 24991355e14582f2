"""``perifrac verify --fast``: every example of the paper's section 4 on coarse grids, with the
errors held to bounds stated here. It runs in the default suite (about 2 min on 2 cores).

The bounds are for the fast resolutions (dx = 10 mm for the beam and the plates, 5 mm for the
slab, 4 mm for branching), where delta = 3 dx is a sizeable part of the body. Each is the
effect we can name plus an allowance for the coarse grid; the paper's targets at dx = 1 mm
are checked by ``make verify`` and reported in its REPORT.md.
"""

import json

import numpy as np
import pytest

pytest.importorskip("skfem")

from perifrac.cli import main  # noqa: E402
from perifrac.material.calibration import continuum_moduli, discrete_moduli  # noqa: E402
from perifrac.material.kernels import get_kernel  # noqa: E402
from perifrac.verify import CASES  # noqa: E402


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("verify")
    assert main(["verify", "--fast", "--out", str(out)]) == 0
    data = json.loads((out / "verify.json").read_text())
    records = {(r["case"], r["quantity"]): r for r in data["records"]}
    return out, data, records


def test_writes_the_report_and_every_figure(report):
    out, data, records = report
    assert data["mode"] == "fast" and data["cases"] == list(CASES)
    for fig in (5, 6, 8, 9, 10, 11, 13, 14, 15):  # the paper's figures, issue 4
        assert list((out / "figures").glob(f"fig{fig:02d}_*.png")), fig
    for extra in ("fig10_grid_study_tip_error.png", "horizon_study_mode1_plate.png"):
        assert (out / "figures" / extra).is_file(), extra
    text = (out / "REPORT.md").read_text()
    assert "| cantilever_elastic | tip uy (quartic) |" in text
    for r in data["records"]:
        for key in ("ours", "paper", "reference", "reference_source", "rel_error", "dx"):
            assert key in r


def _poisson_ratio_deficit() -> float:
    """The lattice's Poisson's ratio C12 / C11 at m = 3 against 1/3, minus 1 (about -0.11)."""
    d = discrete_moduli(get_kernel("quartic"), "plane_stress", 3.0, "paper-current")
    c = continuum_moduli("plane_stress", 1.0)
    return (d["C12"] / d["C11"]) / (c["C12"] / c["C11"]) - 1.0


def test_slabs(report):
    _, _, rec = report
    deficit = _poisson_ratio_deficit()
    for case in ("slab_tension", "slab_compression"):
        # ux is set by the prescribed end displacement: the field is near FEM's (measured 2 %);
        # 5 % allows the coarse grid's clamped corners
        assert rec[(case, "L2 error of ux")]["ours"] < 0.05
        # the lateral contraction follows the lattice's Poisson's ratio (11.5 % below 1/3 at
        # m = 3): the max |uy| error is that deficit within 3 % (measured -12.7 %)
        assert rec[(case, "max |uy|")]["rel_error"] == pytest.approx(deficit, abs=0.03)
        # a surface correction cannot mend a bulk Poisson's ratio. Stiffening the surface rows
        # contracts them a little less still: measured -14.9 % at 5 mm (-12.4 % at 1 mm).
        # Bound: below the plain model's error, and within 5 % of the deficit
        key = (case, "max |uy|, lattice-calibrated c0, surface-corrected")
        assert rec[key]["rel_error"] < rec[(case, "max |uy|")]["rel_error"]
        assert rec[key]["rel_error"] == pytest.approx(deficit, abs=0.05)


def test_cantilever_elastic(report):
    _, _, rec = report
    quartic = rec[("cantilever_elastic", "tip uy (quartic)")]["rel_error"]
    constant = rec[("cantilever_elastic", "tip uy (constant)")]["rel_error"]
    # quartic at dx = 10 mm: the lattice's E_x is 3.7 % stiff and the 30 mm horizon softens
    # the 200 mm deep beam's surfaces; measured +3.4 % from FEM. Bound: 5 %
    assert abs(quartic) < 0.05
    # the paper's Fig. 9 point: the constant kernel is far softer (measured +43 %)
    assert constant > 5 * abs(quartic)
    # the grid study converges toward the lattice's own continuum: 4 mm is nearer FEM than
    # 10 mm, and within 2 % of it (measured +0.5 %)
    grid = {
        dx: rec[("cantilever_elastic", f"grid study tip uy, dx = {dx} mm")]["rel_error"]
        for dx in (10, 8, 4)
    }
    assert abs(grid[4]) < abs(grid[8]) < abs(grid[10])
    assert abs(grid[4]) < 0.02
    # with the lattice-calibrated c0 (bulk E_x = E) and the energy-method surface correction
    # the 1 % holds at every fast dx too (measured -0.85 / -0.76 / -0.29 %; at 2 and
    # 1 mm +0.09 / +0.33 %, full REPORT.md): the bound is the target
    corrected = ", lattice-calibrated c0, surface-corrected"
    for dx in (10, 8, 4):
        key = ("cantilever_elastic", f"grid study tip uy, dx = {dx} mm{corrected}")
        assert abs(rec[key]["rel_error"]) < 0.01, dx
    assert abs(rec[("cantilever_elastic", f"tip uy (quartic{corrected})")]["rel_error"]) < 0.01
    # the load-displacement curve is linear: 10 kN deflects 10 x 1 kN to 1e-3
    ten = rec[("cantilever_elastic", "tip uy at 10 kN (quartic)")]["ours"]
    one = rec[("cantilever_elastic", "tip uy (quartic)")]["ours"]
    assert ten == pytest.approx(10.0 * one, rel=1e-3)


def test_cantilever_failure(report):
    _, _, rec = report
    crit = rec[("cantilever_failure", "critical load")]
    first = rec[("cantilever_failure", "first-damage load")]
    assert first["ours"] <= crit["ours"]
    # Eq. 27 is the strength of the top fibre; with delta = 30 mm on H = 200 mm the PD beam
    # fails 15 % early (measured 9.1 kN against 10.67 kN). Bound: within 20 %
    assert abs(crit["rel_error"]) < 0.20
    # damage starts at the top of the clamp: within one horizon (30 mm) of (0, H)
    x = rec[("cantilever_failure", "first damage, x of its centroid")]["ours"]
    y = rec[("cantilever_failure", "first damage, y of its centroid")]["ours"]
    assert x < 0.03 and y > 0.2 - 0.03
    # the same beam mirrored about its root (no clamp corner, Eq. 27's own root): measured
    # 10.5 kN, -1.6 % from Eq. 27, where the clamped beam is -18 % at first damage. Bound: 5 %,
    # and nearer Eq. 27 than the clamp; damage starts at the root
    sym = rec[("cantilever_failure", "first-damage load, symmetric root")]
    assert abs(sym["rel_error"]) < 0.05 and abs(sym["rel_error"]) < abs(first["rel_error"])
    assert (
        rec[("cantilever_failure", "first damage, |x - L| of its centroid, symmetric root")][
            "ours"
        ]
        < 0.03
    )


def test_plates(report):
    _, _, rec = report
    # mode I at dx = 10 mm (delta = 30 mm, 15 % of the 200 mm notch): measured +10 % over
    # Eq. 30's 0.691 MPa. Bound: 20 %. The crack runs straight on: within 5 deg of 0
    crit = rec[("mode1_plate", "critical stress")]
    assert abs(crit["rel_error"]) < 0.20
    assert abs(rec[("mode1_plate", "crack angle")]["ours"]) < 5.0
    # the square plate's own LEFM (FEM W = 2.99 at 25 cells, not the strip's 2.84) is lower
    # than Eq. 30 by 5 %: measured +15.8 % against it at dx = 10 mm. Bound: 25 %
    own = rec[("mode1_plate", "critical stress, this plate's W")]
    assert own["reference"] == pytest.approx(crit["reference"] * 2.84 / 2.99, rel=0.01)
    assert abs(own["rel_error"]) < 0.25
    # the horizon study: a larger m weakens the plate at one dx (measured at 10 mm: 0.76 MPa
    # at m = 3, 0.67 at m = 4; at 4 mm, full mode, 0.78 / 0.72 / 0.69 / 0.66 / 0.60 MPa at
    # m = 3 / 4 / 5 / 6 / 8). The m = 3 point is the main study's run without the dynamics
    study = {m: rec[("mode1_plate", f"critical stress, dx = 10 mm, m = {m}")] for m in (3, 4)}
    assert study[3]["ours"] == crit["ours"]
    assert study[4]["ours"] < study[3]["ours"]
    # mode II kinks downward (K_II > 0, Eq. 31: -70.5 deg); on the 30 mm horizon of the fast
    # grid the measured direction is -50 deg. Bound: negative and within 30 deg of Eq. 31
    kink = rec[("mode2_plate", "kink angle")]
    assert kink["ours"] < 0.0 and abs(kink["abs_error"]) < 30.0
    # the direction farther out, on the profile's rings beyond the 30 mm horizon (measured
    # -44.8 deg on 30-50 mm and -49.0 deg on 50-80 mm at dx = 10 mm). Same bound
    for ring in ("30-50", "50-80"):
        direction = rec[("mode2_plate", f"crack direction, ring {ring} mm")]
        assert direction["ours"] < 0.0 and abs(direction["abs_error"]) < 30.0
    assert ("mode2_plate", "crack direction, ring 20-30 mm") not in rec  # inside the horizon


def test_branching(report):
    _, _, rec = report
    assert rec[("dynamic_branching", "remote stress at first damage")]["ours"] is not None
    assert rec[("dynamic_branching", "time of first branching")]["ours"] is not None
    assert rec[("dynamic_branching", "branches reaching a boundary")]["ours"] >= 2
    # the case is symmetric about the notch line and so is the lattice: the damage fields
    # mirror to round-off
    assert rec[("dynamic_branching", "symmetry error about the notch line")]["ours"] < 1e-9
    speed = rec[("dynamic_branching", "max crack-front speed")]
    assert speed["ours"] < speed["reference"]  # below the Rayleigh speed
    assert np.isfinite(speed["ours"])


def test_rerun_of_one_case_keeps_the_others(report):
    out, data, _ = report
    before = [r for r in data["records"] if r["case"] != "mode1_plate"]
    assert main(["verify", "--fast", "mode1_plate", "--out", str(out)]) == 0
    after = json.loads((out / "verify.json").read_text())
    assert after["cases"] == list(CASES)
    assert [r for r in after["records"] if r["case"] != "mode1_plate"] == before
    assert any(r["case"] == "mode1_plate" for r in after["records"])


def test_reuse_reads_back_the_same_results(report):
    out, data, _ = report
    before = [r for r in data["records"] if r["case"] == "slab_tension"]
    assert main(["verify", "--fast", "--reuse", "slab_tension", "--out", str(out)]) == 0
    after = json.loads((out / "verify.json").read_text())
    again = [r for r in after["records"] if r["case"] == "slab_tension"]
    # the final displacements come back from the last VTK frame, bit for bit
    assert [r["ours"] for r in again] == [r["ours"] for r in before]


def test_unknown_case_is_refused(tmp_path, capsys):
    assert main(["verify", "no_such_case", "--out", str(tmp_path / "v")]) == 2
    err = capsys.readouterr().err
    assert "CASE[0]" in err and "no_such_case" in err
    assert not (tmp_path / "v").exists()
