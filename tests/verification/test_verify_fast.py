"""``perifrac verify --fast``: every example of the paper's section 4 on coarse grids, with the
errors held to bounds stated here. It runs in the default suite without the LPS studies
(tests/verification/test_verify_lps.py, slow), and with one study on a coarser grid than
``perifrac verify --fast`` runs it: the predictive-fracture study of the mode I plate
at the plate's own fast grid, dx = 10 mm, instead of 4 mm (whose two runs took 45 of the fast
verify's 123 s of CPU, measured before the static solver's low-rank update; about 10 s of wall
since). Its 4 mm check is the slow test at the end.

The bounds are for the fast resolutions (dx = 10 mm for the beam and the plates, 5 mm for the
slab, 4 mm for branching and the SENB), where delta = 3 dx is a sizeable part of the body.
Each is the effect we can name plus an allowance for the coarse grid; the paper's targets at
dx = 1 mm are checked by ``make verify`` and reported in its REPORT.md.
"""

import dataclasses
import json
import re

import numpy as np
import pytest

pytest.importorskip("skfem")

from perifrac.cli import main  # noqa: E402
from perifrac.material.calibration import continuum_moduli, discrete_moduli  # noqa: E402
from perifrac.material.kernels import get_kernel  # noqa: E402
from perifrac.output import style  # noqa: E402
from perifrac.verify import CASES  # noqa: E402
from perifrac.verify.context import Context  # noqa: E402
from perifrac.verify.records import Record  # noqa: E402
from perifrac.verify.report import write_report  # noqa: E402
from perifrac.verify.studies import fracture, lps, softening  # noqa: E402
from tests.figure_checks import check_figures, recording  # noqa: E402

#: the mode I plate's fast grid (plates.py, "fast: 40 x 40 particles"), on which the suite runs
#: the predictive-fracture study of that plate (verify --fast: 4 mm, the slow test below)
PLATE_DX = 10.0e-3


def _on_the_plate_grid(ctx: Context) -> list[Record]:
    """:func:`fracture.mode1_plate` at PLATE_DX (the study honours a context's ``dx``)."""
    return fracture.mode1_plate(dataclasses.replace(ctx, dx=PLATE_DX))


def _other_notch_on_the_plate_grid(ctx: Context) -> list[Record]:
    """:func:`fracture.other_notch` at PLATE_DX."""
    return fracture.other_notch(dataclasses.replace(ctx, dx=PLATE_DX))


@pytest.fixture(scope="module", autouse=True)
def _without_lps():
    """The module's verify runs without the LPS studies (perifrac.verify.studies.lps, a
    minute here, and the softening L-panel's LPS run, another): tests/verification/
    test_verify_lps.py checks them, marked slow."""
    with pytest.MonkeyPatch.context() as mp:
        for case, studies in CASES.items():
            mp.setitem(CASES, case, [s for s in studies if s.__module__ != lps.__name__
                                     and s is not softening.l_panel_lps])  # fmt: skip
        yield


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("verify")
    studies = [
        _on_the_plate_grid if s is fracture.mode1_plate else s for s in CASES["mode1_plate"]
    ]
    # the other notch's study on the same grid (it honours a context's dx too)
    studies = [_other_notch_on_the_plate_grid if s is fracture.other_notch else s for s in studies]
    assert studies != CASES["mode1_plate"]  # the study is there, and replaced
    with pytest.MonkeyPatch.context() as mp:
        FIGURES.clear()
        mp.setattr(style, "save", recording(FIGURES))
        mp.setitem(CASES, "mode1_plate", studies)
        assert main(["verify", "--fast", "--out", str(out)]) == 0
    data = json.loads((out / "verify.json").read_text())
    records = {(r["case"], r["quantity"]): r for r in data["records"]}
    return out, data, records


#: every figure the fast verify saved, as test_figures' recorder sees it, by file name
FIGURES: dict = {}


