"""The load factor paths of explicit dynamics: lambda(t) and its exact time integral."""

import math

import numpy as np

from perifrac.schema import LoadFactor
from perifrac.solvers.load_path import Ramp, Table, load_path

DT = 1.0e-3  # s: any step; the paths are exact in t


def _trapezoid(path, steps, dt, fine=200_000):
    # the integral of lambda by a fine trapezoid rule (exact for a piecewise-linear lambda
    # up to the kinks that fall between the fine nodes)
    t = np.linspace(0.0, steps * dt, fine + 1)
    lam = path.factors(t / dt, dt)
    return float(np.sum(0.5 * np.diff(t) * (lam[1:] + lam[:-1])))


def test_a_ramp_gives_the_kernels_old_bits():
    # the kernel computed min(lam0 + rate * n * dt, lam_max) itself before it took arrays
    path = Ramp(0.25, 3.0, 1.5)
    steps = np.arange(0, 1000)
    got = path.factors(steps, DT)
    old = [min(0.25 + 3.0 * n * DT, 1.5) for n in range(1000)]
    assert got.tolist() == old


def test_ramp_integrals_are_the_closed_form():
    path = Ramp(0.0, 2.0, 1.0)  # reaches the cap at t = 0.5 s
    steps = np.array([0, 250, 500, 1000])
    # int_0^t 2 s ds = t^2 below 0.5 s; then 0.25 + (t - 0.5)
    want = [0.0, 0.0625, 0.25, 0.75]
    assert np.allclose(path.integrals(steps, DT), want, rtol=1e-14, atol=0.0)
    assert Ramp(1.0).integrals(np.array([7]), DT)[0] == 7 * DT  # lambda = 1: Lambda = t
    assert Ramp(0.5, 1.0, math.inf).integrals(np.array([1000]), DT)[0] == 1.0  # 0.5 + 0.5


def test_a_table_is_piecewise_linear_and_constant_outside():
    path = Table([[0.1, 0.0], [0.2, 1.0], [0.3, 0.0], [0.4, -0.5]])
    steps = np.array([0, 100, 150, 200, 250, 300, 350, 400, 900])
    lam = path.factors(steps, DT)
    assert np.allclose(lam, [0.0, 0.0, 0.5, 1.0, 0.5, 0.0, -0.25, -0.5, -0.5], atol=1e-15)


def test_table_integrals_match_a_fine_quadrature():
    path = Table([[0.0, 0.2], [0.1, 1.0], [0.25, -0.3], [0.3, 0.0]])
    for steps in (0, 37, 100, 180, 250, 299, 600):
        got = float(path.integrals(np.array([steps]), DT)[0])
        assert math.isclose(got, _trapezoid(path, steps, DT), rel_tol=1e-8, abs_tol=1e-12)


def test_a_table_that_starts_late_holds_its_first_value():
    path = Table([[0.5, 2.0], [1.0, 2.0]])
    assert path.integrals(np.array([250]), DT)[0] == 0.5  # 2 x 0.25 s
    assert path.integrals(np.array([2000]), DT)[0] == 4.0  # 2 x 2 s


def test_load_path_follows_the_schema():
    assert isinstance(load_path(LoadFactor(type="ramp", duration=2.0)), Ramp)
    table = load_path(LoadFactor(type="table", points=[[0.0, 0.0], [1.0, 1.0]]))
    assert isinstance(table, Table)
