"""The mode I plate with LPS and the calibrated s0, cut and grown tips (slow: `make verify`;
static searches at dx = 4 mm, 10k particles, and 2 mm, 40k particles, a few minutes)."""

import pytest

from perifrac.material.lps_toughness import lps_toughness_factor
from perifrac.reference.closed_forms import mode1_critical_stress
from perifrac.verify.studies import plates
from tests.conftest import run_example

PLATE = "examples/mode1_plate.yaml"
#: LPS at the bond-based plane-stress nu, the plate study's (perifrac.verify.studies.lps)
LPS = ["material.model=lps", "material.poissons_ratio=0.3333333333333333"]


@pytest.mark.slow
def test_lps_plate_with_the_calibrated_s0_breaks_at_eq_30():
    # measured at dx = 4 mm: 0.69 MPa against Eq. 30's 0.691 MPa (-0.1 %; against the
    # plate's own LEFM by FEM, W = 3.006, 0.653 MPa: +5.7 %); LPS's energy s0 breaks at
    # 0.80 MPa (+15.8 %). Bound: the fracture issue's target, 3 %
    changes = [*LPS, "material.critical_stretch.source=calibrated", "solver.post_failure=null"]
    result = run_example(PLATE, [*changes, "discretization.dx=0.004"])
    assert result.summary["toughness_factor"] is not None
    reference = mode1_critical_stress(22.0e9, 110.0, 0.2)  # the example's E, G0 and a
    ours = result.summary["critical_load"]["value"]  # Pa: the traction is 1 MPa per unit load
    assert abs(ours / reference - 1.0) < 0.03


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.004, 0.002])
def test_lps_plate_with_grown_tips_breaks_at_its_lefm_stress(dx):
    # issue 31: nu = 1/3, a grown tip and the LPS table's grown factor (1.23: the limit in R
    # of 1.20 and 1.215 at 20 and 40 delta). Measured at 4 and 2 mm: 0.66 MPa (last stable
    # 0.65, first damage 0.63 / 0.62) against the plate's own LEFM by FEM (W = 3.006,
    # 0.6530 MPa): +1.1 %; against Eq. 30 (the long strip's W = 2.84, 0.691 MPa): -4.5 %.
    # Bound: the 3 %, against the plate's own LEFM, as for the bond-based plates
    # (tests/verification/test_fracture.py; docs/verification.md, "LPS with grown tips")
    from perifrac.case import load_case
    from perifrac.run import run_case

    changes = [*LPS, "material.critical_stretch.source=calibrated", "solver.post_failure=null"]
    case = load_case(PLATE, [*changes, "geometry.cracks[0].tip=grown", f"discretization.dx={dx}"])
    summary = run_case(case, None).summary
    factor = lps_toughness_factor(
        "plane_stress", 1.0 / 3.0, "constant", "isotropic", 3.0, "paper-current", "grown"
    )
    assert summary["toughness_factor"] == factor
    (grown,) = summary["grown_tips"]
    assert grown["bonds"] > 0
    ours = summary["critical_load"]["value"]  # Pa: the traction is 1 MPa per unit load
    assert abs(ours / plates.plate_lefm(case, False).sigma - 1.0) < 0.03