def test_every_figure_of_the_fast_verify_reads_well(report):
    # issue 21: each file at a usable size, no raw float of more than 4 significant digits
    # and no issue number in any text, and units on every axis that has a dimension
    assert len(FIGURES) >= 12
    check_figures(FIGURES)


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
    # it keeps s0 from the strength, and the record says why (issue 14, item 3)
    assert "strength-governed" in crit["note"]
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
    # the square plate's own geometry factor W (FEM), beside the long strip's. The strip's W
    # at a / b = 0.5 by Brown and Srawley's fit (Tada, Paris and Irwin's handbook, 1973, p. 2.10:
    # 1.12 - 0.231 r + 10.55 r^2 - 21.72 r^3 + 30.39 r^4, within 0.5 % for r <= 0.6), a fit
    # other than the code's tangent form: the record's reference is that within 0.5 %
    w = rec[("mode1_plate", "geometry factor W of this plate")]
    r = 0.2 / 0.4  # a / b: the 200 mm notch in the 400 mm plate (paper Fig. 12)
    strip = 1.12 - 0.231 * r + 10.55 * r**2 - 21.72 * r**3 + 30.39 * r**4
    assert w["reference"] == pytest.approx(strip, rel=0.005)
    # the square plate (half height = a) bends more than the long strip, so its W is larger;
    # by less than 10 % (measured +5.8 % at 25 cells, docs/verification.md)
    assert strip < w["ours"] < 1.10 * strip
    # its own LEFM is Eq. 30 with that W: sigma_cr ~ 1 / W, the paper's W = 2.84 in Eq. 30
    own = rec[("mode1_plate", "critical stress, this plate's W")]
    assert own["reference"] == pytest.approx(crit["reference"] * w["paper"] / w["ours"], rel=1e-9)
    assert w["paper"] == 2.84  # paper Eq. (29)-(30)
    # measured +15.8 % against it at dx = 10 mm. Bound: 25 %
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
    # perturbed lattices (issue 17): three seeds give three paths, each kinking downward
    # (measured -52.9 / -44.3 / -58.4 deg at dx = 10 mm, seeds 1 / 2 / 3); same bound
    seeds = [rec[("mode2_plate", f"kink angle, perturbed 0.25 dx, seed {s}")] for s in (1, 2, 3)]
    angles = [r["ours"] for r in seeds]
    assert all(a < 0.0 and abs(a - kink["reference"]) < 30.0 for a in angles)
    assert len(set(angles)) == 3  # the perturbation changes the path
    mean = rec[("mode2_plate", "kink angle, perturbed, mean")]
    assert mean["ours"] == pytest.approx(np.mean(angles), rel=1e-12)
    assert f"{np.ptp(angles):.1f} deg" in mean["note"]
    # the lattice run of the study is the main study's case at the same dx
    assert rec[("mode2_plate", "kink angle, lattice")]["ours"] == kink["ours"]


def test_branching(report):
    out, _, rec = report
    case = Context(out, fast=True).case("dynamic_branching")
    mat, rate = case.material, case.solver.load_factor.rate * 1.0e6  # Pa/s (1 MPa per factor)
    # first damage needs the load's wave to reach the notch: 200 mm from the loaded edges at
    # no more than the plane-stress longitudinal speed sqrt(E / (rho (1 - nu^2))), nu = 1/3
    # (the quartic lattice's E_x = 1.037 E makes it 1.8 % faster: 10 % covers that); and it
    # comes below the strength ft, since the notch raises the remote stretch (measured
    # 0.53 MPa, after the 0.06 MPa of the wave's transit)
    c_d = 1.1 * np.sqrt(mat.youngs_modulus / (mat.density * (1.0 - 1.0 / 9.0)))
    first = rec[("dynamic_branching", "remote stress at first damage")]["ours"]
    assert rate * 0.2 / c_d < first < mat.tensile_strength
    # the crack branches after it started and before the run ends, ahead of the notch tip
    # (x = 20 mm) and inside the 400 mm plate (measured 0.65 ms, x = 134 mm)
    fork = rec[("dynamic_branching", "time of first branching")]["ours"]
    assert first / rate < fork <= case.solver.duration
    assert 0.02 < rec[("dynamic_branching", "x of first branching")]["ours"] < 0.4
    assert rec[("dynamic_branching", "branches reaching a boundary")]["ours"] >= 2
    # the case is symmetric about the notch line and so is the lattice: the damage fields
    # mirror to round-off
    assert rec[("dynamic_branching", "symmetry error about the notch line")]["ours"] < 1e-9
    speed = rec[("dynamic_branching", "max crack-front speed")]
    assert speed["ours"] < speed["reference"]  # below the Rayleigh speed
    assert np.isfinite(speed["ours"])


