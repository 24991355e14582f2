"""RCB: every particle in one part, parts balanced by weight, the same split every time."""

import numpy as np

from perifrac.geometry.lattice import build_lattice
from perifrac.parallel.decomposition import bond_counts, rcb


def test_rcb_covers_balances_and_repeats():
    lat = build_lattice(np.zeros(3), np.array([0.02, 0.012, 0.006]), 0.001)
    w = bond_counts(lat.points, 3.015e-3, 0, lat.n)  # bench_explicit's horizon, 3.015 dx
    for parts in (1, 2, 3, 4, 8):
        owner = rcb(lat.points, w, parts)
        assert set(owner.tolist()) == set(range(parts))
        load = np.bincount(owner, weights=w + 1.0)
        # cuts snap to lattice planes: at most a plane of imbalance (12 x 6 of 1440 particles)
        assert load.max() / load.mean() < 1.25
        assert np.array_equal(owner, rcb(lat.points, w, parts))


def test_bond_counts_of_a_block_are_those_of_the_whole():
    lat = build_lattice(np.zeros(2), np.array([0.01, 0.01]), 0.001)
    whole = bond_counts(lat.points, 3e-3, 0, lat.n)
    assert np.array_equal(bond_counts(lat.points, 3e-3, 30, 70), whole[30:70])
