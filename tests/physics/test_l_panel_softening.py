"""The L-shaped panel of Winkler et al. (2001) with softening bonds, examples/l_panel.yaml:
the peak load against the experiment, the crack from the re-entrant corner into the arm, the
no-fail grips intact, the softening columns and the reference curve drawn.

Experiment (Winkler's thesis, Abb. 7.12, series A's mean curve, the CSV the example ships):
peak 7.22 kN at 0.21 mm. Measured here, bond-based, bilinear law, displacement control by
explicit dynamics (the file's loading):
  dx = 10 mm (this test): peak 7.59 kN at 0.15 mm (+5.1 %)
  dx = 5 mm (the file, perifrac verify l_panel): 7.80 kN at 0.15 mm (+8.0 %)
"""

import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN, UNBREAKABLE
from perifrac.case import load_case
from perifrac.run import run_case
from perifrac.run.summary import read_reference

EXAMPLE = "examples/l_panel.yaml"
CORNER = np.array([0.25, 0.25])  # the re-entrant corner, m
WINKLER_PEAK = 7.22e3  # N: series A's mean curve (the example's header)
#: a particle counts as cracked above a third of its bonds lost (the damage maps' threshold,
#: perifrac.output.overlay.CRACK_DAMAGE)
CRACKED = 0.35


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    case = load_case(EXAMPLE, ["discretization.dx=0.01", "output.vtk=false"])
    return run_case(case, tmp_path_factory.mktemp("l_panel") / "run")


def test_the_peak_is_within_ten_per_cent_of_the_experiment(result):
    load = result.history["reaction_load_y"]
    peak = float(load.max())
    assert abs(peak / WINKLER_PEAK - 1.0) < 0.10
    # and the load falls after it: the softening branch, to a fifth of the peak at the end
    assert load[-1] < 0.2 * peak


def test_the_crack_starts_at_the_corner_and_runs_into_the_arm(result):
    m, state = result.model, result.state
    x = m.lattice.points
    dmg = result.damage
    cracked = x[dmg > CRACKED]
    # the most damaged particles within two horizons of the corner
    near = np.linalg.norm(cracked - CORNER, axis=1) < 2.0 * m.horizon
    assert near.any()
    # the crack runs left above the leg to the far edge, between y = 250 and 320 mm
    band = cracked[(cracked[:, 1] > 0.24) & (cracked[:, 1] < 0.32)]
    assert band[:, 0].min() < 0.05 and band[:, 0].max() > 0.22
    assert not np.any(cracked[:, 1] < 0.2)  # none down in the leg
    guarded = m.bonds.state0 == UNBREAKABLE
    assert guarded.any() and not np.any(state.bond_state[guarded] == BROKEN)
    assert not np.any(state.history["max_stretch"][guarded])  # a no-fail bond never softens


def test_the_history_counts_softening_and_dissipation(result):
    h = result.history
    assert h["softening_bonds"].max() > 0 and h["broken_bonds"][-1] > 0
    diss = h["dissipated_energy"]
    assert np.all(np.diff(diss) >= -1e-12 * diss.max())  # never given back
    # about G0 over the crack's area: 65 J/m^2 over a crack some 250 mm long in 100 mm
    assert 0.5 * 65.0 * 0.25 * 0.1 < diss[-1] < 2.0 * 65.0 * 0.25 * 0.1


def test_the_load_curve_draws_the_experiment(result):
    assert (result.out_dir / "load_curve.png").is_file()
    xy = read_reference(str(result.model.settings.output.reference_curve.file))
    assert xy[:, 1].max() == pytest.approx(7219.1)  # the CSV's peak, N