def test_softening(report):
    """Softening bonds (issue 29) at the fast grids: the bond-based L-panel at 10 mm within
    10 % of the experiment's 7.22 kN (measured +5.1 %), the crack from the corner to the left
    edge; the bar's peak within 2 % of ft at 2.5 mm (measured 0.991 ft). The bar's energy is
    recorded, not bounded here: 1.29 G0 (docs/verification.md, "Softening bonds")."""
    _, _, records = report
    peak = records["l_panel", "peak load (bond)"]
    assert abs(peak["rel_error"]) < 0.10
    corner = records["l_panel", "cracked particle nearest the re-entrant corner (bond)"]
    assert corner["ours"] < 0.03  # within a horizon (3 dx) of the corner
    reach = next(r for (c, q), r in records.items() if c == "l_panel" and "reach" in q)
    assert reach["ours"] < 0.02  # to the left edge
    bar = records["softening_bar", "peak nominal stress, m = 3"]
    assert abs(bar["rel_error"]) < 0.02
    assert ("softening_bar", "dissipated energy over G0 times the section, m = 3") in records


def test_rerun_of_one_case_keeps_the_others(report):
    # the cheapest case is rerun (a second of the fast verify's two minutes); which one does
    # not matter to what is checked
    out, data, _ = report
    rerun = "slab_compression"
    before = [r for r in data["records"] if r["case"] != rerun]
    assert main(["verify", "--fast", rerun, "--out", str(out)]) == 0
    after = json.loads((out / "verify.json").read_text())
    assert after["cases"] == list(CASES)
    assert [r for r in after["records"] if r["case"] != rerun] == before
    assert any(r["case"] == rerun for r in after["records"])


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


# -- REPORT.md: every number from the records (issue 19, item 9) ------------------------------

#: a number as the report writes it: 12, -0.5, 2.334e-05 (not the digits inside a word, C12)
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:e[-+]\d+)?")
#: citations, not quantities: the paper's equations, figures and sections
CITATION = re.compile(r"\b(?:Eqs?\.|Figs?\.|section) \d+(?:\.\d+)?")
#: the scales the report writes values in: as they are, in mm / kN / MPa, um, percent
SCALES = (1.0, 1e3, 1e-3, 1e-6, 1e6, 100.0)


def _written(value: float) -> set[str]:
    """``value`` at each of SCALES, in each fixed and significant-digit format up to the
    report's precision (the formula "a record value, scaled, rounded"); unsigned."""
    out = set()
    for scale in SCALES:
        x = abs(value * scale)
        out |= {f"{x:.{k}f}" for k in range(5)} | {f"{x:.{k}g}" for k in range(1, 7)}
        out.add(f"{x:g}")
    return out


def _from_records(records: list[dict], meta: dict) -> set[str]:
    """Every number a report may write: the numeric fields of ``records`` (and their errors)
    and of ``meta``, formatted as :func:`_written` does, and the numbers inside their text."""
    allowed = _written(meta["wall_time_s"])
    for r in records:
        for key in ("ours", "paper", "reference", "rel_error", "abs_error", "paper_rel_error",
                    "dx", "wall_time_s"):  # fmt: skip
            if isinstance(r.get(key), (int, float)) and np.isfinite(r[key]):
                allowed |= _written(r[key])
        for key in ("case", "quantity", "reference_source", "note", "paper_statement"):
            allowed |= set(NUMBER.findall(r.get(key) or ""))
    return allowed


def _stray_numbers(text: str, records: list[dict], meta: dict) -> list[str]:
    """The numbers of ``text`` that no record of ``records`` gives, citations and the figure
    links (whose names are the files') left out."""
    lines = [line for line in text.splitlines() if not line.startswith("![")]
    found = NUMBER.findall(CITATION.sub("", "\n".join(lines)))
    allowed = _from_records(records, meta)
    return [n for n in found if n not in allowed]


def _report(tmp_path, records: list[dict], meta: dict) -> str:
    fields = set(Record.__dataclass_fields__)
    objs = [Record(**{k: v for k, v in r.items() if k in fields}) for r in records]
    write_report(tmp_path / "REPORT.md", objs, meta, [])
    return (tmp_path / "REPORT.md").read_text()


def _latest(out) -> tuple[str, dict, dict]:
    """REPORT.md, verify.json and its meta as the last verify into ``out`` wrote them (the
    tests above rerun cases into the same folder)."""
    data = json.loads((out / "verify.json").read_text())
    meta = {k: data[k] for k in ("mode", "cases", "wall_time_s")}
    return (out / "REPORT.md").read_text(), data, meta


