"""The static solver's linear system on PETSc (``solver.linear_solver: petsc``): a distributed
matrix and KSP, on one rank or many.

Each rank holds the rows of its owned particles' degrees of freedom (the partition's rows,
:class:`perifrac.parallel.partition.LocalModel`), all d of each, so that the matrix has
blocks of d (GAMG aggregates particles, and the products run on blocks): a prescribed
degree of freedom (a support, a rigid-body pin) keeps its row as the identity times the
mean diagonal, with a zero right-hand side, and its column is left out. PETSc numbers the
rows in contiguous ranges, one per rank in rank order; the partition's global particle ids
are not contiguous, so :class:`PetscSystem` numbers its owned degrees of freedom from the
rank's offset and sends the numbers of the free ones to the ranks that hold those
particles as ghosts (the halo, as it sends u). A rank's rows of A, assembled over its own
bond entries, go straight into a PETSc MPIAIJ matrix of block size d in that numbering;
KSP solves A x = b by conjugate gradients, preconditioned by GAMG with the rigid-body modes
about the whole body's mean position as its near-null space (the same class as
``linear_solver: amg-cg``). Blocks against single unknowns, measured on the 3D block of
benchmarks/bench_petsc.py (dx = 2 mm, 88k unknowns, 2 cores): one rank's KSPSolve took
3.2 s against 6.1 s and the run 12.7 s against 16.1 s; 2 ranks 2.2 s against 4.1 s.

Reuse across the breaking re-solves of one load: the matrix is assembled again for every new
set of bond states, and the preconditioner of the last setup is kept for it while a solve
takes at most :data:`PC_REUSE_ITERATIONS` iterations (bonds broken at a crack tip change A
little: the serial solver's "CG on a stale factor" policy, with GAMG in place of the
factor).

``linear_solver: petsc-mumps`` is the direct option: PETSc's Cholesky factor by MUMPS, the
distributed multifrontal solver, as CG's preconditioner (a fresh factor converges in one
iteration). Its stale factor serves the breaking re-solves by the serial solver's rule
(:mod:`perifrac.solvers.systems`): the matrix is factored anew after a solve that needed more
than ``STALE_ITERATIONS``, and where a solve on it needs more than ``REFACTOR_AFTER``, that
solve stops and is done again on a fresh factor. MUMPS needs a PETSc built with Fortran: the
Debian stack of ``make petsc-mumps`` (docs/parallel.md).

petsc4py is imported here only: a serial run never loads it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from perifrac.solvers.linear import CG_RTOL
from perifrac.solvers.rigid import rigid_modes, whole_mean
from perifrac.solvers.systems import (
    REFACTOR_AFTER,
    STALE_ITERATIONS,
    CollectiveError,
    LinearSystem,
)

if TYPE_CHECKING:
    from perifrac.model import Model

#: the most CG iterations of one PETSc solve; a solve that needs more fails (a RuntimeError,
#: as a factorisation of a singular matrix does: the load fails)
PETSC_MAXITER = 2000
#: PETSc options perifrac sets where the user's (``PETSC_OPTIONS``) leave them out. GAMG's
#: aggressive coarsening of the finest level by MIS-2 instead of the squared graph A^T A: a
#: lattice's rows are wide (3D, m = 3: about 90 neighbours, 270 entries a row), and their
#: square's setup cost on 2 ranks 54 s of a 62 s run (the 3D block of
#: benchmarks/bench_petsc.py at dx = 2 mm, 88k unknowns, 2 cores); with MIS-2 the setup took
#: 1.8 s and the run 7.9 s (55 CG iterations against 42), on 1 rank 3.2 s and 15.1 s (against
#: 12.2 s and 25.7 s); without aggressive coarsening 3.3 s and 9.5 s on 2 ranks
GAMG_DEFAULTS = {"pc_gamg_aggressive_square_graph": "false"}
#: a kept preconditioner is set up anew after a solve that took more CG iterations than this
#: (a fresh GAMG setup costs about as much as 10-20 of its iterations on a lattice)
PC_REUSE_ITERATIONS = 200


def has_mumps() -> bool:
    """Whether the PETSc that petsc4py loads was built with MUMPS (``linear_solver:
    petsc-mumps``); it starts PETSc in this process."""
    from petsc4py import PETSc

    return bool(PETSc.Sys.hasExternalPackage("mumps"))


class PetscSystem(LinearSystem):
    """A on the free unknowns of the whole body, distributed over the ranks of ``model``
    (a :class:`~perifrac.solvers.systems.LinearSystem`: ``factorisations`` counts its
    assemblies).

    Parameters
    ----------
    model
        The rank's model (a serial model gives one rank's system, for tests).
    free
        The flat local degrees of freedom this rank solves for: free unknowns of its owned
        particles, ascending.
    stiffness
        The rank's rows of A for some bond states, on its local degrees of freedom (owned
        and ghost; :meth:`assemble`'s ``a``), or None where only :meth:`assemble` is used.
    direct
        MUMPS's Cholesky factor as CG's preconditioner (``linear_solver: petsc-mumps``), in
        place of GAMG.
    """

    def __init__(
        self,
        model: Model,
        free: np.ndarray,
        stiffness: Callable[[np.ndarray], sp.csr_matrix] | None = None,
        direct: bool = False,
    ):
        from petsc4py import PETSc

        super().__init__()
        self.direct = direct
        self.name = "petsc-mumps" if direct else "petsc"
        #: how the KSP's solves are named in its messages
        self.method = "CG, MUMPS's Cholesky" if direct else "CG, GAMG"
        #: a kept preconditioner is set up anew after a solve that took more than this
        self.reuse_iterations = STALE_ITERATIONS if direct else PC_REUSE_ITERATIONS
        self.PETSc = PETSc
        self._stiffness = stiffness
        self.matrix_state: np.ndarray | None = None
        self.model = model
        self.free = np.asarray(free, dtype=np.int64)
        comm = model.comm
        self.petsc_comm = PETSc.Comm(comm.raw) if comm.size > 1 else PETSc.COMM_SELF
        n, d = model.n, model.dim
        #: PETSc's rows on this rank: every degree of freedom of its owned particles, in
        #: blocks of d (GAMG aggregates particles, not single unknowns); a prescribed one's
        #: row is the identity (times the mean diagonal) and its column is left out
        self.rows = model.n_owned * d
        sizes = [int(v) for v in comm.concat([self.rows])]
        self.first = sum(sizes[: comm.rank])
        self.total = sum(sizes)
        number = np.full((n, d), -1.0)  # exact in float64 below 2^53 unknowns
        number.reshape(-1)[self.free] = self.first + self.free
        model.exchange(number)  # the ghosts' numbers, from their owners
        #: every local degree of freedom's PETSc index, -1 where it is not an unknown
        self.index = number.reshape(-1).astype(np.int64)
        self._held = np.ones(self.rows, dtype=bool)  # the prescribed rows
        self._held[self.free] = False
        self._null = self._near_null()
        self.ksp = None
        self.matrix = None
        self.iterations = 0
        self.setups = 0
        self._last = 0  # iterations of the last solve

    def _near_null(self):
        """The rigid-body modes on the rank's rows, about the whole body's mean position,
        orthonormal over all ranks (Cholesky of their Gram matrix, summed in rank order)."""
        m = self.model
        centre = whole_mean(m.lattice.points[: m.n_owned], m.comm)
        modes = rigid_modes(m.lattice.points, centre)[: self.rows]
        gram = np.asarray(m.comm.sum(modes.T @ modes))
        keep = np.diag(gram) > 0.0
        modes, gram = modes[:, keep], gram[np.ix_(keep, keep)]
        low = np.linalg.cholesky(gram)
        return np.linalg.solve(low, modes.T).T  # B L^-T: B^T B = I over the ranks

    def assemble(self, a: sp.csr_matrix) -> None:
        """Take A from the rank's rows ``a`` (local n d x n d, columns the local degrees of
        freedom, owned and ghost) into the distributed matrix: its free rows, the columns
        of the unknowns in PETSc's numbering (prescribed ones are not unknowns); a loose
        unknown (zero diagonal: every bond broken) and a prescribed row get the whole body's
        mean diagonal, as the serial solver's loose rows
        (:meth:`perifrac.solvers.static.StaticSolve._assemble`)."""
        PETSc = self.PETSc
        rows = sp.csr_matrix(a)[self.free].tocoo()
        cols = self.index[rows.col]
        keep = cols >= 0
        local = sp.csr_matrix(
            (rows.data[keep], (self.free[rows.row[keep]], cols[keep])),
            shape=(self.rows, self.total),
        )
        diag = np.asarray(local[self.free, self.first + self.free]).reshape(-1)
        loose = diag == 0.0
        comm = self.model.comm
        count = comm.sum(float(np.count_nonzero(~loose)))
        shift = comm.sum(float(diag[~loose].sum())) / count if count else 1.0
        at = np.concatenate([self.free[loose], np.flatnonzero(self._held)])
        if comm.any(bool(at.size)):
            extra = sp.csr_matrix(
                (np.full(at.size, shift), (at, self.first + at)), shape=local.shape
            )
            local = (local + extra).tocsr()
        local.sum_duplicates()
        local.sort_indices()
        size = ((self.rows, self.total), (self.rows, self.total))
        csr = (
            local.indptr.astype(PETSc.IntType),
            local.indices.astype(PETSc.IntType),
            local.data,
        )
        d = self.model.dim
        mat = PETSc.Mat().createAIJ(size=size, bsize=d, csr=csr, comm=self.petsc_comm)
        mat.setOption(PETSc.Mat.Option.SPD, True)
        vectors = []
        for k in range(self._null.shape[1]):
            v = mat.createVecLeft()
            v.array[:] = self._null[:, k]
            vectors.append(v)
        mat.setNearNullSpace(PETSc.NullSpace().create(vectors=vectors, comm=self.petsc_comm))
        self.matrix = mat
        self.loose = loose
        if self.ksp is None or self._last > self.reuse_iterations:
            self._setup(mat)
        else:  # the last preconditioner, for the matrix of the bonds broken since
            self.ksp.setOperators(mat, self.pc_matrix)

    def _setup(self, mat) -> None:
        PETSc = self.PETSc
        ksp = PETSc.KSP().create(self.petsc_comm)
        ksp.setOperators(mat)
        ksp.setType("cg")
        ksp.setNormType(PETSc.KSP.NormType.UNPRECONDITIONED)  # rtol on |b - A x| / |b|
        pc = ksp.getPC()
        ksp.setTolerances(rtol=CG_RTOL, atol=0.0, max_it=PETSC_MAXITER)
        if self.direct:
            pc.setType("cholesky")
            pc.setFactorSolverType("mumps")
        else:
            pc.setType("gamg")
            options = PETSc.Options()
            gamg = options.getString("pc_type", "gamg") == "gamg"  # else flagged unused
            for key, value in GAMG_DEFAULTS.items():
                if gamg and not options.hasName(key):  # the user's PETSC_OPTIONS first
                    options[key] = value
        ksp.setFromOptions()
        self._max_it = ksp.getTolerances()[3]  # PETSC_MAXITER, or the user's -ksp_max_it
        ksp.setUp()  # a failed factorisation shows in the solve: DIVERGED_PC_FAILED
        self.ksp, self.pc_matrix = ksp, mat
        self.setups += 1

    def counts(self) -> dict[str, int]:
        return {"ksp_iterations": self.iterations, "pc_setups": self.setups}

    def _diverged_its(self, reason: int, cap: int) -> bool:
        """Whether a solve stopped at ``cap`` iterations, below the KSP's own limit."""
        return reason == self.PETSc.KSP.ConvergedReason.DIVERGED_MAX_IT and cap < self._max_it

    def solve(self, bond_state: np.ndarray, rhs: np.ndarray, rtol: float) -> np.ndarray:
        """A(bond_state) x = rhs (collective), the matrix assembled anew where any rank's
        bonds changed since the last one: :meth:`solve_assembled`."""
        held = self.matrix_state
        if self.model.comm.any(held is None or not np.array_equal(held, bond_state)):
            self.assemble(self._stiffness(bond_state))
            self.matrix_state = bond_state.copy()
            self.factorisations += 1
        return self.solve_assembled(rhs, rtol)

    def solve_assembled(self, rhs: np.ndarray, rtol: float = CG_RTOL) -> np.ndarray:
        """A x = rhs on the rank's unknowns (shape (free,)) with the matrix assembled last, to
        ``rtol`` relative (collective; raises CollectiveError on every rank where KSP
        diverges)."""
        b = self.matrix.createVecLeft()
        x = self.matrix.createVecRight()
        b.array[:] = 0.0  # the prescribed rows: 0, so their x is 0
        b.array[self.free] = rhs
        stale = self.direct and self.pc_matrix is not self.matrix
        cap = min(REFACTOR_AFTER, self._max_it) if stale else self._max_it
        self.ksp.setTolerances(rtol=max(rtol, CG_RTOL), max_it=cap)  # PETSC_OPTIONS: the rest
        self.ksp.solve(b, x)
        reason = self.ksp.getConvergedReason()  # the same on every rank: KSP's reductions
        self._last = self.ksp.getIterationNumber()
        self.iterations += self._last
        if stale and self._diverged_its(reason, cap):
            self._setup(self.matrix)  # the stale factor is too far off: factor anew
            return self.solve_assembled(rhs, rtol)
        if reason <= 0:
            reasons = vars(self.PETSc.KSP.ConvergedReason).items()
            name = {v: k for k, v in reasons if isinstance(v, int)}.get(reason, "")
            raise CollectiveError(
                f"PETSc's KSP ({self.method}) did not converge: reason {reason} {name} after "
                f"{self._last} iterations"
            )
        out = x.array[self.free].copy()
        out[self.loose] = 0.0  # loose particles stay put
        return out
