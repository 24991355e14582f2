"""The FEM reference against beam theory, and its mesh convergence."""

import numpy as np
import pytest

pytest.importorskip("skfem")

from perifrac.reference.closed_forms import timoshenko_tip_deflection  # noqa: E402
from perifrac.reference.fem import cantilever, slab  # noqa: E402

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


SLAB_L, SLAB_H, D = 0.2, 0.1, 1.0e-4  # paper section 4.1, Fig. 4: 200 x 100 mm, d = 0.1 mm


def test_slab_holds_its_ends_as_the_pd_case():
    sol = slab(SLAB_L, SLAB_H, D, E, cells_across=40)
    y = np.linspace(0.0, SLAB_H, 7)
    left = sol.at(np.column_stack([np.zeros_like(y), y]))
    right = sol.at(np.column_stack([np.full_like(y, SLAB_L), y]))
    np.testing.assert_allclose(left, 0.0, atol=1e-18)  # clamped
    np.testing.assert_allclose(right[:, 0], D, rtol=1e-12)  # moved by d along x
    # free along y: the right end contracts (Poisson), symmetric about mid-height up to the
    # mesh, whose diagonals all lean one way (1 % off at 8 cells across; measured 0.1 % at 40)
    assert right[0, 1] > 0.0 > right[-1, 1]
    np.testing.assert_allclose(right[:, 1], -right[::-1, 1], atol=2e-3 * np.abs(right[:, 1]).max())


def test_slab_converges():
    coarse = slab(SLAB_L, SLAB_H, D, E, cells_across=20).max_abs[1]
    fine = slab(SLAB_L, SLAB_H, D, E, cells_across=40).max_abs[1]
    # measured 8.4941e-6 and 8.4890e-6 m (80 cells, the full verify's mesh, differs from 40 by
    # less than that again): the mesh is converged to 1e-3 at 20 cells
    assert abs(fine - coarse) < 1e-3 * fine
    # uniaxial stress away from the clamp: |uy| at a corner near nu d H / (2 L)
    assert fine == pytest.approx(D / SLAB_L * (1.0 / 3.0) * SLAB_H / 2, rel=0.05)


def test_edge_crack_energy_release_matches_the_handbook_strip():
    from perifrac.reference.closed_forms import edge_crack_factor
    from perifrac.reference.fem import edge_crack_energy_release

    # a long strip (height = 2 widths, measured: height 4 and 8 change W by < 0.05 %),
    # a / b = 0.3, 15 cells along the crack: measured W = 1.6498 (50 cells per half height)
    # and 1.6547 (100) against Tada's 1.6551, itself quoted to 0.5 %. Bound: 1 %
    g = edge_crack_energy_release(1.0, 2.0, 0.3, E, cells_across=50)
    w = np.sqrt(E * g / (np.pi * 0.3))
    assert w == pytest.approx(edge_crack_factor(0.3), rel=0.01)
    # G does not depend on E for a traction load: K is fixed by the tractions, G = K^2 / E
    assert edge_crack_energy_release(1.0, 2.0, 0.3, 2 * E, cells_across=50) == pytest.approx(
        g / 2, rel=1e-9
    )


def test_square_plate_factor_converges_above_the_strip():
    from perifrac.reference.fem import edge_crack_energy_release

    # the paper's plate, 400 x 400 mm, a = 200 mm: measured W = 2.9895 / 2.9974 at 25 / 50
    # cells per half height (3.0026 at 100), above the long strip's 2.83 (Eq. 29's 2.84):
    # the short plate bends more. Bound: the two grids within 0.5 % of each other
    ws = [
        np.sqrt(E * edge_crack_energy_release(0.4, 0.4, 0.2, E, cells_across=c) / (np.pi * 0.2))
        for c in (25, 50)
    ]
    assert ws[1] == pytest.approx(ws[0], rel=0.005)
    assert ws[1] > 2.84 * 1.03


def test_edge_crack_off_the_grid_is_refused():
    from perifrac.reference.fem import edge_crack_energy_release

    with pytest.raises(ValueError, match="whole number"):
        edge_crack_energy_release(0.4, 0.4, 0.2005, E, cells_across=25)


def test_spd_solve_is_the_direct_solve():
    # the edge-crack reference solves by the static solver's Cholesky; on a small condensed
    # stiffness it gives SuperLU's answer to round-off
    import scipy.sparse.linalg as spla

    from perifrac.reference import fem

    mesh, basis, stiffness = fem._plate(0.4, 0.2, E, 1.0 / 3.0, 1.0, 8)
    held = basis.get_dofs(mesh.facets_satisfying(lambda x: np.isclose(x[0], 0.0))).all()
    free = np.setdiff1d(np.arange(basis.N), held)
    a = stiffness[free][:, free].tocsr()
    b = np.random.default_rng(0).normal(size=free.size)
    assert np.allclose(fem._spd_solve(a, b), spla.spsolve(a.tocsc(), b), rtol=1e-9, atol=0)


def test_plate_w_is_refined_until_it_moves_less_than_the_tolerance(monkeypatch):
    from perifrac.case import load_case
    from perifrac.reference.fem import edge_crack_energy_release
    from perifrac.verify.studies import plates

    case = load_case("examples/mode1_plate.yaml")
    width, height = case.geometry.size

    def w(cells):
        g = edge_crack_energy_release(width, height, plates.TIP[0], E, cells_across=cells)
        return np.sqrt(E * g / (np.pi * plates.TIP[0]))

    # a coarse start and a loose tolerance keep it fast; the rule is the verify's (0.1 %)
    monkeypatch.setitem(plates.FEM_CELLS, "full", 10)
    monkeypatch.setattr(plates, "FEM_W_TOL", 0.004)
    lefm = plates.plate_lefm(case, fast=False)
    assert lefm.w == w(lefm.cells)
    assert lefm.change == pytest.approx(abs(w(lefm.cells) / w(lefm.cells // 2) - 1.0))
    assert lefm.change < 0.004
    # it stopped at the first mesh that met the tolerance
    if lefm.cells > 20:
        assert abs(w(lefm.cells // 2) / w(lefm.cells // 4) - 1.0) >= 0.004
    assert plates.plate_lefm(case, fast=True).change is None


def test_senb_energy_release_meets_astm_for_narrow_supports_and_rises_for_boxes():
    """The SENB's FEM (perifrac.reference.fem.senb_energy_release) against ASTM E399's K of a
    beam on point supports (S = 4 W, a / W = 0.5; an independent closed form): with supports
    and load 2 mm wide it needs 1.4 % more load (measured 46.82 against 46.19 kN; the 24 mm
    overhangs and the 2 mm patches), bounded at 2 %. Boxes 12 mm wide, the example's, hold the
    ends against rotation: measured 51.26 kN, 11 % above, bounded below at 8 %."""
    import math

    from perifrac.reference.closed_forms import senb_critical_load
    from perifrac.reference.fem import senb_energy_release

    E, G0 = 22.0e9, 110.0  # the paper's concrete, section 4
    astm = senb_critical_load(E, G0, 0.1, 0.4, 0.05, 1.0)
    narrow = math.sqrt(G0 / senb_energy_release(0.224, 0.1, 0.05, (0.199, 0.201), 0.001, E))
    boxes = math.sqrt(G0 / senb_energy_release(0.224, 0.1, 0.05, (0.194, 0.206), 0.006, E))
    assert abs(narrow / astm - 1.0) < 0.02
    assert boxes > 1.08 * astm
