"""Exact sums: the same bits in any order and split, equal to the correctly rounded sum."""

import math

import numpy as np

from perifrac.kernels.sums import exact_sum


def test_exact_sum_is_order_independent_and_exact():
    rng = np.random.default_rng(7)
    # magnitudes over 60 decades and both signs: ordinary summation would lose digits
    x = rng.standard_normal(5000) * 10.0 ** rng.integers(-30, 30, 5000)
    total = exact_sum(x)
    assert total == math.fsum(x)
    assert exact_sum(rng.permutation(x)) == total
    assert exact_sum(np.array([1e300, 1.0, -1e300])) == 1.0
    assert exact_sum(np.array([-1.5, -2.25])) == -3.75
    assert exact_sum(np.array([5e-324, 5e-324])) == 1e-323
    assert exact_sum(np.zeros(3)) == 0.0
