"""The static solver's linear system: assemble, update for changed bonds, solve.

:class:`~perifrac.solvers.static.StaticSolve` writes its Newton and breaking loop once over
a :class:`LinearSystem`: A on the free unknowns for the bond states it is asked about, and
A du = rhs to a relative tolerance. How A is held and brought up to new bond states is the
system's:

- :class:`FactoredSystem`: a factorisation by one of :mod:`perifrac.solvers.linear`'s solvers
  (``pardiso``, ``cholmod``, ``splu``, ``amg-cg``) in one process. Bonds broken since the
  factorisation correct it by a low-rank update (Woodbury's identity, exact) where the
  solver is direct and the stiffness a sum over bonds, up to :data:`LOW_RANK_MAX` unknowns;
  else the last factor preconditions CG on the new matrix, and the matrix is factored again
  when one CG solve needs more than :data:`REFACTOR_AFTER` iterations, or at the next solve
  after one that needed more than :data:`STALE_ITERATIONS`. A softening law's secant or
  tangent is keyed by the bond entries' stiffness weights instead of their states
  (:meth:`FactoredSystem.solve_weights`), with the same correction for the entries whose
  weight changed.
- :class:`perifrac.solvers.distributed.PetscSystem`: PETSc's distributed matrix and KSP,
  in one process or on many MPI ranks (``linear_solver: petsc``).

The system takes A from the solver through callables (its assembly on the free unknowns,
and the stiffness of some bond entries), so the material, the loose particles and the soft
pins stay the solver's.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.solvers import linear

#: PCG iterations with a stale factorisation beyond which that solve stops and the matrix is
#: factored anew
REFACTOR_AFTER = 40
#: a PCG solve that needed more iterations than this has the matrix factored anew at the next
#: solve. Break-even measured on the 1 mm mode I plate (320k unknowns, PARDISO, 2 cores): a
#: factorisation costs 5.8 s, a PCG iteration 0.28 s (back-substitution 0.25 s, product 0.03 s),
#: and a breaking round takes about 3 corrections, so above ~7 iterations per correction the
#: stale factor costs more than a fresh one
STALE_ITERATIONS = 8
#: most unknowns q a low-rank correction of the factor for broken bonds may span
#: (linear.LowRankCorrection) before the matrix is factored anew, and the most memory its
#: n x q block Z may take, bytes. Each solve adds an n x q product to the factor's solve; on
#: the 2 mm mode I plate (80k unknowns, PARDISO, 2 cores, loaded) that product took 0.03 s at
#: q = 128 against 0.29 s for the solve, so they match near q = 500. Columns of Z cost a
#: batched solve each (0.06-0.13 s per column there, against 14 s for a factorisation), and
#: refactoring saves none of them: the limits only bound the product's time and the memory
#: (512 MiB: 209 columns at dx = 1 mm, 320k unknowns)
LOW_RANK_MAX = 512
LOW_RANK_BYTES = 512 * 2**20
#: a diagonal entry that the broken bonds take below this fraction of its value at the
#: factorisation marks an unknown coming loose: the matrix is then factored anew, which treats
#: loose particles (StaticSolve._assemble), where the correction would be singular
LOOSE_FRACTION = 1e-12

#: A on the free unknowns for (bond states, the bond entries' stiffness weights or None)
Assemble = Callable[[np.ndarray, "np.ndarray | None"], sp.csr_matrix]
#: the stiffness on the free unknowns of the intact entries of some bond states
Stiffness = Callable[[np.ndarray], sp.csr_matrix]


class CollectiveError(RuntimeError):
    """A failed solve that every MPI rank meets alike (PETSc's KSP that did not converge:
    its reductions give every rank the same reason), so every rank can fail the load alike.
    Any other error of one rank's solve ends the run (the CLI's failure path:
    docs/parallel.md, "Failures")."""


class LinearSystem:
    """A on the free unknowns, held for the bond states last asked about, and its solve.

    ``factorisations`` counts the matrices made ready to solve (factored, or assembled and
    preconditioned anew), ``pcg_iterations`` the CG iterations on a stale factor,
    ``low_rank_solves`` the solves through a low-rank correction.
    """

    name = "base"

    def __init__(self) -> None:
        self.factorisations = 0
        self.pcg_iterations = 0
        self.low_rank_solves = 0

    def solve(self, bond_state: np.ndarray, rhs: np.ndarray, rtol: float) -> np.ndarray:
        """A(bond_state) x = rhs, to ``rtol`` relative where the solve is iterative."""
        raise NotImplementedError  # pragma: no cover - interface

    def counts(self) -> dict[str, int]:
        """The solver's counts beyond the three above, for ``solver_info``."""
        return {}


