"""Static solver pieces: rigid-body pins, linear solvers, self-equilibrated loads."""

import sys
import types

import numpy as np
import pytest
import scipy.sparse as sp

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from perifrac.solvers import linear
from perifrac.solvers.static import rigid_modes, rigid_pins
from tests.conftest import end_loaded_plate, plate_case


@pytest.mark.parametrize(("dim", "count"), [(2, 3), (3, 6)])
def test_pins_remove_every_rigid_mode(dim, count):
    rng = np.random.default_rng(0)
    pts = rng.random((50, dim))
    pins = rigid_pins(pts, np.zeros((50, dim), dtype=np.uint8))
    assert pins.size == count  # 3 rigid modes in 2D, 6 in 3D
    assert np.linalg.matrix_rank(rigid_modes(pts)[pins]) == count


def test_no_pins_when_clamped():
    pts = np.random.default_rng(1).random((30, 2))
    fixed = np.zeros((30, 2), dtype=np.uint8)
    fixed[:3] = 1
    assert rigid_pins(pts, fixed).size == 0


@pytest.mark.parametrize("name", ["splu", "amg-cg", "pardiso"])
def test_linear_solvers_agree(name):
    if not linear.available(name):
        pytest.skip(f"{name} not installed")
    n = 200
    lap = sp.diags(
        [-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr"
    ) + sp.identity(n, format="csr")
    b = np.arange(n, dtype=float)
    x = linear.factor(name, lap.tocsr(), np.ones((n, 1))).solve(b)
    np.testing.assert_allclose(lap @ x, b, rtol=1e-8, atol=1e-8)


def _sheared_plate(perturbation: float) -> dict:
    """A 20 x 20 mm plate in pure shear on its four sides (the mode II plate's loading,
    examples/mode2_plate.yaml: square, so that the side layers' lever arms balance), on a
    lattice perturbed by up to ``perturbation`` dx."""
    data = plate_case(solver={"type": "static", "linear_solver": "splu"})
    data["geometry"]["size"] = [0.02, 0.02]
    data["geometry"]["perturbation"] = perturbation
    data["geometry"]["seed"] = 4
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": [1.0e6, 0.0]},
        {"type": "traction", "boundary": "bottom", "traction": [-1.0e6, 0.0]},
        {"type": "traction", "boundary": "right", "traction": [0.0, 1.0e6]},
        {"type": "traction", "boundary": "left", "traction": [0.0, -1.0e6]},
    ]
    return data


def test_self_equilibrated_loads_on_a_perturbed_lattice_are_balanced_not_refused(build):
    """On a perturbed lattice the shear tractions act at moved particles, so their moments
    are out of balance by the offsets' lever arms: the solver removes that rigid part of the
    load (least norm, over the loaded particles) instead of refusing the case."""
    lattice = from_mapping(_sheared_plate(0.0))
    perturbed = from_mapping(_sheared_plate(0.3))
    plain = run_case(lattice)
    moved = run_case(perturbed)
    assert moved.summary["status"] == "completed"
    # the pins carry only the second-order couple of the loads on the deformed body, as on
    # the lattice itself (test_self_equilibrated_tension_without_supports)
    assert moved.summary["solver_info"]["pin_reaction"] < 1e-5
    b = moved.model.conditions.b_load
    modes = rigid_modes(moved.model.lattice.points)
    f = b.ravel() * moved.model.volume
    assert np.all(np.abs(modes.T @ f) <= 1e-8 * (np.abs(modes).T @ np.abs(f)))
    # the change is small: the same particles loaded, the total shear within 1 % per side
    before = plain.model.conditions.b_load
    assert np.array_equal(b != 0.0, before != 0.0)
    np.testing.assert_allclose(np.abs(b).sum(axis=0), np.abs(before).sum(axis=0), rtol=1e-2)
    # and nothing changes on the lattice itself, balanced to round-off already
    assert np.array_equal(before, build(_sheared_plate(0.0)).conditions.b_load)


