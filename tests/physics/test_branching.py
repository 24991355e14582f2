"""The dynamic branching example, shrunk to dx = 8 mm: the crack starts at the notch tip and
the damage is symmetric about the notch line (paper Fig. 15: "successively and
symmetrically")."""

import numpy as np

from perifrac.kernels.fields import damage_field
from tests.conftest import run_example

EXAMPLE = "examples/dynamic_branching.yaml"


def test_crack_starts_at_the_notch_and_stays_symmetric():
    r = run_example(EXAMPLE, ["discretization.dx=0.008", "output={vtk: false, plots: false}"])
    m = r.model
    dmg = damage_field(m.bonds.indptr, r.state.bond_state, m.bonds.vfac)
    x = m.lattice.points
    # the lattice, the notch and the loads are mirror-symmetric about y = 0.2 m
    here = np.lexsort((x[:, 1], x[:, 0]))
    mirror = np.lexsort((0.4 - x[:, 1], x[:, 0]))
    assert np.abs(dmg[here] - dmg[mirror]).max() < 1e-12  # measured 5.6e-16
    tip = (np.abs(x[:, 1] - 0.2) < 0.02) & (x[:, 0] > 0.02) & (x[:, 0] < 0.06)
    assert dmg[tip].max() > 0.2  # the crack has left the 20 mm notch
    assert r.summary["broken_bonds"] > 0
