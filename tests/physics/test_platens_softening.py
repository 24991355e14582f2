"""Softening bonds on platens under the static solver's path following (issue 32, item 5,
with issue 30's path): the Petersson beam (examples/petersson_beam.yaml) resting on two
bearing strips and pushed down by a third, with no glued supports and no unbreakable pads,
traced on its CMOD through the peak and down the softening branch. The path starts from a
seating load (perifrac.loading.SEAT_TRAVEL: a platen that only touches the body has no
contact stiffness, so the gauge would not move with the load), and the load of its stop rule
and its terminal line is the platen's force."""

import numpy as np
import pytest

from perifrac.case import load_case
from perifrac.loading import SEAT_TRAVEL
from perifrac.run import run_case

#: the beam at dx = 20 mm (1000 particles): its bottom row of particles at y = 10 mm, its top
#: row at 190 mm, the supports' columns at x = 10 and 1990 mm
DX = 0.02
COARSE = [f"discretization.dx={DX}", "output.vtk=false", "output.plots=false"]


def _platens() -> list[str]:
    strip = "{{name: {n}, shape: punch, center: [{x}, {y}], normal: [0.0, {s}], radius: 0.012, " \
        "velocity: [0.0, {v}]}}"  # fmt: skip
    strips = [
        strip.format(n="left", x=0.01, y=0.01, s=1.0, v=0.0),
        strip.format(n="right", x=1.99, y=0.01, s=1.0, v=0.0),
        strip.format(n="load", x=1.0, y=0.19, s=-1.0, v=-1.0e-3),
    ]
    return [
        "material.no_fail=[]",
        "sets={}",
        "boundary_conditions=[]",
        f"impactors=[{', '.join(strips)}]",
    ]


@pytest.fixture(scope="module")
def runs():
    glued = run_case(load_case("examples/petersson_beam.yaml", COARSE), None)
    strips = run_case(load_case("examples/petersson_beam.yaml", COARSE + _platens()), None)
    return glued, strips


def test_the_beam_on_strips_peaks_as_the_supported_one(runs):
    glued, strips = runs
    assert strips.summary["status"] == "completed"
    assert strips.summary["solver_info"]["soft_pins"] == 3
    h = strips.history
    # the seating row: the load strip moved SEAT_TRAVEL dx (1 s of pseudo-time per unit
    # load factor at 1 mm/s), before the first gauge step
    assert h["load_factor"][1] == pytest.approx(SEAT_TRAVEL * DX / 1.0e-3, rel=1e-12)
    assert h["gauge:cmod"][-1] == pytest.approx(1.0e-3, rel=1e-9)  # the path's end
    # the supports carry the strip's force at every converged row
    supports = -(np.asarray(h["impactor:left:fy"]) + np.asarray(h["impactor:right:fy"]))
    assert np.allclose(supports, h["drive_force"], rtol=1e-5, atol=1e-6 * max(h["drive_force"]))
    # the same beam on glued supports (1 particle each, no_fail) and a glued load box:
    # measured peaks 757.5 N glued and 756.6 N on strips at 20 mm (831.0 and 834.0 N at
    # 10 mm): the contact changes the peak by under 1 %
    peak, glued_peak = strips.summary["peak_force"]["value"], glued.summary["peak_force"]["value"]
    assert abs(peak / glued_peak - 1.0) < 0.01
    # down the softening branch: the force at CMOD = 1 mm is a small part of the peak
    assert h["drive_force"][-1] < 0.1 * peak


def test_the_path_on_strips_balances_its_energy(runs):
    _, strips = runs
    h = strips.history
    stored = np.asarray(h["strain_energy"]) + np.asarray(h["dissipated_energy"])
    work = np.asarray(h["external_work"])
    # external work = elastic energy + dissipated energy (issue 30's bound, 1 %), the seating
    # row included (measured: 0.25 % at worst)
    np.testing.assert_allclose(stored[1:], work[1:], rtol=0.01)
