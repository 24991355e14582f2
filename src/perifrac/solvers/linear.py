"""Pluggable sparse linear solvers for the static solver, picked by size and availability.

Each solver factors (or preconditions) a symmetric positive definite matrix A once and then
solves A x = b for many right-hand sides:

- ``pardiso``: MKL PARDISO through pypardiso, sparse Cholesky (optional: ``perifrac[pardiso]``);
- ``cholmod``: CHOLMOD through scikit-sparse (optional);
- ``amg-cg``: conjugate gradients preconditioned by pyamg's smoothed aggregation, with the
  rigid-body modes as near-null space (optional: ``perifrac[amg]``);
- ``petsc``: PETSc's conjugate gradients preconditioned by its algebraic multigrid (GAMG),
  with the rigid-body modes as near-null space, through petsc4py, serially and on many MPI
  ranks (:mod:`perifrac.solvers.distributed`; optional: ``make petsc``, docs/parallel.md);
- ``petsc-mumps``: the same distributed system factored by MUMPS (Cholesky), through a PETSc
  built with it (optional: ``make petsc-mumps``, docs/parallel.md);
- ``splu``: scipy's SuperLU, always available, the fallback.

``auto`` takes pardiso, then cholmod, then splu below :data:`SPLU_MAX_DOF` unknowns, then
amg-cg, then splu; it never takes petsc or petsc-mumps, which a case names.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib.util
import os

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: above this many unknowns SuperLU's fill-in makes it slower than AMG-CG (2D, m = 3)
SPLU_MAX_DOF = 60_000
#: PARDISO partitions its work for this many threads whatever the real count (iparm 34),
#: which makes its results independent of the thread count (MKL's CNR mode)
PARDISO_CNR_THREADS = 2
#: MKL threads of PARDISO's solve phase (forward and back substitution): one. With more,
#: PARDISO spreads 2 and 4 to 7 right-hand sides over its threads, and the bits of the
#: result depend on how many run (measured on this project's 2-core machine with the SENB
#: and mode I plate stiffnesses: 1, 3 and 8 columns gave the same bits at 1 and 2 threads,
#: 2, 4, 5, 6 and 7 columns did not); on one thread every count gives the sequential
#: path's bits on any machine. Numba's OpenMP threading layer shares MKL's runtime, so
#: NUMBA_NUM_THREADS had set MKL's count too (issue 32). The cost: a 2-column solve at
#: 80k unknowns took 84 ms on one thread against 69 ms on two
PARDISO_SOLVE_THREADS = 1
#: PARDISO's iterative refinement steps per solve (iparm 8): none. Its default, 2, costs a
#: product and another back-substitution each; the plain Cholesky solve's relative residual is
#: 7e-13 on the 1 mm mode I plate (320k unknowns), and it is 2.4 times faster
PARDISO_REFINEMENT = 0
#: mkl_cbwr.h: MKL_CBWR_AUTO, the conditional numerical reproducibility mode perifrac asks for
MKL_CBWR_AUTO = 2
#: relative tolerance of the iterative solves (well below any beta of Eq. 19 in use)
CG_RTOL = 1e-12
#: the linear solvers that solve through PETSc's distributed system (the ones several MPI
#: ranks take)
PETSC_SOLVERS = ("petsc", "petsc-mumps")
#: numpy's random seed for pyamg's setup (AmgFactor): any fixed value makes amg-cg's bits the
#: same from run to run; unseeded, the 4 mm mode I plate's static search gave another sha256
#: of its displacements on every run (its residual 3.2443551e-8 to 3.2443555e-8)
AMG_SEED = 0


def available(name: str) -> bool:
    """Whether the named solver's library is importable."""
    module = {"pardiso": "pypardiso", "cholmod": "sksparse", "amg-cg": "pyamg",
              "petsc": "petsc4py", "petsc-mumps": "petsc4py"}.get(name)  # fmt: skip
    return module is None or importlib.util.find_spec(module) is not None