def test_every_number_of_the_report_comes_from_its_records(report):
    text, data, meta = _latest(report[0])
    assert "## Where perifrac differs" in text  # the prose is there, with numbers
    assert len(NUMBER.findall(text.split("## Where", 1)[1])) > 50
    assert _stray_numbers(text, data["records"], meta) == []
    # the prose of the full run's numbers is not printed in a fast report; the resolution
    # line names the longest run's dx, which the machine's timings choose (under load, the
    # fast aggregate_mortar at dx = 1 mm once took longest)
    prose = "\n".join(line for line in text.splitlines() if "**Resolution.**" not in line)
    for absent in ("m = 5", "m = 8", "dx = 1 mm", "dx = 2 mm"):
        assert absent not in prose, absent


def test_a_number_not_in_the_records_is_found(report, tmp_path):
    # the check has teeth: one record's value changed after the report was written
    text, data, meta = _latest(report[0])
    changed = [dict(r) for r in data["records"]]
    speed = next(r for r in changed if r["quantity"] == "max crack-front speed")
    speed["ours"], speed["rel_error"] = speed["ours"] * 1.37, None
    assert _stray_numbers(text, changed, meta) != []


def test_a_report_of_some_cases_has_no_prose_of_the_others(report, tmp_path):
    _, data, _ = report
    kept = [r for r in data["records"] if r["case"] in ("slab_tension", "mode2_plate")]
    meta = {"mode": "fast", "cases": ["slab_tension", "mode2_plate"], "wall_time_s": 1.0}
    text = _report(tmp_path, kept, meta)
    assert "Elastic displacements (slab)" in text and "The mode II plate" in text
    for absent in ("antilever", "beam", "Notched plates", "horizon study", "branching",
                   "Eq. 27", "Eq. 30"):  # fmt: skip
        assert absent not in text, absent
    assert _stray_numbers(text, kept, meta) == []


def test_full_mode_prose_takes_its_numbers_from_the_records(report, tmp_path):
    # the records of a full run, made from the fast ones (values scaled, so that no number
    # of the fast run stands in): its m = 5 and m = 8 paragraphs quote those records only
    _, data, _ = report
    records = [dict(r) for r in data["records"]]
    fields = set(Record.__dataclass_fields__)
    extra = []
    for r in records:
        q = r["quantity"]
        for m, factor in ((5, 0.97), (8, 0.93)):
            if q.startswith("lattice ") and q.endswith("(quartic)"):
                q_m = q[:-1] + f", m = {m})"
            elif r["case"] in ("slab_tension", "slab_compression") and q == "max |uy|":
                q_m = f"max |uy|, m = {m}"
            elif m == 5 and q in ("tip uy (quartic)", "max |ux| (quartic)"):
                q_m = q[:-1] + ", m = 5)"
            elif m == 5 and (r["case"], q) in (
                ("mode1_plate", "critical stress"), ("mode1_plate", "first-damage stress"),
                ("mode1_plate", "critical stress, this plate's W"),
                ("mode2_plate", "critical stress"), ("mode2_plate", "kink angle"),
            ):  # fmt: skip
                q_m = f"{q}, m = 5"
            else:
                continue
            note = "54 bonds broke" if q_m.startswith("max |uy|, m = 8") else r["note"]
            changed = dict(r, quantity=q_m, ours=r["ours"] * factor, note=note)
            extra.append(Record(**{k: changed[k] for k in fields}).as_dict())  # its errors
    full = records + extra
    # the mode II path of the 1 mm run: shallow at the tip, steeper farther out
    for r in full:
        if r["case"] == "mode2_plate" and r["unit"] == "deg" and "m = 5" not in r["quantity"]:
            r["ours"] = {"kink angle": -41.5, "crack direction, ring 30-50 mm": -53.5}.get(
                r["quantity"], -58.5
            )
            r["abs_error"] = r["ours"] - r["reference"]
    meta = {"mode": "full", "cases": data["cases"], "wall_time_s": data["wall_time_s"]}
    text = _report(tmp_path, full, meta)
    assert "m = 5 E_x = " in text
    assert "The slab at m = 8" in text and "54 bonds broke" in text
    assert "With m = 5 the plate runs at" in text
    assert "At m = 5 the mode II plate fails at" in text
    assert "leaves the tip shallower and steepens" in text
    assert _stray_numbers(text, full, meta) == [], (_stray_numbers(text, full, meta), text)
    assert _stray_numbers(text, records, meta) != []  # those numbers are the m = 5 records'


