"""The FEM reference against beam theory, and its mesh convergence."""

import numpy as np
import pytest

pytest.importorskip("skfem")

from perifrac.reference.closed_forms import timoshenko_tip_deflection  # noqa: E402
from perifrac.reference.fem import cantilever  # noqa: E402

E, F, L, H = 22e9, -1000.0, 1.0, 0.2  # paper section 4.1


def test_cantilever_converges_near_beam_theory():
    coarse = cantilever(L, H, F, E, cells_across=10).at(np.array([[L, H / 2]]))[0, 1]
    fine = cantilever(L, H, F, E, cells_across=20).at(np.array([[L, H / 2]]))[0, 1]
    # P2 on 10 and 20 cells across: measured -2.33353e-5 and -2.33408e-5 m; 40 and 80 cells
    # give -2.33429e-5 and -2.33437e-5 m (slow: tests/verification)
    assert abs(fine - coarse) < 1e-3 * abs(fine)
    # the fully clamped edge is stiffer than Timoshenko's beam (Eq. 26): within 2 %
    assert fine / timoshenko_tip_deflection(F, L, H, E, 1.0 / 3.0) == pytest.approx(1.0, abs=0.02)


def test_solution_is_linear_in_the_load():
    a = cantilever(L, H, F, E, cells_across=6).u
    b = cantilever(L, H, 2 * F, E, cells_across=6).u
    np.testing.assert_allclose(b, 2 * a, rtol=1e-10, atol=1e-20)
