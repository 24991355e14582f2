"""Records of ``perifrac verify``: errors against the reference and the paper."""

import math

import pytest

from perifrac.verify.records import Record


def _record(ours, reference, paper=None):
    return Record("c", "q", ours, paper, reference, "src", 1e-3, "static", 1.0)


def test_relative_error_is_signed_by_magnitude():
    # worked by hand: a deflection of -2.5 um against -2.0 um is 25 % too large in magnitude,
    # a load of 8 kN against 10 kN is 20 % too small
    assert _record(-2.5e-6, -2.0e-6).rel_error == pytest.approx(0.25, rel=1e-12)
    assert _record(8.0e3, 10.0e3).rel_error == pytest.approx(-0.20, rel=1e-12)


def test_missing_or_zero_reference_has_no_relative_error():
    assert _record(1.0, None).rel_error is None
    assert _record(None, 1.0).rel_error is None
    assert _record(0.3, 0.0).rel_error is None  # an angle against 0 deg: the difference
    assert _record(0.3, 0.0).abs_error == 0.3
    assert _record(math.nan, 1.0).rel_error is None


def test_as_dict_has_the_issue_fields():
    d = _record(2.0, 1.0, paper=4.0).as_dict()
    for key in (
        "case", "quantity", "ours", "paper", "reference", "reference_source", "rel_error",
        "dx", "solver", "wall_time_s",
    ):  # fmt: skip
        assert key in d
    assert d["rel_error"] == 1.0
    assert d["paper_rel_error"] == -0.5


def test_a_statement_of_the_paper_has_no_paper_number_or_error():
    # issue 19, item 12: "damage starts at the top of the clamped end" is not a paper value
    # of 0.0 m (nor of the height) with an error against it
    statement = "damage starts at the top of the clamp"
    r = Record("c", "first damage, x of its centroid", 0.005, None, 0.0, "beam theory", 1e-2,
               "static", 1.0, unit="m", paper_statement=statement)  # fmt: skip
    d = r.as_dict()
    assert d["paper"] is None and d["paper_rel_error"] is None
    assert d["paper_statement"] == statement
    assert d["abs_error"] == pytest.approx(0.005)  # against the reference, beam theory's x = 0
