"""``solver.lps_tangent``: the assembled LPS tangent and Newton-Krylov reach the same
equilibrium, and the option is refused where it does not apply."""

import numpy as np
import pytest

from perifrac.case import from_mapping, load_case
from perifrac.errors import CaseError
from perifrac.run import run_case
from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.static import DEFAULT_LPS_TANGENT, StaticSolve, stiffness_matrix
from tests.conftest import end_loaded_plate

SLAB = "examples/slab_tension.yaml"
#: the slab of issue 16 (nu = 0.25) at dx = 10 mm: 20 x 10 particles and the end layers
LPS = ["discretization.dx=0.01", "material.model=lps", "material.poissons_ratio=0.25"]
#: bonds that never break: at 10 mm the paper's s0 lets the slab tear at its clamped corners
INTACT = ["material.critical_stretch={source: none}"]


def _run(tangent: str, over=(), dx=None):
    grid = [] if dx is None else [f"discretization.dx={dx}"]
    return run_case(load_case(SLAB, [*LPS, *over, *grid, f"solver.lps_tangent={tangent}"]))


def test_both_tangents_reach_the_same_equilibrium():
    """Each run meets Eq. (19), ||psi|| <= beta ||F||, so their displacements differ by at
    most ||A^-1|| (||psi_1|| + ||psi_2||), A the tangent on the unknowns (the force's
    nonlinearity at these strains changes the bound at second order)."""
    runs = {t: _run(t, INTACT) for t in ("assembled", "newton-krylov")}
    a, k = runs["assembled"], runs["newton-krylov"]
    assert np.array_equal(a.state.bond_state, k.state.bond_state)
    info = k.summary["solver_info"]
    assert info["lps_tangent"] == "newton-krylov" and info["krylov_iterations"] > 0
    assert a.summary["solver_info"]["lps_tangent"] == "assembled"
    model = a.model
    solver = StaticSolve(model)
    free = solver.free
    matrix = stiffness_matrix(model, a.state.bond_state)[free][:, free]  # the exact tangent
    held = matrix.diagonal() > 0.0  # a particle that lost every bond stays put in both
    lam_min = np.linalg.eigvalsh(matrix[held][:, held].toarray())[0]
    fixed = model.conditions.fixed.astype(bool).ravel()
    psi = []
    for run in (a, k):
        f = evaluate_force(model, run.state.u, run.state.bond_state).ravel()
        psi.append(np.linalg.norm(f[free]))  # no body force: psi = L u
        ref = np.linalg.norm(f[fixed])  # Eq. (19)'s ||F||: the reactions (StaticSolve)
        assert psi[-1] <= model.settings.solver.beta * ref
    diff = np.linalg.norm((a.state.u - k.state.u).ravel()[free])
    assert diff <= (psi[0] + psi[1]) / lam_min


def test_newton_krylov_is_the_default():
    run = run_case(load_case(SLAB, [*LPS, *INTACT]))
    assert run.summary["solver_info"]["lps_tangent"] == DEFAULT_LPS_TANGENT


def test_lps_tangent_is_refused_for_the_bond_based_model():
    data = end_loaded_plate({"type": "static", "lps_tangent": "newton-krylov"})
    with pytest.raises(CaseError, match=r"solver\.lps_tangent.*material\.model: lps"):
        run_case(from_mapping(data))


def test_lps_tangent_takes_only_its_two_values():
    data = end_loaded_plate({"type": "static", "lps_tangent": "matrix-free"})
    with pytest.raises(CaseError, match="lps_tangent"):
        from_mapping(data)


@pytest.mark.slow
def test_both_tangents_break_the_same_bonds():
    """The slab at dx = 5 mm breaks bonds at the paper's s0 (8 entries at its clamped
    corners, measured): both tangents break the same ones and meet Eq. (19) after, and
    newton-krylov corrects its preconditioner's factor for them (low-rank solves)."""
    runs = {t: _run(t, dx=0.005) for t in ("assembled", "newton-krylov")}
    a, k = runs["assembled"], runs["newton-krylov"]
    assert (a.state.bond_state == 0).any()
    assert np.array_equal(a.state.bond_state, k.state.bond_state)
    beta = a.model.settings.solver.beta
    assert a.summary["residual"] <= beta and k.summary["residual"] <= beta
    assert k.summary["solver_info"]["low_rank_solves"] > 0
