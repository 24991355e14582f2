"""Records of ``perifrac verify``: errors against the reference and the paper."""

import math

from perifrac.verify.records import Record


def _record(ours, reference, paper=None):
    return Record("c", "q", ours, paper, reference, "src", 1e-3, "static", 1.0)


def test_relative_error_is_signed_by_magnitude():
    # a deflection of -2.414e-5 against -2.334e-5 m is 3.4 % too large in magnitude
    assert _record(-2.414e-5, -2.334e-5).rel_error == (-2.414e-5 / -2.334e-5) - 1.0
    assert _record(-2.414e-5, -2.334e-5).rel_error > 0.0
    assert _record(9.1e3, 10.67e3).rel_error < 0.0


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
