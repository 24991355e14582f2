"""The LPS studies of ``perifrac verify --fast`` (perifrac.verify.studies.lps), with bounds
stated here (slow: about a minute; the default suite's fast verify leaves them out).

The fast resolutions: the slab at dx = 5 mm, the beam and the plates at 10 mm, where
delta = 3 dx is a sizeable part of the body.
"""

import tempfile
from pathlib import Path

import pytest

pytest.importorskip("skfem")

from perifrac.verify import CASES  # noqa: E402
from perifrac.verify.context import Context  # noqa: E402
from perifrac.verify.studies import lps  # noqa: E402


@pytest.fixture(scope="module")
def records():
    ctx = Context(out=Path(tempfile.mkdtemp(prefix="verify_lps_")), fast=True)
    found = []
    for study in (lps.slab, lps.cantilever, lps.mode1_plate, lps.mode2_kink):
        found += study(ctx)
    return {(r.case, r.quantity): r for r in found}


def test_the_studies_are_registered():
    assert lps.slab in CASES["slab_tension"]
    assert lps.cantilever in CASES["cantilever_elastic"]
    assert lps.mode1_plate in CASES["mode1_plate"]
    assert lps.mode2_kink in CASES["mode2_plate"]


@pytest.mark.slow
def test_lps_slab_at_each_nu(records):
    # the interior is exact (influence_correction: isotropic); the layers within delta of the
    # free edges raise max |uy| in proportion to delta / H (measured +1.94 / +1.92 / +1.93 %
    # at nu = 0.2 / 0.25 / 1/3, dx = 5 mm; docs/theory.md). Bound: positive, below 2.5 %
    for nu in ("0.2", "0.25", "1/3"):
        r = records[("slab_tension", f"max |uy|, lps nu = {nu}, dx = 5 mm")]
        assert 0.0 < r.rel_error < 0.025, nu


@pytest.mark.slow
def test_lps_cantilever(records):
    # LPS's truncated families near the beam's free faces are stiff in bending (measured
    # -10.6 % at 10 mm, -6.7 % at 5 mm, -3.8 % at 2.5 mm; CHANGELOG). Bound: stiff, within 15 %
    r = records[("cantilever_elastic", "tip uy (lps nu = 1/3)")]
    assert -0.15 < r.rel_error < 0.0


@pytest.mark.slow
def test_lps_plates(records):
    # mode I at 10 mm: measured +10.0 % over Eq. 30, as bond-based (+10 %). Bound: 20 %, the
    # bond-based plate's in tests/verification/test_verify_fast.py
    crit = records[("mode1_plate", "critical stress, lps nu = 1/3")]
    assert abs(crit.rel_error) < 0.20
    first = records[("mode1_plate", "first-damage stress, lps nu = 1/3")]
    assert first.ours <= crit.ours
    # the calibrated s0 (LPS's energy s0 / 1.17): measured 0.65 MPa at 10 mm, -5.9 % (energy
    # s0: 0.76 MPa). Bound: below the energy s0's, within the same 20 %
    cal = records[("mode1_plate", "critical stress, lps nu = 1/3, calibrated s0")]
    assert cal.ours < crit.ours and abs(cal.rel_error) < 0.20
    # a grown tip with its own factor (1.23), against the plate's own LEFM by FEM: measured
    # 0.66 MPa at 10 mm, +1.1 % (W = 3.006 from the full FEM; the fast one's is within its
    # note). Bound: the 3 % (issue 31; 4 and 2 mm in test_lps_fracture.py)
    grown = records[("mode1_plate", "critical stress, lps nu = 1/3, calibrated s0, grown tip")]
    assert abs(grown.rel_error) < 0.03
    assert "this plate by FEM" in grown.reference_source
    # mode II kinks downward; measured -54.0 deg at 10 mm (bond-based -50). Bound: the
    # bond-based plate's, negative and within 30 deg of Eq. 31
    kink = records[("mode2_plate", "kink angle, lps nu = 1/3, dx = 10 mm")]
    assert kink.ours < 0.0 and abs(kink.abs_error) < 30.0
