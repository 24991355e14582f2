"""Predictive fracture (slow: `make verify`): the calibrated s0 on the SENB, and on grown
pre-crack tips (issue 31) on the mode I plate, an edge crack of another length and the SENB."""

import pytest

from perifrac.material.toughness import load_table
from perifrac.reference.closed_forms import senb_critical_load
from perifrac.verify.studies import fracture, plates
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


#: the toughness factor of a grown tip, quartic kernel, m = 3 (the shipped table: the K-field
#: problem at R = 40 delta, 1.365; read back so that the tests follow a remade table)
GROWN = "plane_stress/quartic/m=3/paper-current/I/grown"
PLATE = "examples/mode1_plate.yaml"


def _grown(example, changes):
    """(critical load, first damage, the case) of ``example`` with a grown tip and the
    calibrated s0."""
    from perifrac.case import load_case
    from perifrac.run import run_case

    overrides = ["material.critical_stretch.source=calibrated", "geometry.cracks[0].tip=grown"]
    case = load_case(example, [*overrides, *changes])
    summary = run_case(case, None).summary
    assert summary["toughness_factor"] == load_table()[GROWN]["factor"]
    cl = summary["critical_load"]
    return cl["value"], cl["first_damage"], case


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.004, 0.002])
def test_the_mode1_plate_with_grown_tips_breaks_at_its_lefm_stress(dx):
    # measured: 0.660 MPa at 4 mm and 0.667 at 2 mm against 0.6530 MPa (W = 3.006 by FEM):
    # +1.1 / +2.1 %, first damage at the failing load. Target (issue 31): within 3 %
    value, first, case = _grown(PLATE, [f"discretization.dx={dx}", "solver.post_failure=null"])
    assert abs(value / plates.plate_lefm(case, False).sigma - 1.0) < 0.03
    assert first >= 0.98 * value  # initiation is propagation


@pytest.mark.slow
def test_an_edge_crack_of_another_length_breaks_at_its_lefm_stress():
    # the mode I plate with a = 120 mm at dx = 2 mm: measured 1.370 MPa against its own LEFM
    # 1.3720 MPa (W = 1.8466 by FEM): -0.15 %. Target (issue 31): within 3 %
    notch = "geometry.cracks[0].points=[[0.0, 0.2], [0.12, 0.2]]"
    value, first, case = _grown(
        PLATE, ["discretization.dx=0.002", "solver.post_failure=null", notch]
    )
    assert abs(value / plates.plate_lefm(case, False).sigma - 1.0) < 0.03


@pytest.mark.slow
def test_the_senb_with_grown_tips_breaks_at_the_fem_load_of_its_own_supports():
    # dx = 2 mm: measured 51.65 kN against 51.11 kN, the FEM of the example's 12 mm support
    # and load boxes (ASTM's point supports: 46.19 kN; the boxes hold the beam's ends against
    # rotation). Target (issue 31): within 3 %. At 4 mm the same grown tip breaks at 45.8 kN,
    # -16 % against its boxes' FEM (54.4 kN): not met (docs/verification.md)
    value, first, case = _grown(SENB, ["discretization.dx=0.002"])
    reference = fracture._senb_references(case, fast=False)[1][0]
    assert abs(value * 1e3 / reference - 1.0) < 0.03
