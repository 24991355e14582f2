"""A material's tangent by finite differences of its force: the static solver's default for a
material that neither assembles its tangent
(:class:`~perifrac.material.interface.AssembledTangent`) nor applies it without a matrix
(:class:`~perifrac.material.interface.MatrixFreeTangent`).

The analytic tangents are A = -dL/du at the reference configuration with the given bond
states (:func:`perifrac.material.bond_based.stiffness_coo`); so is this one, by central
differences of the force (each an evaluation of L, :func:`perifrac.solvers.forcing.
evaluate_force`, at the state's bond states and damage history):

    A v = -(L(h v) - L(-h v)) / (2 h),

with h such that the largest displacement of h v is :data:`STEP` dx. Central differences err
by O((h |v|)^2) against round-off O(eps / (h |v|)) relative to dx, so the step that balances
them is eps^(1/3) (Nocedal and Wright, Numerical Optimization, 2nd ed., section 8.1): about
1e-11 of A v either way, far below the inexact Newton iteration's linear tolerances.

The static solver applies A v inside its Krylov path (``newton-krylov``: CG, A without a
matrix), preconditioned by the factor of the same differences on the bonds' pattern (each
particle's d x d blocks with itself and its neighbours), computed a group of columns at a
time: the columns of one group share no row, so one pair of force evaluations gives them all
(Curtis, Powell and Reid 1974, through scipy's ``approx_derivative`` with its ``sparsity``).
For a pairwise material the pattern holds all of A and the preconditioner is A itself (CG
then converges at once); for a state-based one it is A's part within a horizon.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from scipy.optimize._numdiff import approx_derivative, group_columns

from perifrac.solvers.forcing import evaluate_force

if TYPE_CHECKING:
    from perifrac.model import Model

#: the largest displacement of a difference, per dx: eps^(1/3) (module docstring)
STEP = float(np.finfo(np.float64).eps) ** (1.0 / 3.0)


def tangent_product(
    model: Model, bond_state: np.ndarray, history: dict[str, np.ndarray], v: np.ndarray
) -> np.ndarray:
    """A v at the reference configuration by central differences of the force, shape (n, d),
    N/m^3 (``v`` (n, d), m)."""
    vmax = float(np.abs(v).max()) if v.size else 0.0
    if vmax == 0.0:
        return np.zeros_like(v)
    h = STEP * model.lattice.dx / vmax
    plus = evaluate_force(model, h * v, bond_state, history)
    minus = evaluate_force(model, -h * v, bond_state, history)
    return -(plus - minus) / (2.0 * h)


def sparsity(model: Model) -> tuple[sp.csr_matrix, np.ndarray]:
    """(pattern, column groups) of the bonds' blocks, for :func:`preconditioner_coo`: the
    pattern (n d, n d), bool, holds particle i's d x d block with itself and with each
    neighbour j; the groups are scipy's (``group_columns``: columns of one group share no
    row). It depends on the bonds alone, so a solver computes it once."""
    n, d = model.n, model.dim
    b = model.bonds
    rows = np.concatenate([np.repeat(np.arange(n), np.diff(b.indptr)), np.arange(n)])
    cols = np.concatenate([b.indices.astype(np.int64), np.arange(n)])
    a = np.arange(d)
    blocks = (rows.size, d, d)
    r = np.broadcast_to(rows[:, None, None] * d + a[None, :, None], blocks).ravel()
    c = np.broadcast_to(cols[:, None, None] * d + a[None, None, :], blocks).ravel()
    pattern = sp.csr_matrix((np.ones(r.size, dtype=bool), (r, c)), shape=(n * d, n * d))
    return pattern, group_columns(pattern)


def preconditioner_coo(
    model: Model,
    bond_state: np.ndarray,
    history: dict[str, np.ndarray],
    pattern: tuple[sp.csr_matrix, np.ndarray],
) -> tuple:
    """(rows, cols, vals) of A on the bonds' pattern by grouped central differences,
    symmetrised ((A + A^T) / 2: the factor must be of a symmetric matrix), N/m^5;
    ``pattern`` is :func:`sparsity`'s."""
    n, d = model.n, model.dim

    def minus_force(w: np.ndarray) -> np.ndarray:
        return -evaluate_force(model, w.reshape(n, d), bond_state, history).ravel()

    h = STEP * model.lattice.dx
    jac = approx_derivative(
        minus_force, np.zeros(n * d), method="3-point", abs_step=h, sparsity=pattern
    )
    jac = sp.csr_matrix(jac)
    sym = (0.5 * (jac + jac.T)).tocoo()
    return sym.row.astype(np.int32), sym.col.astype(np.int32), sym.data
