"""Partial volumes, paper Eq. (21)."""

import numpy as np
import pytest

from perifrac.bonds.volumes import reference_factors, volume_factor


@pytest.mark.parametrize(
    ("length", "expected"),
    [
        (2.0, 1.0),  # l <= delta - r
        (2.5, 1.0),  # l = delta - r
        (2.75, 0.75),  # (delta - l) / (2 r) + 1/2 with delta = 3, r = 0.5
        (3.0, 0.5),  # l = delta
        (3.0 + 1e-12, 0.5),  # round-off above delta counts as delta
        (3.01, 0.0),  # beyond delta
    ],
)
def test_eq21_values(length, expected):
    assert volume_factor(length, 3.0, 0.5) == pytest.approx(expected)


def test_reference_rules():
    lengths = np.array([1.0, 2.75, 3.0])
    np.testing.assert_allclose(
        reference_factors(lengths, 3.0, 1.0, "paper-reference"), [1.0, 0.75, 0.5]
    )
    np.testing.assert_allclose(reference_factors(lengths, 3.0, 1.0, "none"), [1.0, 1.0, 1.0])