def choose(name: str, n_dof: int) -> str:
    """Resolve ``auto`` to a solver name; raises ValueError if a named one is missing."""
    if name != "auto":
        if not available(name):
            raise ValueError(f"linear solver {name!r} needs a package that is not installed")
        return name
    for cand in ("pardiso", "cholmod"):
        if available(cand):
            return cand
    if n_dof <= SPLU_MAX_DOF or not available("amg-cg"):
        return "splu"
    return "amg-cg"


class Factor:
    """A factorisation (or preconditioner) of A that solves A x = b."""

    name = "base"

    def solve(self, b: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


class PardisoFactor(Factor):
    """PARDISO's Cholesky factor of a symmetric positive definite A, or with ``indefinite``
    its LDL^T with Bunch-Kaufman pivoting (mtype -2) of a symmetric one that need not be
    definite (a softening tangent past a limit point)."""

    name = "pardiso"

    def __init__(self, a: sp.csr_matrix, indefinite: bool = False):
        import pypardiso

        mtype = -2 if indefinite else 2  # real symmetric indefinite, or positive definite
        self._solver, self._upper = _pardiso(a, mtype)
        try:
            self._solver.factorize(self._upper)
        except pypardiso.pardiso_wrapper.PyPardisoError as exc:
            # a RuntimeError, as the other factorisations raise: the quasi-static solvers
            # report it as a failed load (-4, a zero pivot: a part of the body came loose)
            raise RuntimeError(
                f"PARDISO could not factor the stiffness matrix ({exc}); it is singular when "
                "a part of the body has come loose"
            ) from None
        # set after the factorisation, whose first call fills MKL's defaults (iparm 1 = 0)
        self._solver.set_iparm(8, PARDISO_REFINEMENT)

    def solve(self, b):
        self._solver.set_phase(33)  # solve with the stored factor, no re-check of A
        local = self._solver.libmkl.MKL_Set_Num_Threads_Local
        local.restype = ctypes.c_int
        before = local(ctypes.c_int(PARDISO_SOLVE_THREADS))
        try:
            return self._solver._call_pardiso(self._upper, np.asfortranarray(b))
        finally:
            local(ctypes.c_int(before))  # 0: back to MKL's global setting

    def __del__(self):
        try:
            self._solver.free_memory(everything=True)
        except Exception:  # noqa: BLE001 - best effort at interpreter exit
            pass


def _pardiso(a: sp.csr_matrix, mtype: int):
    """(a PyPardisoSolver of matrix type ``mtype`` set up as perifrac runs PARDISO, the upper
    triangle of ``a`` it takes, sorted CSR)."""
    import pypardiso

    upper = sp.triu(a, format="csr")
    upper.sort_indices()
    with _known_mkl():
        solver = pypardiso.PyPardisoSolver(mtype=mtype, size_limit_storage=0)
    _remember_mkl(solver.libmkl)
    _reproducible_mkl(solver.libmkl)
    # conditional numerical reproducibility: the factorisation is partitioned for a fixed
    # number of threads (iparm 34), so results do not depend on how many actually run
    solver.set_iparm(34, PARDISO_CNR_THREADS)
    return solver, upper


#: the MKL library pypardiso found first in this process (:func:`_remember_mkl`)
_MKL_PATH: list[str] = []


def _remember_mkl(libmkl) -> None:
    """Keep the path of the MKL library pypardiso found, for :func:`_known_mkl`."""
    path = getattr(libmkl, "_name", None)
    if not _MKL_PATH and path and os.path.isfile(path):
        _MKL_PATH.append(path)


@contextlib.contextmanager
def _known_mkl():
    """While a PyPardisoSolver is made, hand it the MKL library found before through its own
    variable ``PYPARDISO_MKL_RT`` (unless the user set it), and take the variable back
    after: each solver otherwise searches the whole of ``sys.prefix`` for MKL, 0.6 s per
    factorisation measured on the development machine (a path-following run of the notched
    bar of tests/physics/test_static_softening.py spent 2.4 of its 4 s there)."""
    name = "PYPARDISO_MKL_RT"
    if not _MKL_PATH or name in os.environ:
        yield
        return
    os.environ[name] = _MKL_PATH[0]
    try:
        yield
    finally:
        os.environ.pop(name, None)


def _reproducible_mkl(libmkl) -> None:
    """MKL's conditional numerical reproducibility in AUTO mode, unless the user chose a mode
    with ``MKL_CBWR``: with iparm 34, PARDISO's results then do not depend on the thread count.

    Set through MKL's API, not the environment. MKL takes it only before its first computation
    in the process (later it returns an error and keeps its mode), so a process that used MKL
    before perifrac keeps the mode it had.
    """
    if "MKL_CBWR" not in os.environ:
        libmkl.MKL_CBWR_Set(MKL_CBWR_AUTO)


def pardiso_memory(a: sp.csr_matrix) -> tuple[int, int]:
    """(bytes, factor entries) that PARDISO's Cholesky factorisation of the symmetric
    positive definite ``a`` needs, from its symbolic analysis alone (phase 11: the
    reordering and the factor's structure, no numbers): MKL's peak memory report,
    max(iparm 15, iparm 16 + iparm 17) KB, and the entries of the factor (iparm 18).

    Measured on the 3D block of benchmarks/bench_petsc.py (dx = 2 mm, m = 3, 2 cores): at
    88k unknowns the report is 2602 MB and the factorisation grew the peak RSS by 2029 MB
    (its factor's 267M entries: 2034 MB), an upper bound by 28 %; at 475k unknowns (161M
    matrix entries) it is 28522 MB, found in 34 s.

    The analysis takes a fraction of a factorisation's time and memory (a few matrix
    copies), so a factor that does not fit is refused before it is tried
    (:meth:`perifrac.solvers.static.StaticSolve.check`)."""
    solver, upper = _pardiso(a, 2)  # as PardisoFactor's, positive definite
    solver._check_A(upper)
    solver.set_phase(11)  # analysis: reordering and symbolic factorisation
    try:
        solver._call_pardiso(upper, np.zeros((upper.shape[0], 1)))
        iparm = solver.iparm.astype(np.int64)
        kib = max(iparm[14], iparm[15] + iparm[16])
        # MKL counts the factor's entries in a 32-bit int: read unsigned (exact below 2^32)
        return int(kib) * 1024, int(solver.iparm[17:18].view(np.uint32)[0])
    finally:
        solver.free_memory(everything=True)


class CholmodFactor(Factor):
    name = "cholmod"

    def __init__(self, a: sp.csr_matrix):
        from sksparse.cholmod import cholesky

        self._factor = cholesky(a.tocsc())

    def solve(self, b):
        return self._factor(b)


class SpluFactor(Factor):
    name = "splu"

    def __init__(self, a: sp.csr_matrix):
        self._lu = spla.splu(a.tocsc(), permc_spec="MMD_AT_PLUS_A")

    def solve(self, b):
        return self._lu.solve(b)


class AmgFactor(Factor):
    """pyamg smoothed aggregation used as a CG preconditioner; solve() runs the CG."""

    name = "amg-cg"

    def __init__(self, a: sp.csr_matrix, near_null: np.ndarray | None):
        import pyamg

        self._a = a
        # the prolongator's smoother estimates a spectral radius from numpy's global random
        # vector (pyamg.aggregation.smooth: "set numpy.random.seed(..) ... for precise
        # reproducibility"): seeded for the setup, the caller's random state put back; the
        # legacy global stream, as pyamg draws from it
        outside = np.random.get_state()  # noqa: NPY002
        np.random.seed(AMG_SEED)  # noqa: NPY002
        try:
            self._ml = pyamg.smoothed_aggregation_solver(
                a, B=near_null, symmetry="symmetric", max_coarse=500
            )
        finally:
            np.random.set_state(outside)  # noqa: NPY002
        self._m = self._ml.aspreconditioner(cycle="V")

    def solve(self, b):
        x, info = spla.cg(self._a, b, rtol=CG_RTOL, atol=0.0, M=self._m, maxiter=2000)
        if info != 0:
            raise RuntimeError(f"AMG-preconditioned CG did not converge (info {info})")
        return x


def factor(
    name: str, a: sp.csr_matrix, near_null: np.ndarray | None = None, indefinite: bool = False
) -> Factor:
    """Factor A with the named solver (``auto`` resolved already); ``indefinite``: A is
    symmetric but need not be positive definite (a solver of :data:`INDEFINITE` only)."""
    if indefinite and name not in INDEFINITE:
        raise RuntimeError(f"{name} factors positive definite matrices only")
    if name == "pardiso":
        return PardisoFactor(a, indefinite)
    if name == "cholmod":
        return CholmodFactor(a)
    if name == "amg-cg":
        return AmgFactor(a, near_null)
    return SpluFactor(a)


#: solvers whose factor solves many right-hand sides at once, exactly: a low-rank correction
#: (:class:`LowRankCorrection`) can sit on them
DIRECT = ("pardiso", "cholmod", "splu")
#: direct solvers that factor a symmetric indefinite matrix too (PARDISO's LDL^T, SuperLU's LU)
INDEFINITE = ("pardiso", "splu")


class LowRankCorrection:
    """Solves (A0 + D) x = b with a factor of A0 and a sparse correction D of few nonzero rows
    (Woodbury's identity), exactly up to round-off.

    With E the columns of the identity at the q rows where D is nonzero, S = D[q, q] (dense,
    q x q, symmetric) and Z = A0^{-1} E (n x q, a q-column solve on the factor),

        (A0 + E S E^T)^{-1} b = y - Z S (I + Z_q S)^{-1} y_q,    y = A0^{-1} b,

    Z_q and y_q being the rows q of Z and y; S need not be invertible. A solve costs one
    solve on the factor, an n x q product and a q x q one. :meth:`update` takes a new D
    (the whole correction since the factorisation); the columns of Z of rows already held are
    kept, so a D that grows by a few rows costs only their solves.

    Parameters
    ----------
    base
        The factor of A0 (a direct one: :data:`DIRECT`).
    n
        Unknowns.
    """

    def __init__(self, base: Factor, n: int):
        self.base = base
        self.n = n
        self.rows = np.empty(0, dtype=np.int64)
        self.z = np.empty((n, 0))
        self.s = np.empty((0, 0))
        self._lu = None

    @property
    def rank(self) -> int:
        """q: the rows the correction spans."""
        return self.rows.size

    def update(self, d: sp.csr_matrix) -> None:
        """Correct for A = A0 + ``d`` (n x n, symmetric) from now on."""
        d = d.tocsr()
        d.eliminate_zeros()
        rows = np.flatnonzero(np.diff(d.indptr))
        new = np.setdiff1d(rows, self.rows, assume_unique=True)
        if new.size:
            e = np.zeros((self.n, new.size))
            e[new, np.arange(new.size)] = 1.0
            znew = np.asarray(self.base.solve(e)).reshape(self.n, new.size)
            self.z = np.hstack([self.z, znew])
            self.rows = np.concatenate([self.rows, new])
        keep = np.isin(self.rows, rows)  # rows D no longer touches drop out
        self.rows, self.z = self.rows[keep], self.z[:, keep]
        self.s = d[self.rows][:, self.rows].toarray()
        q = self.rows.size
        self._lu = sla.lu_factor(np.eye(q) + self.z[self.rows] @ self.s) if q else None

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x for one right-hand side (n,) or several (n, k) at once."""
        y = np.asarray(self.base.solve(b)).reshape(b.shape)
        if self._lu is None:
            return y
        w = sla.lu_solve(self._lu, y[self.rows])
        return y - self.z @ (self.s @ w)


#: PARDISO solves several right-hand sides in blocks of this many columns, each column's result
#: then its own alone (measured with MKL 2025: a block's columns equal to the bit those of any
#: other block holding them, at any position; a short batch, 1-7 columns, takes another path
#: and differs in the last bits): :class:`CanonicalCorrection` solves its columns in batches
#: padded to a multiple of it
SOLVE_BLOCK = 8


class CanonicalCorrection(LowRankCorrection):
    """A :class:`LowRankCorrection` whose numbers depend on the factor and the current D
    alone, not on the order in which its rows came: its rows are sorted, and each column of Z
    is solved in a batch padded to :data:`SOLVE_BLOCK` columns and kept (up to ``keep``
    columns) while its row may come back. Two corrections of the same factor updated to the
    same D then solve to the bit alike, however they got there: a path that keeps a factor
    over its steps resumes from a checkpoint bit for bit (the factor made again from its
    weights, the correction from D).
    """

    def __init__(self, base: Factor, n: int, keep: int):
        super().__init__(base, n)
        self.keep = keep
        self._columns: dict[int, np.ndarray] = {}

    def update(self, d: sp.csr_matrix) -> None:
        d = d.tocsr()
        d.eliminate_zeros()
        rows = np.flatnonzero(np.diff(d.indptr))
        if not np.array_equal(rows, self.rows):
            self._solve_columns(rows)
            z = np.empty((self.n, rows.size), order="F")
            for k, row in enumerate(rows):
                z[:, k] = self._columns[int(row)]
            self.z, self.rows = z, rows
        self.s = d[rows][:, rows].toarray()
        q = rows.size
        self._lu = sla.lu_factor(np.eye(q) + self.z[rows] @ self.s) if q else None

    def _solve_columns(self, rows: np.ndarray) -> None:
        """Z's columns of ``rows`` not kept yet: A0^{-1} e_row, in padded batches."""
        new = [int(r) for r in rows if int(r) not in self._columns]
        if len(self._columns) + len(new) > self.keep:  # forget those not in use now
            used = set(rows.tolist())
            self._columns = {r: c for r, c in self._columns.items() if r in used}
        for start in range(0, len(new), SOLVE_BLOCK * 16):
            chunk = new[start : start + SOLVE_BLOCK * 16]
            width = -(-len(chunk) // SOLVE_BLOCK) * SOLVE_BLOCK
            e = np.zeros((self.n, width), order="F")
            e[chunk, np.arange(len(chunk))] = 1.0
            z = np.asarray(self.base.solve(e)).reshape(self.n, width)
            for k, row in enumerate(chunk):
                self._columns[row] = z[:, k].copy()


def preconditioned_cg(
    a: sp.csr_matrix | spla.LinearOperator,
    b: np.ndarray,
    old: Factor | LowRankCorrection,
    maxiter: int,
    rtol: float = CG_RTOL,
) -> tuple[np.ndarray | None, int]:
    """CG on A x = b (a matrix, or an operator with its product) preconditioned by the solve
    of another matrix's factorisation (an older one of A, or the LPS majorant's); (x or None,
    iterations). Raises ArithmeticError where CG breaks down."""
    count = [0]

    def precond(r):
        count[0] += 1
        if not np.all(np.isfinite(r)):
            # CG broke down (p.Ap = 0 on a singular operator: a part of the body has come
            # loose); an ArithmeticError, which the quasi-static solvers take as a failed
            # linear solve, as a direct factorisation's RuntimeError
            raise ArithmeticError("CG broke down: its residual is not finite")
        return old.solve(r)

    m = spla.LinearOperator(a.shape, matvec=precond, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):  # a breakdown raises in precond
        x, info = spla.cg(a, b, rtol=rtol, atol=0.0, M=m, maxiter=maxiter)
    return (x if info == 0 else None), count[0]
