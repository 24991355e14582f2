"""The closed forms against the values SPEC section 4 quotes."""

import pytest

from perifrac.reference.closed_forms import (
    cantilever_failure_load,
    mode1_critical_stress,
    mode2_kink_angle,
    timoshenko_tip_deflection,
)


def test_values_quoted_in_the_spec():
    # Eq. (26): 2.364e-5 m; Eq. (27): ft H^2 / (6 L) = 1.6e6 0.04 / 6 = 10.67 kN
    assert timoshenko_tip_deflection(1000.0, 1.0, 0.2, 22e9, 1 / 3) == pytest.approx(
        2.3636e-5, rel=1e-4
    )
    assert cantilever_failure_load(1.6e6, 1.0, 0.2) == pytest.approx(10666.67, rel=1e-6)
    # Eq. (30): sqrt(22e9 110 / (pi 0.2)) / 2.84 = 0.691 MPa (a = 200 mm notch)
    assert mode1_critical_stress(22e9, 110.0, 0.2) == pytest.approx(0.6911e6, rel=1e-3)
    # Eq. (31), pure mode II: -70.53 deg
    assert mode2_kink_angle() == pytest.approx(-70.53, abs=0.01)
