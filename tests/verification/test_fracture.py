"""Predictive fracture (slow: `make verify`): the calibrated s0 on the SENB, and on grown
pre-crack tips (issue 31) on the mode I plate, an edge crack of another length and the SENB."""

import pytest

from perifrac.material.toughness import load_table
from perifrac.reference.closed_forms import senb_critical_load
from perifrac.verify.studies import fracture, plates

SENB = "examples/senb.yaml"


#: the cut tip's row of the shipped table (quartic, m = 3): its factor, the K-field's
#: propagation (1.312), and its first damage, the initiation (1.142)
CUT = "plane_stress/quartic/m=3/paper-current/I"


@pytest.mark.slow
def test_the_senb_with_a_cut_tip_breaks_between_its_initiation_and_its_propagation():
    # the cut tip's calibrated s0 at dx = 2 mm: measured 45.75 kN against the FEM of the
    # example's supports, 51.77 kN (-11.6 %; ASTM's point supports: 49.17 kN). The SENB's K
    # rises as its crack grows, so it fails near the cut tip's initiation, 1.142 / 1.312 =
    # 0.870 of the FEM's load, not at the propagation the factor divides out: the cut tip's
    # one-step resistance curve (docs/verification.md); the grown tip below takes it out
    from perifrac.case import load_case
    from perifrac.run import run_case

    case = load_case(SENB, ["material.critical_stretch.source=calibrated"])
    summary = run_case(case, None).summary
    row = load_table()[CUT]
    assert summary["toughness_factor"] == row["factor"]
    fem = fracture._senb_references(case, fast=False)[1][0]
    ours = summary["critical_load"]["value"] * 1e3  # the case reads in kN
    assert row["first_damage"] / row["factor"] * fem < ours < fem
    # ASTM E399 for the example's W, S and a (point supports) lies below its strips' FEM
    assert senb_critical_load(22.0e9, 110.0, 0.1, 0.4, 0.048) < fem


#: the toughness factor of a grown tip, quartic kernel, m = 3 (the shipped table: the K-field
#: problem at R = 40 delta, 1.365; read back so that the tests follow a remade table)
GROWN = "plane_stress/quartic/m=3/paper-current/I/grown"
PLATE = "examples/mode1_plate.yaml"


def _grown(example, changes, row=GROWN):
    """(critical load, first damage, the case) of ``example`` with a grown tip and the
    calibrated s0, whose factor is the table's ``row``."""
    from perifrac.case import load_case
    from perifrac.run import run_case

    overrides = ["material.critical_stretch.source=calibrated", "geometry.cracks[0].tip=grown"]
    case = load_case(example, [*overrides, *changes])
    summary = run_case(case, None).summary
    assert summary["toughness_factor"] == load_table()[row]["factor"]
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
    # dx = 2 mm: measured 51.0 kN against 51.77 kN, the FEM of the example's 8 mm support and
    # load strips (-1.5 %; ASTM's point supports: 49.17 kN). Target (issue 31): within 3 %.
    # At 4 mm it breaks at 49.75 kN (-3.9 %), not met without the surface correction (below):
    # a beam 8 horizons deep is softer within a horizon of its faces than the FEM's
    value, first, case = _grown(SENB, ["discretization.dx=0.002"])
    reference = fracture._senb_references(case, fast=False)[1][0]
    assert abs(value * 1e3 / reference - 1.0) < 0.03


#: the grown tip's row of the model with ``material.surface_correction: energy`` (the
#: K-field problem with the correction: 1.365, as without it)
GROWN_SURFACE = f"{GROWN}/surface=energy"
SURFACE = "material.surface_correction=energy"


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.004, 0.002])
def test_with_the_surface_correction_the_senb_breaks_at_its_fem_load(dx):
    # measured: 51.25 kN at 4 mm and 52.25 kN at 2 mm against the FEM of its strips, 51.77 kN
    # (-1.0 / +0.9 %); 52.75 kN at 1 mm (+1.9 %). Target (issue 31): within 3 %
    value, first, case = _grown(SENB, [f"discretization.dx={dx}", SURFACE], GROWN_SURFACE)
    reference = fracture._senb_references(case, fast=False)[1][0]
    assert abs(value * 1e3 / reference - 1.0) < 0.03


#: load steps of 0.0025 MPa (0.4 % of the plate's LEFM stress): at the example's 0.01 MPa the
#: corrected plate at 2 mm overshoots its first break (0.665 MPa) to 0.67, breaks a band of
#: 51 bonds at once that arrests, and fails at 0.71 MPa (docs/verification.md)
FINE = "solver.load_control.fine=0.0025"


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.004, 0.002])
def test_with_the_surface_correction_the_mode1_plate_breaks_at_its_lefm_stress(dx):
    # measured: 0.665 MPa at 2 mm against 0.6530 MPa (W = 3.006 by FEM): +1.8 %; at 4 mm
    # see the note of the table run. Target (issue 31): within 3 %, the SENB's factor
    changes = [f"discretization.dx={dx}", "solver.post_failure=null", SURFACE, FINE]
    value, first, case = _grown(PLATE, changes, GROWN_SURFACE)
    assert abs(value / plates.plate_lefm(case, False).sigma - 1.0) < 0.03
    assert first >= 0.98 * value  # initiation is propagation


@pytest.mark.slow
def test_with_the_surface_correction_an_edge_crack_of_another_length_breaks_at_its_lefm():
    # a = 120 mm at dx = 2 mm: measured 1.38 MPa against 1.3720 MPa (+0.6 %). Within 3 %
    notch = "geometry.cracks[0].points=[[0.0, 0.2], [0.12, 0.2]]"
    changes = ["discretization.dx=0.002", "solver.post_failure=null", SURFACE, notch]
    value, first, case = _grown(PLATE, changes, GROWN_SURFACE)
    assert abs(value / plates.plate_lefm(case, False).sigma - 1.0) < 0.03