def test_an_unbalanced_load_on_a_perturbed_lattice_is_still_refused():
    data = _sheared_plate(0.3)
    data["boundary_conditions"] = data["boundary_conditions"][:1]  # the top shear alone
    with pytest.raises(CaseError, match="move the body rigidly"):
        run_case(from_mapping(data))


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_self_equilibrated_tension_without_supports(dimension):
    three = dimension == "3d"
    data = plate_case(dimension)
    zero = [0.0] * (2 if three else 1)
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "left", "traction": [-1.0e6] + zero},
        {"type": "traction", "boundary": "right", "traction": [1.0e6] + zero},
    ]
    data["solver"] = {"type": "static", "linear_solver": "splu"}
    result = run_case(from_mapping(data))
    s = result.summary
    assert s["status"] == "completed"
    assert s["solver_info"]["pinned_dofs"] == (6 if three else 3)
    assert s["residual"] <= 5e-7  # paper Eq. (19)
    # the pins carry only the second-order couple of the dead loads on the deformed body
    assert s["solver_info"]["pin_reaction"] < 1e-5
    u = result.state.u
    assert u[:, 0].max() - u[:, 0].min() > 0.0


def test_a_loose_particle_does_not_stop_the_solve():
    from perifrac.run import prepare

    data = end_loaded_plate({"type": "static", "linear_solver": "splu"})
    case = from_mapping(data)
    intact = run_case(case)
    model, dt = prepare(case)
    # cut every bond of one interior particle, both entries of each: it is loose
    lone = int(np.argmin(np.linalg.norm(model.lattice.points - [0.02, 0.01], axis=1)))
    rows = model.bonds.rows()
    model.bonds.state0[(rows == lone) | (model.bonds.indices == lone)] = 0
    loose = run_case(case, prepared=(model, dt))
    assert loose.summary["status"] == "completed"
    assert loose.summary["residual"] <= 5e-7  # paper Eq. (19)
    np.testing.assert_array_equal(loose.state.u[lone], 0.0)  # left where it was
    # the plate with a hole of one particle stretches a little more than the intact one
    tip = model.lattice.points[:, 0].argmax()
    assert loose.state.u[tip, 0] > intact.state.u[tip, 0]


def test_crack_growth_rules_change_the_cost_not_the_result(monkeypatch):
    """The low-rank correction of the factor for broken bonds, CG on a stale factor with
    PARDISO without refinement, inexact-Newton CG and early refactoring (static.py), and the
    exact rules before them all find the same loads and break the same bonds: the mode I
    plate at dx = 10 mm."""
    pytest.importorskip("pypardiso")
    from pathlib import Path

    from perifrac.case import load_case
    from perifrac.solvers import static, systems

    root = Path(__file__).resolve().parents[3]

    def search():
        case = load_case(
            root / "examples" / "mode1_plate.yaml",
            ["discretization.dx=0.01", "solver.post_failure=null", "solver.linear_solver=pardiso"],
        )
        res = run_case(case, None, quiet=True)
        cl = res.summary["critical_load"]
        info = res.summary["solver_info"]
        loads = (cl["first_damage"], cl["last_stable"], cl["value"])
        return loads, res.state.bond_state.copy(), info, res.state.u.copy()

    loads, bonds, info, u = search()
    monkeypatch.setattr(systems, "LOW_RANK_MAX", 0)  # CG on the stale factor instead
    loads_cg, bonds_cg, info_cg, u_cg = search()
    monkeypatch.setattr(linear, "PARDISO_REFINEMENT", 2)  # the earlier rules
    monkeypatch.setattr(static, "FORCING", linear.CG_RTOL)
    monkeypatch.setattr(systems, "STALE_ITERATIONS", systems.REFACTOR_AFTER)
    loads_exact, bonds_exact, info_exact, u_exact = search()
    assert loads == loads_cg == loads_exact
    np.testing.assert_array_equal(bonds, bonds_exact)
    np.testing.assert_array_equal(bonds_cg, bonds_exact)
    # displacements agree to well within what Eq. 19 allows (beta = 5e-7 on the forces)
    for other in (u, u_cg):
        np.testing.assert_allclose(other, u_exact, rtol=0.0, atol=1e-5 * np.abs(u_exact).max())
    # the point of the rules: the low-rank update needs no CG and fewer factorisations, and
    # inexact CG fewer iterations than exact CG (measured 266 against 1056)
    assert info["pcg_iterations"] == 0 and info["low_rank_solves"] > 0
    assert info["factorisations"] < info_cg["factorisations"]
    assert info_cg["pcg_iterations"] < info_exact["pcg_iterations"]