class FactoredSystem(LinearSystem):
    """A factored by ``method`` (:func:`perifrac.solvers.linear.factor`) in one process.

    Parameters
    ----------
    method
        The linear solver, ``auto`` resolved.
    n
        Free unknowns.
    assemble
        A on the free unknowns (:data:`Assemble`).
    stiffness
        The stiffness of some bond states on the free unknowns (:data:`Stiffness`): what
        the bonds broken since the factorisation took off.
    changed
        D on the free unknowns for a change of the bond entries' weights: the stiffness of
        those entries times the change (a softening law's secant path), or None.
    near_null
        The rigid-body modes on the free unknowns (AMG's near-null space).
    low_rank
        Whether broken bonds may correct the factor by a low-rank update (a direct solver,
        and a stiffness that is a sum over bonds).
    """

    def __init__(
        self,
        method: str,
        n: int,
        assemble: Assemble,
        stiffness: Stiffness,
        changed: Callable[[np.ndarray], sp.csr_matrix] | None = None,
        near_null: np.ndarray | None = None,
        low_rank: bool = False,
    ):
        super().__init__()
        self.name = method
        self.n = n
        self._assemble = assemble
        self._stiffness = stiffness
        self._changed = changed
        self.near_null = near_null
        self.low_rank_limit = 0
        if method in linear.DIRECT and low_rank:
            self.low_rank_limit = min(LOW_RANK_MAX, LOW_RANK_BYTES // (8 * n or 1))
        self.factor: linear.Factor | None = None
        self.matrix: sp.csr_matrix | None = None
        self.matrix_state: np.ndarray | None = None
        self.factored_state: np.ndarray | None = None
        self.correction: linear.LowRankCorrection | None = None
        self.corrected_state: np.ndarray | None = None
        self.matrix_diag: np.ndarray | None = None  # of the factored matrix
        self._last_pcg = 0  # iterations of the last PCG solve (see STALE_ITERATIONS)
        #: the bond entries' stiffness weights of the factored and corrected matrices (0
        #: broken, g(m) stretched on a secant, 1 else), the secant path's key
        self.factored_weights: np.ndarray | None = None
        self.corrected_weights: np.ndarray | None = None

    def drop(self) -> None:
        """Forget the factor: the next solve factors anew."""
        self.factor = None

    # -- bond states -------------------------------------------------------------------------
    def matrix_for(self, bond_state: np.ndarray) -> sp.csr_matrix:
        """A for these bond states, assembled once per change of them."""
        if self.matrix is None or not np.array_equal(self.matrix_state, bond_state):
            self.matrix = self._assemble(bond_state, None)
            self.matrix_state = bond_state.copy()
        return self.matrix

    def refactor(self, bond_state: np.ndarray) -> None:
        """Factor A of these bond states anew."""
        self.matrix_for(bond_state)  # the one CG just used, if it was for these bonds
        self.factor = linear.factor(self.name, self.matrix, self.near_null)
        self.factored_state = bond_state.copy()
        self.factorisations += 1
        self._last_pcg = 0  # a fresh factor: the next change of bonds tries CG on it first
        if self.low_rank_limit:
            self.matrix_diag = self.matrix.diagonal()
            self.correction = linear.LowRankCorrection(self.factor, self.n)
            self.corrected_state = bond_state.copy()

    def correct(self, bond_state: np.ndarray) -> bool:
        """Bring the low-rank correction up to ``bond_state``; False where it would span more
        than ``low_rank_limit`` unknowns, an unknown comes loose, or a bond broken at the
        factorisation is intact again (a search that went back to its last stable state):
        then refactor."""
        if np.array_equal(self.corrected_state, bond_state):
            return True
        if np.any((self.factored_state == BROKEN) & (bond_state != BROKEN)):
            return False
        newly = (self.factored_state != BROKEN) & (bond_state == BROKEN)
        lost = self._stiffness(np.where(newly, INTACT, BROKEN).astype(np.uint8))
        lost.eliminate_zeros()
        if np.count_nonzero(np.diff(lost.indptr)) > self.low_rank_limit:
            return False
        diag0 = self.matrix_diag
        if np.any(diag0 - lost.diagonal() <= LOOSE_FRACTION * diag0):
            return False
        self.correction.update(-lost)
        self.corrected_state = bond_state.copy()
        return True

    def exact(self, bond_state: np.ndarray) -> linear.Factor | linear.LowRankCorrection:
        """The exact solver of A at ``bond_state``: the factor, corrected for the bonds broken
        since by its low-rank correction where it has one, else made anew for them."""
        if self.factor is None:
            self.refactor(bond_state)
        if self.correction is not None:
            if not self.correct(bond_state):
                self.refactor(bond_state)
            return self.correction
        if not np.array_equal(self.factored_state, bond_state):
            self.refactor(bond_state)
        return self.factor

    def solve(self, bond_state: np.ndarray, rhs: np.ndarray, rtol: float) -> np.ndarray:
        """A du = rhs; by CG on a stale factor to ``rtol`` (relative), else exactly."""
        stale = self.factor is not None and not np.array_equal(self.factored_state, bond_state)
        if stale and self.correction is not None:
            # broken bonds: Woodbury's identity on the factor, exact, until it spans too much
            if not self.correct(bond_state):
                self.refactor(bond_state)
            self.low_rank_solves += 1
            return self.correction.solve(rhs)
        if self.factor is None or (stale and self._last_pcg > STALE_ITERATIONS):
            self.refactor(bond_state)
        elif stale:
            # bonds broke since the factorisation: it preconditions CG on the new matrix
            x, its = linear.preconditioned_cg(
                self.matrix_for(bond_state), rhs, self.factor, REFACTOR_AFTER, rtol=rtol
            )
            self.pcg_iterations += its
            self._last_pcg = its
            if x is not None:
                return x
            self.refactor(bond_state)
        return self.factor.solve(rhs)

    # -- the bond entries' weights (softening bonds) ------------------------------------------
    def refactor_weights(self, weights: np.ndarray) -> None:
        """Factor the matrix of the bond entries' ``weights``: symmetric indefinite where one
        is negative (a tangent on the softening branch; raises RuntimeError where the solver
        factors definite matrices only)."""
        a = self._assemble(weighted(weights), weights)
        self.matrix = a
        indefinite = bool(np.any(weights < 0.0))
        self.factor = linear.factor(self.name, a, self.near_null, indefinite)
        self.factorisations += 1
        self.factored_weights = weights.copy()
        self.corrected_weights = weights.copy()
        self.matrix_diag = a.diagonal()
        n, limit = self.n, self.low_rank_limit
        # its solved columns beside Z: at most as many again as Z's (LOW_RANK_BYTES)
        self.correction = linear.CanonicalCorrection(self.factor, n, limit) if limit else None

    def correct_weights(self, weights: np.ndarray) -> bool:
        """The low-rank correction of the factor up to ``weights``: D = the stiffness of the
        entries whose weight changed since the factorisation, times the change (softened,
        broken, or back on full force in compression); False where it would span more than
        ``low_rank_limit`` unknowns or an unknown comes loose."""
        if self.correction is None:
            return False
        if np.array_equal(self.corrected_weights, weights):
            return True
        d = self._changed(weights - self.factored_weights)
        d.eliminate_zeros()
        if np.count_nonzero(np.diff(d.indptr)) > self.low_rank_limit:
            return False
        diag0 = self.matrix_diag
        # a particle coming loose (its bonds broken) where the weights are a secant's; a
        # tangent's diagonal may fall to zero or below and the matrix stay regular
        if np.all(weights >= 0.0) and np.any(diag0 + d.diagonal() <= LOOSE_FRACTION * diag0):
            return False
        self.correction.update(d)
        self.corrected_weights = weights.copy()
        return True

    def factor_for(self, weights: np.ndarray, secant: np.ndarray | None) -> None:
        """A new factor for ``weights``: of themselves where they are a secant's (``secant``
        None) or the solver factors a symmetric indefinite matrix (:data:`linear.INDEFINITE`);
        else, or where that factorisation fails, of ``secant`` (symmetric positive definite)
        corrected by the low rank of the entries where the two differ. Raises
        ArithmeticError where that spans more unknowns than the correction may."""
        if secant is None or self.name in linear.INDEFINITE:
            try:
                self.refactor_weights(weights)
                return
            except RuntimeError:
                if secant is None:
                    raise
        self.refactor_weights(secant)
        if not self.correct_weights(weights):
            raise ArithmeticError(
                "the tangent differs from the secant over more unknowns than the low-rank "
                "correction spans"
            )

    def weights_solver(
        self, weights: np.ndarray, secant: np.ndarray | None = None
    ) -> linear.Factor | linear.LowRankCorrection:
        """The exact solver of A(weights): the factor (kept from solve to solve), corrected by
        the low rank of the entries whose weight changed since it was made where that spans
        few unknowns; else a new factor (:meth:`factor_for`, ``secant`` its fallback)."""
        if self.factor is None or not self.correct_weights(weights):
            self.factor_for(weights, secant)
        if self.correction is not None and self.correction.rank:
            self.low_rank_solves += 1
        return self.correction if self.correction is not None else self.factor


def weighted(weights: np.ndarray) -> np.ndarray:
    """The bond states that leave out the entries of weight 0, for a matrix of ``weights``
    (:func:`perifrac.solvers.static.stiffness_matrix`'s scale)."""
    return np.where(weights != 0.0, INTACT, BROKEN).astype(np.uint8)
