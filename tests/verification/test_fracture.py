"""Predictive fracture at dx = 2 mm (slow: `make verify`): the calibrated s0 on the SENB."""

import pytest

from perifrac.reference.closed_forms import senb_critical_load
from tests.conftest import run_example

SENB = "examples/senb.yaml"


@pytest.mark.slow
def test_senb_with_the_calibrated_s0_breaks_at_the_astm_load():
    # measured at dx = 2 mm: 46.25 kN against ASTM E399's 46.19 kN (+0.1 %); the paper's s0
    # breaks at 60.75 kN (+31.5 %). Target of the fracture issue: within 3 %
    result = run_example(SENB, ["material.critical_stretch.source=calibrated"])
    reference = senb_critical_load(22.0e9, 110.0, 0.1, 0.4, 0.05)  # the example's W, S, a
    ours = result.summary["critical_load"]["value"] * 1e3  # the case reads in kN
    assert abs(ours / reference - 1.0) < 0.03
