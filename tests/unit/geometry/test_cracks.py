"""Pre-crack intersection tests."""

import numpy as np

from perifrac.geometry.cracks import Crack


def test_segment_cuts_crossing_bonds_only():
    crack = Crack(((0.5, 0.0), (0.5, 1.0)))
    a = np.array([[0.4, 0.5], [0.4, 0.5], [0.4, 1.5], [0.4, 0.5]])
    b = np.array([[0.6, 0.5], [0.45, 0.5], [0.6, 1.5], [0.6, 0.9]])
    assert crack.cuts(a, b).tolist() == [True, False, False, True]


def test_bond_along_the_crack_line_is_kept():
    crack = Crack(((0.5, 0.0), (0.5, 1.0)))
    a = np.array([[0.5, 0.2]])
    b = np.array([[0.5, 0.4]])
    assert not crack.cuts(a, b).any()


def test_parallelogram_in_3d():
    crack = Crack(((0.5, 0.0, 0.0), (0.5, 1.0, 0.0), (0.5, 0.0, 1.0)))
    a = np.array([[0.4, 0.5, 0.5], [0.4, 1.5, 0.5], [0.4, 0.5, 0.5]])
    b = np.array([[0.6, 0.5, 0.5], [0.6, 1.5, 0.5], [0.45, 0.5, 0.5]])
    assert crack.cuts(a, b).tolist() == [True, False, False]