# -- the paper's statements in words (issue 19, item 12) --------------------------------------


def test_statements_of_the_paper_are_words_not_numbers(report):
    _, data, rec = report
    for key in (
        ("cantilever_failure", "first damage, x of its centroid"),
        ("cantilever_failure", "first damage, y of its centroid"),
        ("mode1_plate", "crack angle"),
        ("dynamic_branching", "symmetry error about the notch line"),
        ("slab_tension", "max |uy|"),
        ("cantilever_elastic", "grid study tip uy, dx = 10 mm"),
    ):
        assert rec[key]["paper_statement"], key
        if key[1] != "grid study tip uy, dx = 10 mm":  # the paper's tip uy is a number
            assert rec[key]["paper"] is None and rec[key]["paper_rel_error"] is None, key
    # beam theory, not the paper, gives the first damage's place: x = 0, y = H
    assert rec[("cantilever_failure", "first damage, x of its centroid")]["reference"] == 0.0
    assert "*damage starts at the top of the clamped end*" in (out_text := _text(report))
    assert "| cantilever_failure | first damage, x of its centroid |" in out_text
    # no record holds a paper value of 0 (a location or a direction stated in words)
    assert all(r["paper"] != 0.0 for r in data["records"])


def _text(report) -> str:
    return (report[0] / "REPORT.md").read_text()


def _check_predictive(rec: dict, case: str, quantity: str, dx: float) -> None:
    plain = rec[(case, quantity.format("paper"))]
    calibrated = rec[(case, quantity.format("calibrated"))]
    assert plain["reference"] == calibrated["reference"] and plain["dx"] == dx
    # the paper's model breaks late (measured, the plate against its own W: +20 % at 4 mm,
    # +15.8 % at 10 mm, test_plates; the SENB at 4 mm: +26.6 %); the calibrated s0 is the
    # paper's over a factor above 1 (quartic, m = 3), so it breaks earlier
    assert plain["rel_error"] > 0.1
    assert calibrated["ours"] < plain["ours"]
    assert "toughness factor" in calibrated["note"]


def test_predictive_fracture_records(report):
    """The calibrated s0 beside the paper's, each against its own LEFM reference: the SENB at
    dx = 4 mm (fast mode: the coarsest spacing of the fracture issue's validation), the mode I
    plate at its own fast grid (PLATE_DX; 4 mm in the slow test below)."""
    _, _, rec = report
    _check_predictive(rec, "mode1_plate", "critical stress, s0 {}, this plate's W", PLATE_DX)
    _check_predictive(rec, "senb", "critical load, s0 {}", 4.0e-3)
    # grown tips (issue 31): recorded beside the cut's, each with a value and its reference
    for case, quantity in (
        ("mode1_plate", "critical stress, s0 calibrated, grown tip, this plate's W"),
        ("mode1_plate", "critical stress, s0 calibrated, grown tip, a = 120 mm, this plate's W"),
        ("senb", "critical load, s0 calibrated, grown tip"),
        ("senb", "critical load, s0 calibrated, grown tip, the example's supports (FEM)"),
        (
            "senb",
            "critical load, s0 calibrated, grown tip, surface correction energy, the example's "
            "supports (FEM)",
        ),
    ):
        r = rec[(case, quantity)]
        assert r["ours"] is not None and r["reference"] > 0.0
        assert "toughness factor" in r["note"]
    # the SENB's FEM of its own 8 mm support strips lies above ASTM's point supports
    # (measured 5.3 % at 100 cells)
    fem = rec[("senb", "critical load, s0 paper, the example's supports (FEM)")]
    astm = rec[("senb", "critical load, s0 paper")]
    assert fem["reference"] > 1.03 * astm["reference"]


@pytest.mark.slow
def test_predictive_fracture_of_the_mode1_plate_at_4mm(tmp_path):
    """The study as ``perifrac verify --fast`` runs it: the mode I plate at dx = 4 mm (two
    runs, 45 s of CPU)."""
    records = fracture.mode1_plate(Context(tmp_path, fast=True))
    rec = {(r.case, r.quantity): r.as_dict() for r in records}
    _check_predictive(rec, "mode1_plate", "critical stress, s0 {}, this plate's W", 4.0e-3)
