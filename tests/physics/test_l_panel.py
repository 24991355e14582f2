"""The L-shaped panel of Winkler et al. (2001) with brittle bonds
(examples/l_panel_brittle.yaml): the crack starts at the re-entrant corner and runs towards
the left edge, the no-fail grips keep every bond, and the peak load is reported against the
experiment's range, over it as the bond-based model is.

Experiment: peak loads of about 6.0 to 8.2 kN over the tests; series A's mean curve peaks at
7.22 kN (Winkler's thesis, Abb. 7.12). Measured here, peak = the failing load of the
force-controlled critical-load search (static solver, s0 calibrated):
  dx = 10 mm (the fast test): first damage 7.8 kN at the corner, peak 12.0 kN (+66 % of 7.22)
  dx = 5 mm (the file): first damage 8.2 kN at the corner, peak 12.5 kN (+73 %)
Other sources of s0 at dx = 10 mm: paper and energy 15.7 and 15.8 kN; strength (ft / E,
a maximum-strain rule) 4.1 kN, first damage 2.7 kN.
"""

import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN, UNBREAKABLE
from perifrac.case import load_case
from perifrac.kernels.fields import damage_field
from perifrac.run import run_case

EXAMPLE = "examples/l_panel_brittle.yaml"
CORNER = np.array([0.25, 0.25])  # the re-entrant corner, m
EXPERIMENT = (6.0, 8.2)  # kN, the tests' peak loads (the example's header)
# a particle counts as cracked above a third of its bonds broken (the damage maps' threshold,
# perifrac.output.overlay.CRACK_DAMAGE)
CRACKED = 0.35


def _run(overrides):
    return run_case(load_case(EXAMPLE, overrides + ["output={vtk: false, plots: false}"]), None)


def _check(result):
    m, state, load = result.model, result.state, result.summary["critical_load"]
    dx = m.lattice.dx
    first = np.asarray(load["first_damage_region"]["centroid"])
    assert np.linalg.norm(first - CORNER) < 1.5 * dx  # the crack starts at the corner
    assert load["value"] > EXPERIMENT[1]  # bond-based PD over-predicts the peak
    guarded = m.bonds.state0 == UNBREAKABLE
    assert guarded.any() and not np.any(state.bond_state[guarded] == BROKEN)
    # after the failing load the crack runs from the corner to the left, in the arm above
    # the leg: cracked particles reach x < 100 mm between y = 220 and 320 mm
    x = m.lattice.points
    cracked = x[damage_field(m.bonds.indptr, state.bond_state, m.bonds.vfac) > CRACKED]
    ahead = cracked[(cracked[:, 1] > 0.22) & (cracked[:, 1] < 0.32)]
    assert ahead[:, 0].min() < 0.1
    assert not np.any(cracked[:, 1] < 0.2)  # none down in the leg
    return load


def test_the_crack_starts_at_the_corner_at_10mm():
    load = _check(_run(["discretization.dx=0.01"]))
    assert load["value"] == pytest.approx(12.0) and load["first_damage"] == pytest.approx(7.8)


@pytest.mark.slow
def test_the_crack_starts_at_the_corner_at_5mm():
    load = _check(_run([]))
    assert load["value"] == pytest.approx(12.5) and load["first_damage"] == pytest.approx(8.2)