def test_a_failed_cg_refactors_and_the_next_change_tries_cg_again(monkeypatch):
    """After CG on a stale factor fails (REFACTOR_AFTER iterations), the matrix is factored
    afresh, and the next change of bonds is solved by CG on that new factor, not refactored
    at once: the STALE_ITERATIONS rule counts the last CG on the factor in use."""
    from perifrac.run import prepare
    from perifrac.solvers import static, systems

    data = plate_case()
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "left", "traction": [-1.0e6, 0.0]},
        {"type": "traction", "boundary": "right", "traction": [1.0e6, 0.0]},
    ]
    data["solver"] = {"type": "static", "linear_solver": "splu"}
    monkeypatch.setattr(systems, "LOW_RANK_MAX", 0)  # the CG path (non-additive materials)
    model, dt = prepare(from_mapping(data))
    state = static.StaticSolve.init(model, dt)
    solver = static.StaticSolve(model)
    rhs = np.ones(solver.free.size)
    solver._solve_system(state, rhs, 1e-10)
    assert solver.linear.factorisations == 1

    def fails(a, b, old, maxiter, rtol=linear.CG_RTOL):
        return None, maxiter  # CG ran out of iterations

    real_cg = linear.preconditioned_cg
    monkeypatch.setattr(linear, "preconditioned_cg", fails)
    state.bond_state[0] = 0  # a bond breaks: the factor is stale
    solver._solve_system(state, rhs, 1e-10)
    assert solver.linear.factorisations == 2  # refactored after the failed CG

    monkeypatch.setattr(linear, "preconditioned_cg", real_cg)
    state.bond_state[1] = 0  # another bond breaks
    x = solver._solve_system(state, rhs, 1e-10)
    assert solver.linear.factorisations == 2  # CG on the fresh factor, no refactor
    assert solver.linear.pcg_iterations > 0
    a = solver.linear.matrix_for(state.bond_state)
    np.testing.assert_allclose(a @ x, rhs, rtol=0.0, atol=1e-8 * np.abs(rhs).max())


def test_reactions_reuse_the_equilibrium_force(monkeypatch):
    """The static solver's last residual force is L u of the state it leaves, so the
    reactions take it instead of evaluating the force again (issue 15), with the same bits."""
    from perifrac.solvers import forcing

    data = end_loaded_plate({"type": "static", "linear_solver": "splu"})
    result = run_case(from_mapping(data))
    model, st = result.model, result.state
    fresh = forcing.evaluate_force(model, st.u, st.bond_state)
    calls = []
    real = forcing.evaluate_force
    monkeypatch.setattr(forcing, "evaluate_force", lambda *a: calls.append(1) or real(*a))
    assert forcing.current_force(model, st) is st.force
    assert not calls  # reused, not evaluated
    np.testing.assert_array_equal(st.force, fresh)  # bit for bit what an evaluation gives
    st.u[0, 0] += 1e-9  # another displacement: the kept force no longer applies
    np.testing.assert_array_equal(
        forcing.current_force(model, st), real(model, st.u, st.bond_state)
    )
    assert calls == [1]


