"""Neighbour search and CSR bond families."""

import numpy as np

from perifrac.bonds.search import find_bonds
from perifrac.geometry.cracks import Crack
from perifrac.geometry.lattice import build_lattice


def _lattice(nx=20, ny=20, dx=1.0):
    return build_lattice(np.zeros(2), np.array([nx * dx, ny * dx]), dx)


def test_interior_family_and_symmetry():
    lat = _lattice()
    fam = find_bonds(lat.points, 3.0)
    counts = np.diff(fam.indptr)
    assert counts.max() == 28  # |offset|^2 <= 9 on the square lattice, m = 3
    rows = fam.rows()
    mirror = fam.mirror()
    assert np.array_equal(rows[mirror], fam.indices)
    assert np.array_equal(fam.indices[mirror], rows)
    np.testing.assert_array_equal(fam.lengths[mirror], fam.lengths)
    assert fam.lengths.max() <= 3.0 * (1 + 1e-9)
    # each row's neighbours are sorted
    for i in (0, 210):
        nb = fam.indices[fam.indptr[i] : fam.indptr[i + 1]]
        assert np.all(np.diff(nb) > 0)


def test_crack_removes_crossing_bonds():
    lat = _lattice()
    crack = Crack(((10.0, 0.0), (10.0, 10.0)))
    fam = find_bonds(lat.points, 3.0, (crack,))
    rows = fam.rows()
    xa = lat.points[rows]
    xb = lat.points[fam.indices]
    crossing = (xa[:, 0] - 10.0) * (xb[:, 0] - 10.0) < 0
    low = np.maximum(xa[:, 1], xb[:, 1]) < 10.0
    assert not np.any(crossing & low)
    assert np.any(crossing & ~low)  # bonds above the crack tip remain


def test_bonds_of_some_rows_are_those_rows_of_all_bonds():
    from perifrac.bonds.search import find_bonds, find_bonds_of
    from perifrac.geometry.cracks import Crack
    from perifrac.geometry.lattice import build_lattice

    lat = build_lattice(np.zeros(2), np.array([0.02, 0.01]), 0.001)
    crack = Crack(((0.0, 0.005), (0.01, 0.005)))
    whole = find_bonds(lat.points, 3e-3, (crack,))
    rows = np.arange(0, lat.n, 3)
    part = find_bonds_of(lat.points, rows, 3e-3, (crack,))
    for k, i in enumerate(rows):
        a, b = whole.indptr[i], whole.indptr[i + 1]
        c, d = part.indptr[k], part.indptr[k + 1]
        assert np.array_equal(whole.indices[a:b], part.indices[c:d])
        assert np.array_equal(whole.lengths[a:b], part.lengths[c:d])  # bit for bit
