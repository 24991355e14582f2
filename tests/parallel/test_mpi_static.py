"""The static solver on PETSc (issue 34): serially and on 2 MPI ranks, against PARDISO.

CG with GAMG solves to a relative residual of 1e-12 (``linear.CG_RTOL``), so the PETSc runs
agree with the direct solve to round-off of that order, not bitwise: the tip displacements
are compared to 1e-8 relative (the issue's bound). The critical-load search takes the same
loads and breaks the same bonds, as its decisions are far from round-off. Each case runs
with ``petsc`` (CG, GAMG) and, where PETSc was built with MUMPS, with ``petsc-mumps`` (CG on
MUMPS's Cholesky factor: a fresh factor converges in one iteration, a stale one in a few).

Marked ``petsc``: run by ``make test-petsc`` (after ``make petsc``, MUMPS skipped) and
``make test-petsc-mumps`` (after ``make petsc-mumps``), not by ``make test``.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import yaml

from perifrac.case import from_mapping, load_case
from perifrac.run import run_case
from tests.parallel.test_mpi import DRIVER, HAVE_MPI4PY, MPIEXEC, RANKS, ROOT, SRC

try:
    import petsc4py  # noqa: F401

    HAVE_PETSC = True
except ImportError:
    HAVE_PETSC = False

pytestmark = [
    pytest.mark.petsc,
    pytest.mark.skipif(
        not (HAVE_PETSC and HAVE_MPI4PY and Path(MPIEXEC).is_file()),
        reason="needs petsc4py, mpi4py and mpiexec (`make petsc`)",
    ),
]

#: the issue's bound on the PETSc runs' tip displacement against PARDISO's, relative
AGREE = 1e-8
#: PETSc's two linear solvers; petsc-mumps runs where PETSc has MUMPS
#: (:func:`perifrac.solvers.distributed.has_mumps`)
SOLVERS = ("petsc", "petsc-mumps")


def solvers() -> list[str]:
    """The PETSc solvers this installation has (asked in the test, not at collection, where
    it would start PETSc in every pytest process)."""
    from perifrac.solvers.distributed import has_mumps

    return [s for s in SOLVERS if s == "petsc" or has_mumps()]


def need(solver: str) -> None:
    """Skip a test of ``petsc-mumps`` on a PETSc without MUMPS."""
    if solver not in solvers():
        pytest.skip("this PETSc has no MUMPS (`make petsc-mumps`, docs/parallel.md)")


def cantilever() -> tuple[str, list[str]]:
    """The flagship cantilever (paper section 4.1) at dx = 1 mm, the issue's: 200,600
    particles, 400k unknowns (VTK frames off)."""
    path = str(Path(ROOT) / "examples" / "cantilever_elastic.yaml")
    return path, ["discretization.dx=0.001", "output.vtk=false", "output.plots=false"]


def block_with_hole() -> dict:
    """A 3D block 40 x 20 x 10 mm with a through hole of 5 mm radius along z, clamped on a
    fictitious layer at its left end, its right end loaded in tension and bending."""
    return {
        "name": "block_hole",
        "dimension": "3d",
        "geometry": {
            "size": [0.04, 0.02, 0.01],
            "holes": [{"center": [0.02, 0.01, 0.005], "radius": 0.005, "axis": "z"}],
            "fictitious_layers": ["left"],
        },
        "discretization": {"dx": 0.001},
        "material": {"youngs_modulus": 22e9, "density": 2400.0, "fracture_energy": 110.0},
        "sets": {"clamp": {"fictitious": "left"}, "end": {"boundary": "right"}},
        "boundary_conditions": [
            {
                "type": "displacement",
                "set": "clamp",
                "ux": 0.0,
                "uy": 0.0,
                "uz": 0.0,
                "scale": "none",
            },  # fmt: skip
            {"type": "force", "set": "end", "total": [200.0, 0.0, -30.0]},
        ],
        "probes": [{"name": "tip", "point": [0.04, 0.01, 0.005]}],
        "solver": {"type": "static", "increments": 1},
        "output": {"vtk_frames": 2, "plots": False},
    }


def plate_search() -> tuple[str, list[str]]:
    """The mode I plate's critical-load search (paper section 4.3) at dx = 4 mm: 6,400
    particles, held by the rigid-body pins."""
    return str(Path(ROOT) / "examples" / "mode1_plate.yaml"), ["discretization.dx=0.004"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each case serially with PARDISO and with PETSc (in this process), and on 2 ranks with
    PETSc, the 2-rank runs in one launch."""
    root = tmp_path_factory.mktemp("petsc")
    cmds = []
    for name, example in (("cantilever", cantilever), ("search", plate_search)):
        path, sets = example()
        run_case(load_case(path, sets), root / name / "pardiso")
        for solver in solvers():
            chosen = [*sets, f"solver.linear_solver={solver}"]
            run_case(load_case(path, chosen), root / name / solver)
            flags = [a for s in chosen for a in ("--set", s)]
            out = str(root / name / f"{solver}-mpi")
            cmds.append(["run", path, *flags, "--out", out, "--quiet"])
    for name, make in (("block_hole", block_with_hole),):
        data = make()
        run_case(from_mapping(data), root / name / "pardiso")
        for solver in solvers():
            data["solver"]["linear_solver"] = solver
            run_case(from_mapping(data), root / name / solver)
            case = root / f"{name}-{solver}.yaml"
            case.write_text(yaml.safe_dump(data))
            out = str(root / name / f"{solver}-mpi")
            cmds.append(["run", str(case), "--out", out, "--quiet"])
    args = [a for cmd in cmds for a in [*cmd, "--"]]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    out = subprocess.run(
        [MPIEXEC, "-n", str(RANKS), sys.executable, DRIVER, *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    codes = json.loads(out.stdout.strip().splitlines()[-1])["codes"]
    assert codes == [0] * len(cmds), out.stderr
    return root


def _summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("name", ["cantilever", "block_hole"])
def test_the_tip_moves_as_with_pardiso_on_one_and_two_ranks(runs, name, solver):
    need(solver)
    direct = _summary(runs / name / "pardiso")
    assert direct["solver_info"]["linear_solver"] == "pardiso"
    ref = direct["probes"]["tip"]
    size = max(abs(v) for v in ref.values())
    assert size > 0.0
    for run, ranks in ((solver, 1), (f"{solver}-mpi", RANKS)):
        s = _summary(runs / name / run)
        info = s["solver_info"]
        assert info["linear_solver"] == solver
        assert info.get("ranks") == ranks
        for key, value in ref.items():
            assert abs(s["probes"]["tip"][key] - value) <= AGREE * size, (run, key)
        if solver == "petsc-mumps":  # one factor, and CG on it converges at once: one
            # iteration a Newton solve (the static solver's steps)
            assert info["pc_setups"] == 1 and info["ksp_iterations"] <= s["steps"], run


@pytest.mark.parametrize("solver", SOLVERS)
def test_the_critical_load_search_breaks_the_same_bonds_on_two_ranks(runs, solver):
    need(solver)
    direct = _summary(runs / "search" / "pardiso")
    assert direct["critical_load"]["value"] is not None
    assert direct["broken_bonds"] > 0
    for run in (solver, f"{solver}-mpi"):
        s = _summary(runs / "search" / run)
        for key in ("value", "last_stable", "first_damage", "max_new_broken", "failure_rule"):
            assert s["critical_load"][key] == direct["critical_load"][key], (run, key)
        assert s["broken_bonds"] == direct["broken_bonds"], run
        # the datum: the same free rigid motion removed, by the whole body's reductions
        removed, serial = s["solver_info"]["rigid_motion_removed"], direct["solver_info"]
        assert removed["removals"] == serial["rigid_motion_removed"]["removals"] > 0, run
        for key in ("translation", "rotation"):
            got, want = np.array(removed[key]), np.array(serial["rigid_motion_removed"][key])
            assert np.abs(got - want).max() <= 1e-6 * np.abs(want).max(), (run, key)
        assert s["solver_info"]["pin_reaction"] == pytest.approx(serial["pin_reaction"], 1e-6)


def _run_block(
    tmp_path: Path, ranks: int, prelude: str = "", petsc_options: str = "", solver: str = "petsc"
):
    """`perifrac run` of :func:`block_with_hole` on PETSc (``solver``) in a fresh process, on
    ``ranks`` MPI ranks where more than one, after the Python ``prelude``; the completed
    process (a hang would run until its timeout)."""
    data = block_with_hole()
    data["solver"]["linear_solver"] = solver
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    if petsc_options:
        env["PETSC_OPTIONS"] = petsc_options
    argv = ["run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o"), "--quiet"]
    code = f"{prelude}from perifrac.cli import main\nraise SystemExit(main({argv!r}))\n"
    launch = [MPIEXEC, "-n", str(ranks)] if ranks > 1 else []
    return subprocess.run(
        [*launch, sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=300 if ranks == 1 else 120,
    )


#: PETSc options that make each solver's solve fail: CG with GAMG capped at 2 iterations;
#: MUMPS's working memory capped at 1 MB a rank (ICNTL(23)), so its factorisation fails
FAILING = {
    "petsc": ("-ksp_max_it 2", "DIVERGED_MAX_IT"),
    "petsc-mumps": ("-mat_mumps_icntl_23 1", "DIVERGED_PC"),  # 3.18: DIVERGED_PCSETUP_FAILED
}


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_ksp_that_diverges_ends_every_rank_in_one_line(tmp_path, solver):
    # KSP fails on every rank at once (its reductions; MUMPS's error is global), the load
    # fails, and the run ends without a hang
    need(solver)
    options, reason = FAILING[solver]
    out = _run_block(tmp_path, RANKS, petsc_options=options, solver=solver)
    assert out.returncode != 0
    lines = [ln for ln in out.stderr.splitlines() if "KSP" in ln]
    assert len(lines) == 1, out.stderr
    assert reason in lines[0], lines[0]


def test_a_linear_solve_that_fails_on_one_rank_alone_ends_every_rank(tmp_path):
    # rank 1 alone raises in its solve while rank 0 is in KSP's reductions: the error is not
    # a failed load (only a KSP divergence, the same on every rank, is), so it goes the
    # run's failure path: that rank prints it once, naming itself, and MPI_Abort ends both
    prelude = (
        "import perifrac.solvers.distributed as dist\n"
        "from perifrac.parallel.comm import world\n"
        "real = dist.PetscSystem.solve_assembled\n"
        "def solve_assembled(self, rhs, rtol=1e-12):\n"
        "    if world().rank == 1: raise RuntimeError('boom on one rank')\n"
        "    return real(self, rhs, rtol)\n"
        "dist.PetscSystem.solve_assembled = solve_assembled\n"
    )
    out = _run_block(tmp_path, RANKS, prelude)
    assert out.returncode != 0
    assert out.stderr.count("boom on one rank (rank 1 of 2, alone: stopping every rank)") == 1


def test_petscs_own_cholesky_is_a_direct_option_on_one_rank(tmp_path, runs):
    # PETSC_OPTIONS choose PETSc's own sparse Cholesky (one rank) in place of CG with GAMG:
    # the 3D block's tip as PARDISO's to round-off of a direct solve, and no GAMG option
    # left unused
    out = _run_block(tmp_path, 1, petsc_options="-ksp_type preonly -pc_type cholesky")
    assert out.returncode == 0, out.stderr
    assert "unused" not in out.stderr and "were not used" not in out.stderr, out.stderr
    direct = _summary(runs / "block_hole" / "pardiso")["probes"]["tip"]
    got = _summary(tmp_path / "o")["probes"]["tip"]
    size = max(abs(v) for v in direct.values())
    for key, value in direct.items():
        assert abs(got[key] - value) <= 1e-12 * size, key


def test_a_stale_mumps_factor_too_far_off_is_factored_anew():
    # petsc-mumps keeps its factor for a new matrix while CG on it converges within
    # REFACTOR_AFTER iterations; on a matrix far from it (every bond's stiffness scaled by
    # s_i s_j, s random in [1, 30]: symmetric, positive definite) the solve stops there and
    # is done again on a fresh factor: the answer of a direct solve, one more factorisation
    need("petsc-mumps")
    import scipy.sparse.linalg as spla

    from perifrac.run import prepare
    from perifrac.solvers.distributed import PetscSystem
    from perifrac.solvers.static import stiffness_matrix
    from perifrac.solvers.systems import REFACTOR_AFTER
    from tests.conftest import end_loaded_plate

    model, _ = prepare(from_mapping(end_loaded_plate({"type": "static"})))
    state = model.bonds.state0
    s = np.random.default_rng(5).uniform(1.0, 30.0, model.n)
    scale = s[model.bonds.rows()] * s[model.bonds.indices]
    changed = state.copy()
    changed[0] = 0  # another key for the system's matrix: the scaled one below
    matrices = {
        state.tobytes(): stiffness_matrix(model, state),
        changed.tobytes(): stiffness_matrix(model, state, scale=scale),
    }
    free = np.flatnonzero(~model.conditions.fixed.astype(bool).reshape(-1))
    system = PetscSystem(model, free, lambda b: matrices[b.tobytes()], direct=True)
    rhs = np.random.default_rng(6).standard_normal(free.size)
    system.solve(state, rhs, 1e-12)
    x = system.solve(changed, rhs, 1e-12)
    a = sp.csr_matrix(matrices[changed.tobytes()])[free][:, free]
    exact = spla.spsolve(a.tocsc(), rhs)
    assert np.abs(x - exact).max() <= 1e-8 * np.abs(exact).max()
    assert system.setups == 2  # the stale factor's solve reached its cap, then a fresh one
    assert system.iterations >= REFACTOR_AFTER