def _spring_chain(name: str, n: int):
    """(A0, spring): a chain of n unknowns with unit springs and unit grounding, CSR, and
    spring(i, j, k) = k a a^T, a = e_i - e_j (a spring between unknowns i and j); skips the
    test where the solver ``name`` is not installed."""
    if not linear.available(name):
        pytest.skip(f"{name} not installed")
    lap = sp.diags(
        [-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr"
    ) + sp.identity(n, format="csr")

    def spring(i, j, k):
        a = sp.csr_matrix(([1.0, -1.0], ([i, j], [0, 0])), shape=(n, 1))
        return k * (a @ a.T)

    return lap.tocsr(), spring


@pytest.mark.parametrize("name", ["splu", "pardiso"])
def test_low_rank_correction_solves_the_corrected_matrix(name):
    """Woodbury's identity on a factor of A0 solves (A0 + D) x = b for a D of few nonzero rows,
    singular itself (a bond's rank-one stiffness), grown in two updates."""
    n = 300
    rng = np.random.default_rng(3)
    lap, spring = _spring_chain(name, n)
    fix = linear.LowRankCorrection(linear.factor(name, lap), n)

    def bond(i, j, k):  # a broken spring between unknowns i and j
        return spring(i, j, -k)

    d = bond(10, 11, 0.5) + bond(40, 41, 0.7)
    fix.update(d)
    b = rng.standard_normal(n)
    np.testing.assert_allclose((lap + d) @ fix.solve(b), b, rtol=0, atol=1e-10)
    d = d + bond(11, 12, 0.3) + bond(200, 250, 0.9)
    fix.update(d)
    assert fix.rank == 7  # rows 10, 11, 12, 40, 41, 200, 250
    np.testing.assert_allclose((lap + d) @ fix.solve(b), b, rtol=0, atol=1e-10)
    two = rng.standard_normal((n, 2))  # several right-hand sides at once (gauge control)
    np.testing.assert_allclose((lap + d) @ fix.solve(two), two, rtol=0, atol=1e-10)
    d = d + bond(100, 101, -0.4)  # a stiffness that grows back (a bond compressed again)
    fix.update(d)
    np.testing.assert_allclose((lap + d) @ fix.solve(b), b, rtol=0, atol=1e-10)


def test_scaled_stiffness_is_the_sum_of_the_scaled_bonds():
    """The secant path's matrix: each bond entry's stiffness times its weight. A weight of 1
    everywhere gives the unscaled matrix bit for bit, and the weights' matrix is linear in
    them: A(w1 + w2) = A(w1) + A(w2) to round-off, and A of a weight on one bond's two entries
    only is that bond's block, w k e e^T."""
    from perifrac.run import prepare
    from perifrac.solvers.static import stiffness_matrix

    model, _ = prepare(from_mapping(end_loaded_plate({"type": "static"})))
    state = model.bonds.state0
    nb = model.bonds.n_entries
    plain = stiffness_matrix(model, state)
    ones = stiffness_matrix(model, state, scale=np.ones(nb))
    assert (plain != ones).nnz == 0
    rng = np.random.default_rng(7)
    w1, w2 = rng.uniform(-0.1, 1.0, nb), rng.uniform(0.0, 1.0, nb)
    both = stiffness_matrix(model, state, scale=w1 + w2)
    apart = stiffness_matrix(model, state, scale=w1) + stiffness_matrix(model, state, scale=w2)
    assert abs(both - apart).max() <= 1e-12 * abs(plain).max()
    k = int(np.flatnonzero(state == 1)[50])
    i, j = model.bonds.rows()[k], model.bonds.indices[k]
    pair = (model.bonds.rows() == j) & (model.bonds.indices == i)
    w = np.zeros(nb)
    w[[k, *np.flatnonzero(pair)]] = 0.3
    one = stiffness_matrix(model, state, scale=w).tocsr()
    one.eliminate_zeros()
    d = model.dim
    assert set(np.unique(one.nonzero()[0] // d)) == {i, j}
    assert abs(one - one.T).max() <= 1e-15 * abs(one).max()  # symmetric
    full = plain[i * d : (i + 1) * d][:, j * d : (j + 1) * d].toarray()
    np.testing.assert_allclose(one[i * d : (i + 1) * d][:, j * d : (j + 1) * d].toarray(),
                               0.3 * full, rtol=1e-12)  # fmt: skip


def test_changed_entries_assemble_what_the_whole_body_does():
    """The low-rank correction's D from the changed entries alone
    (``entry_stiffness_coo``, issue 30's factor kept over a path) equals the whole body's
    matrix of the same weights (the others 0) to round-off."""
    from perifrac.run import prepare
    from perifrac.solvers.static import StaticSolve, stiffness_matrix
    from perifrac.solvers.systems import weighted

    model, _ = prepare(from_mapping(end_loaded_plate({"type": "static"})))
    solver = StaticSolve(model)
    nb = model.bonds.n_entries
    rng = np.random.default_rng(11)
    change = np.zeros(nb)
    picked = rng.choice(nb, 40, replace=False)
    change[picked] = rng.uniform(-1.0, 0.5, picked.size)
    fast = solver._change_matrix(change)
    whole = stiffness_matrix(model, weighted(change), scale=change)
    assert fast.shape == whole.shape
    assert abs(fast - whole).max() <= 1e-13 * abs(whole).max()


@pytest.mark.parametrize("name", ["splu", "pardiso"])
def test_canonical_correction_solves_alike_however_it_got_there(name):
    """Two corrections of one factor brought to the same D along different updates (rows come
    in another order, some come and go) solve to the bit alike, and solve (A0 + D) x = b: a
    path that keeps its factor over its steps resumes from a checkpoint bit for bit."""
    n = 400
    rng = np.random.default_rng(5)
    lap, bond = _spring_chain(name, n)
    base = linear.factor(name, lap)

    pairs = [(int(i), int(i) + 1) for i in rng.choice(n - 1, 30, replace=False)]
    final = sum(bond(i, j, -0.4) for i, j in pairs)
    one = linear.CanonicalCorrection(base, n, keep=64)
    one.update(final)
    other = linear.CanonicalCorrection(base, n, keep=64)
    for k in range(0, len(pairs), 7):  # a few rows at a time, in another order
        other.update(sum(bond(i, j, -0.4) for i, j in pairs[::-1][: k + 7]) + bond(3, 300, 0.2))
    other.update(final)
    b = rng.standard_normal((n, 2))
    x = one.solve(b)
    assert np.array_equal(x, other.solve(b))
    np.testing.assert_allclose((lap + final) @ x, b, rtol=0, atol=1e-10)


def test_an_indefinite_tangent_is_factored_where_the_solver_can():
    """A symmetric indefinite matrix (a softening tangent past a limit point): PARDISO's
    LDL^T and SuperLU solve it; CHOLMOD, a Cholesky factor only, refuses it."""
    n = 50
    a = sp.diags([np.linspace(-1.0, 3.0, n), 0.1 * np.ones(n - 1), 0.1 * np.ones(n - 1)],
                 [0, -1, 1], format="csr")  # fmt: skip
    assert np.linalg.eigvalsh(a.toarray()).min() < 0.0  # indefinite
    b = np.random.default_rng(2).standard_normal(n)
    for name in linear.INDEFINITE:
        if linear.available(name):
            x = linear.factor(name, a, indefinite=True).solve(b)
            np.testing.assert_allclose(a @ x, b, rtol=0, atol=1e-9)
    with pytest.raises(RuntimeError, match="positive definite"):
        linear.factor("cholmod", a, indefinite=True)


def test_a_bond_intact_again_refactors_instead_of_correcting():
    """The low-rank correction covers bonds broken since the factorisation only: a bond
    broken then but intact now (a search gone back to its last stable state) has the matrix
    factored anew, and the solve is that of the current bonds."""
    from perifrac.run import prepare
    from perifrac.solvers import static

    data = end_loaded_plate({"type": "static", "linear_solver": "splu"})
    model, dt = prepare(from_mapping(data))
    state = static.StaticSolve.init(model, dt)
    solver = static.StaticSolve(model)
    rhs = np.ones(solver.free.size)
    k = int(np.flatnonzero(model.bonds.state0 == 1)[100])
    i, j = model.bonds.rows()[k], model.bonds.indices[k]
    pair = (model.bonds.rows() == j) & (model.bonds.indices == i)
    state.bond_state[[k, *np.flatnonzero(pair)]] = 0  # one bond broken, both entries
    solver._solve_system(state, rhs, 1e-10)
    assert solver.linear.factorisations == 1
    state.bond_state[:] = model.bonds.state0  # intact again
    x = solver._solve_system(state, rhs, 1e-10)
    assert solver.linear.factorisations == 2
    a = solver._assemble(state.bond_state)
    np.testing.assert_allclose(a @ x, rhs, rtol=0, atol=1e-8 * np.abs(rhs).max())


def test_cg_breakdown_is_an_arithmetic_error():
    """CG on a singular operator (a body come loose) breaks down with p.Ap = 0; the search
    takes the ArithmeticError as a failed linear solve, as a factorisation's RuntimeError,
    instead of passing NaN to the preconditioner's solve."""
    singular = sp.csr_matrix((3, 3))  # A p = 0 for every p
    identity = linear.factor("splu", sp.identity(3, format="csc"))
    with pytest.raises(ArithmeticError, match="broke down"):
        linear.preconditioned_cg(singular, np.ones(3), identity, maxiter=10)


def test_the_whole_bodys_pins_on_one_rank_are_the_serial_pins():
    # solvers.static.distributed_pins: chosen on the whole body (Model.whole), kept where this
    # rank owns them; one process owns every particle, so they are rigid_pins' own
    from perifrac.build import build_model
    from perifrac.solvers.static import distributed_pins

    model = build_model(from_mapping(plate_case()))  # free: 3-2-1 pins
    fixed = model.conditions.fixed.astype(bool)
    pins = rigid_pins(model.lattice.points, fixed)
    assert pins.size == 3
    assert np.array_equal(distributed_pins(model, fixed), pins)


def test_rigid_modes_about_their_own_mean_are_the_default():
    pts = np.random.default_rng(2).random((40, 3))
    assert np.array_equal(rigid_modes(pts, pts.mean(axis=0)), rigid_modes(pts))


def test_several_ranks_need_petsc_and_petsc_takes_brittle_bonds_only():
    # the refusals before a run (StaticSolve.check_ranks, check_petsc), each one line naming
    # the key: several ranks with another linear solver, path following on several ranks,
    # softening bonds with PETSc (in one process too)
    from perifrac.schema import StaticSolver
    from perifrac.solvers.static import StaticSolve
    from tests.conftest import softening_notched_bar

    with pytest.raises(CaseError, match="petsc") as err:
        StaticSolve.check_ranks(StaticSolver(type="static"), 2)
    assert err.value.key == "solver.linear_solver"
    for name in ("petsc", "petsc-mumps"):  # taken
        StaticSolve.check_ranks(StaticSolver(type="static", linear_solver=name), 2)
    StaticSolve.check_ranks(StaticSolver(type="static"), 1)
    data = softening_notched_bar()
    data["solver"]["linear_solver"] = "petsc"
    with pytest.raises(CaseError, match="path following runs on one process") as err:
        StaticSolve.check_ranks(from_mapping(data).solver, 2)
    assert err.value.key == "solver.control"
    data["solver"].pop("control")
    with pytest.raises(CaseError, match="softening bonds with solver.linear_solver: petsc"):
        run_case(from_mapping(data), None)


def test_petsc_mumps_on_a_petsc_without_mumps_is_refused_in_one_line(monkeypatch, tmp_path):
    # check_petsc asks the PETSc that petsc4py loads whether it has MUMPS (PyPI's sources,
    # `make petsc`, build it without Fortran, so without MUMPS); a stand-in PETSc without it
    # gives the refusal before anything is written, whether or not petsc4py is installed
    sys_ = types.SimpleNamespace(
        hasExternalPackage=lambda name: False, getVersion=lambda: (3, 26, 2)
    )
    fake = types.ModuleType("petsc4py")
    fake.PETSc = types.SimpleNamespace(Sys=sys_)
    monkeypatch.setitem(sys.modules, "petsc4py", fake)
    monkeypatch.setattr(linear, "available", lambda name: True)
    case = from_mapping(end_loaded_plate({"type": "static", "linear_solver": "petsc-mumps"}))
    with pytest.raises(CaseError, match=r"built with MUMPS, and this one \(3\.26\.2\)") as err:
        run_case(case, tmp_path / "run")
    assert err.value.key == "solver.linear_solver" and "\n" not in str(err.value)
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("dim", [2, 3])
def test_the_whole_bodys_free_motion_on_one_rank_is_the_serial_one(dim):
    # rigid.DistributedFreeMotion: its reductions over one process give FreeMotion's fit
    # (the free basis from the held rows' Gram matrix instead of their SVD: the same span)
    from perifrac.serial import SERIAL
    from perifrac.solvers.rigid import DistributedFreeMotion, FreeMotion

    rng = np.random.default_rng(3)
    pts = rng.random((60, dim))
    fixed = np.zeros((60, dim), dtype=bool)
    fixed[0, 0] = True  # one held component: the other motions stay free
    u = 1e-3 * rng.standard_normal((60, dim)) + 0.01 * rigid_modes(pts)[:, -1].reshape(60, dim)
    serial, whole = FreeMotion(pts, fixed, None), DistributedFreeMotion(pts, fixed, None, SERIAL)
    assert whole.free == serial.free == (2 if dim == 2 else 5)
    (c1, f1), (c2, f2) = serial.measure(u), whole.measure(u)
    np.testing.assert_allclose(c2, c1, rtol=1e-10, atol=1e-14)
    assert f2 == pytest.approx(f1, rel=1e-10)
    a, b = u.copy(), u.copy()
    serial.remove(a, c1)
    whole.remove(b, c2)
    np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-13)


def _clamped_block(solver: dict) -> dict:
    """:func:`end_loaded_plate` in 3D (40 x 20 x 16 mm at dx = 2 mm): clamped on the left,
    pulled along x on the right."""
    data = end_loaded_plate(solver)
    data["dimension"] = "3d"
    data["geometry"]["size"] = [0.04, 0.02, 0.016]
    data["boundary_conditions"][0]["uz"] = 0.0
    data["boundary_conditions"][1]["total"] = [1.0e3, 0.0, 0.0]
    return data


def test_pardiso_memory_bounds_its_factor():
    # PARDISO's symbolic analysis (phase 11) of the 3D block: its factor holds A's upper
    # triangle and more (fill), and its peak memory report holds the factor's numbers
    if not linear.available("pardiso"):
        pytest.skip("pardiso not installed")
    from perifrac.build.assembly import build_model
    from perifrac.solvers.static import stiffness_matrix

    model = build_model(from_mapping(_clamped_block({"type": "static"})))
    a = stiffness_matrix(model, model.bonds.state0)
    free = ~model.conditions.fixed.astype(bool).ravel()
    a = a[free][:, free].tocsr()
    need, factor_entries = linear.pardiso_memory(a)
    assert factor_entries > sp.triu(a).nnz
    assert need >= 8 * factor_entries


def test_a_factor_that_would_not_fit_is_refused_before_the_run(monkeypatch):
    # StaticSolve.check (in prepare, before anything is written) asks PARDISO's analysis
    # above DIRECT_CHECK_ENTRIES: here for every matrix, with the memory available made
    # 1 MiB; a one-line CaseError naming the key and PETSc (force lifts the model's own
    # estimate, perifrac.resources, only)
    if not linear.available("pardiso"):
        pytest.skip("pardiso not installed")
    from perifrac import process
    from perifrac.run.preparation import prepare
    from perifrac.solvers import static

    monkeypatch.setattr(static, "DIRECT_CHECK_ENTRIES", 0)
    data = _clamped_block({"type": "static", "linear_solver": "pardiso"})
    prepare(from_mapping(data))  # it fits in the memory there is
    monkeypatch.setattr(process, "available_memory", lambda: 2**20)
    with pytest.raises(CaseError, match=r"PARDISO would need about .* GiB.*petsc") as err:
        prepare(from_mapping(data), force=True)
    assert err.value.key == "solver.linear_solver"
    assert "\n" not in str(err.value)


def test_the_static_solver_runs_over_a_linear_system_that_corrects_broken_bonds():
    # the seam (perifrac.solvers.systems): the solver's system solves A(bond states); a
    # bond broken since the factorisation is taken by the low-rank correction (no new
    # factor), and the solution is a fresh system's of the broken bonds to round-off
    from perifrac.run import prepare
    from perifrac.solvers import static, systems

    data = end_loaded_plate({"type": "static", "linear_solver": "splu"})
    model, dt = prepare(from_mapping(data))
    solver = static.StaticSolve(model)
    system = solver.linear
    assert isinstance(system, systems.FactoredSystem)
    assert isinstance(system, systems.LinearSystem)
    rhs = np.ones(solver.free.size)
    state = model.bonds.state0.copy()
    system.solve(state, rhs, 1e-10)
    k = int(np.flatnonzero(state == 1)[100])
    i, j = model.bonds.rows()[k], model.bonds.indices[k]
    pair = (model.bonds.rows() == j) & (model.bonds.indices == i)
    state[[k, *np.flatnonzero(pair)]] = 0  # one bond broken, both entries
    x = system.solve(state, rhs, 1e-10)
    assert (system.factorisations, system.low_rank_solves) == (1, 1)
    fresh = static.StaticSolve(model).linear
    y = fresh.solve(state, rhs, 1e-10)
    assert fresh.factorisations == 1 and fresh.low_rank_solves == 0
    np.testing.assert_allclose(x, y, rtol=0.0, atol=1e-10 * np.abs(y).max())


def test_amg_cg_gives_the_same_bits_every_time_and_keeps_the_callers_random_state():
    # pyamg's setup draws a random start vector (AmgFactor seeds it, linear.AMG_SEED): two
    # setups of one matrix solve to the same bits; numpy's global stream goes on as it was
    if not linear.available("amg-cg"):
        pytest.skip("amg-cg not installed")
    n = 2000  # a spring chain, grounded by weak springs (SPD), and any right-hand side
    lap = sp.diags(
        [-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr"
    ) + 1e-3 * sp.identity(n, format="csr")
    b = np.sin(np.arange(n, dtype=float))
    # numpy's legacy global stream: the one pyamg draws from
    np.random.seed(7)  # noqa: NPY002
    expected = np.random.rand(3)  # noqa: NPY002
    np.random.seed(7)  # noqa: NPY002
    first = linear.factor("amg-cg", lap.tocsr(), np.ones((n, 1))).solve(b)
    assert np.array_equal(np.random.rand(3), expected)  # noqa: NPY002
    second = linear.factor("amg-cg", lap.tocsr(), np.ones((n, 1))).solve(b)
    assert np.array_equal(first, second)
