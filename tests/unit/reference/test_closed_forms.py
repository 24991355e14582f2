"""The closed forms against the values docs/theory.md section 4 quotes."""

import math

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


def test_senb_factor_matches_the_astm_table():
    from perifrac.reference.closed_forms import senb_geometry_factor

    # ASTM E399, Table A3.1 (S / W = 4): f(a / W) = 2.29, 2.66, 3.14 at 0.45, 0.50, 0.55
    for depth, table in ((0.45, 2.29), (0.50, 2.66), (0.55, 3.14)):
        assert senb_geometry_factor(depth) == pytest.approx(table, abs=0.005)


def test_senb_critical_load_is_k_over_its_factor():
    from perifrac.reference.closed_forms import senb_critical_load, senb_geometry_factor

    # the example: W = 0.1 m, S = 0.4 m, a = 0.05 m; K_Ic = sqrt(22e9 * 110) (section 4)
    p = senb_critical_load(22.0e9, 110.0, 0.1, 0.4, 0.05)
    k = p * 0.4 / 0.1**1.5 * senb_geometry_factor(0.5)  # K_I = P S / (B W^1.5) f
    assert k == pytest.approx((22.0e9 * 110.0) ** 0.5, rel=1e-12)


def test_brazilian_tension_and_hondros_limits():
    from perifrac.reference.closed_forms import brazilian_tension, hondros_diameter

    # 2 P / (pi D t) for P = 100 kN, D = 0.1 m, t = 0.05 m: 12.73 MPa
    assert brazilian_tension(1.0e5, 0.1, 0.05) == pytest.approx(12.732e6, rel=1e-4)
    # a narrow arc: the point-load centre values 1 and -3 (Timoshenko and Goodier, section 41)
    theta, radial = hondros_diameter(0.0, 1e-4)
    assert theta == pytest.approx(1.0, abs=1e-6) and radial == pytest.approx(-3.0, abs=1e-6)
    # 2 alpha = 23 deg at the centre: sin 2 alpha / alpha - 1 (0.947); at the pressed
    # arc (rho -> 1) the radial stress is the pressure, P / (2 alpha R t) = pi / (2 alpha) of it
    alpha = math.acos(0.98)
    theta, _ = hondros_diameter(0.0, alpha)
    assert theta == pytest.approx(math.sin(2 * alpha) / alpha - 1.0, rel=1e-12)
    _, radial = hondros_diameter(0.999999, alpha)
    assert radial == pytest.approx(-math.pi / (2 * alpha), rel=1e-4)
