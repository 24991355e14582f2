"""Implicit static solver: the linearised bond stiffness, assembled sparse, solved directly.

Per load factor lambda:

1. fixed degrees of freedom take their prescribed values;
2. Newton-type corrections with the reference stiffness A = -dL/du (condensed to the free
   degrees of freedom): A du = L(u) + b, with L from the same force kernel as the explicit
   solvers, until the Eq. (19) residual meets beta (the bond force is nonlinear in u through
   the bond direction and the ``paper-current`` partial volumes, so one solve is not enough);
3. every bond past s0 breaks (the stepping kernels' rule); if any broke, the stiffness is
   re-assembled without them and step 2 repeats, until no bond breaks at this load
   (equilibrium) or the breaking runs away.

Contact (:mod:`perifrac.contact`): impactors of prescribed velocity are platens, at X^0 +
v lambda T (T = ``pseudo_period``, 1 s), and Silling's short-range force keeps crack faces
apart. Both are nonlinear in u (the penalty K p^2, the pairs' (d - r)): their force densities
enter the residual, the platens' as loads, and their stiffness K_c (a d x d block per
particle in contact, four per pair) the Newton step, (A + K_c) du = R, by Woodbury's identity
on the bonds' exact solver (:meth:`StaticSolve._solve_contact`); the contact set is taken
again at every residual, so Newton converges to beta as the bonds alone do.

Linear algebra: the loop is written once over a linear system
(:class:`perifrac.solvers.systems.LinearSystem`): A on the free unknowns for the bond states
asked about, and its solve. One process factors A (:class:`~perifrac.solvers.systems.
FactoredSystem`: PARDISO, CHOLMOD, SuperLU or AMG-CG), corrects the factor for broken bonds by
a low-rank update, or preconditions CG on the new matrix with the last factor; PETSc's
(:class:`perifrac.solvers.distributed.PetscSystem`) runs in one process or on many MPI
ranks. Each CG solve is an inexact-Newton step: it stops once its residual is
:data:`FORCING` times the Eq. (19) target, since the outer iteration re-evaluates the true
residual anyway.

LPS tangent (``solver.lps_tangent``): the LPS tangent couples particles up to 2 delta apart.
``assembled`` assembles and factors it as above; ``newton-krylov`` never assembles it: each
correction is a CG solve with its matrix-free product
(:func:`perifrac.material.lps_tangent.tangent_product`), preconditioned by the factor of the
bond-based majorant (one delta apart), whose condition number against the tangent is bounded
(:mod:`perifrac.material.lps_tangent`). The majorant is a sum over bonds, so broken bonds
correct its factor by the low-rank update as for the bond-based model. Which is the default
(:data:`DEFAULT_LPS_TANGENT`) was measured (benchmarks/README.md).

Rigid-body modes: where the displacement conditions leave some rigid motion free (e.g. the
self-equilibrated notched plates), the solver pins the fewest degrees of freedom that remove
it (:func:`perifrac.solvers.rigid.rigid_pins`): on a lattice 3-2-1 supports at the particle
nearest the centroid and the farthest particles on the lattice lines through it, normal to
each line; on a body read from a file, far-apart particles that hold the free motions well.
A load self-equilibrated on the reference body gives a reaction there only of second order
(the couple of dead loads on the deformed body); the pins are supports in the Eq. (19)
residual, the pin reaction, relative to the load, is reported as ``solver_info.pin_reaction``,
and a warning says so where it exceeds :data:`PIN_WARNING`. The pins fix the datum: a
converged load whose free rigid motion exceeds :data:`~perifrac.solvers.rigid.RIGID_LEFTOVER`
of the deformation has it removed (the rigid motion of least squares along the free modes,
the pins moved with it) and is equilibrated again, at most :data:`RIGID_ROUNDS` times; the
total removed is ``solver_info.rigid_motion_removed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from perifrac import process
from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.contact import Platens, ShortRange, check_start
from perifrac.damage.softening import MAX_STRETCH
from perifrac.errors import CaseError
from perifrac.gauges import BondStretchGauge
from perifrac.kernels.forces import entry_stretches
from perifrac.material.interface import AssembledTangent, MatrixFreeTangent
from perifrac.schema import StaticSolver
from perifrac.solvers import fd_tangent, linear
from perifrac.solvers.condensed import CondensedPath, Unfit
from perifrac.solvers.events import EventPredictor
from perifrac.solvers.forcing import Outcome, evaluate_force
from perifrac.solvers.quasi_static import QuasiStaticSolver
from perifrac.solvers.rigid import (
    RIGID_LEFTOVER,
    DistributedFreeMotion,
    FreeMotion,
    as_report,
    rigid_modes,
    rigid_pins,
    unheld_combos,
)
from perifrac.solvers.state import State, rest_fields
from perifrac.solvers.systems import CollectiveError, FactoredSystem, LinearSystem, weighted

if TYPE_CHECKING:
    from perifrac.model import Model

#: memory beyond the model's: matrix, condensed copy and Cholesky factor: measured 2958 MB
#: peak for the static dx = 1 mm cantilever, against 631 MB for the explicit one (5.57M
#: entries, :data:`perifrac.resources.BYTES_PER_ENTRY`): (2958 - 631) MB / 5.57M = 418 B per
#: entry; 450 with margin
BYTES_PER_ENTRY = 450
#: matrix entries above which the static solver asks PARDISO's symbolic analysis for the
#: memory of its factor before the run (check_direct_memory); below it the model's own
#: estimate (BYTES_PER_ENTRY) holds: the 1 mm cantilever (2D, 22M entries) factors in 2.3 GB
DIRECT_CHECK_ENTRIES = 50_000_000
#: the checkpoint's array of a path's factor: its bond entries' weights
#: (:meth:`StaticSolve.path_arrays`)
FACTOR_WEIGHTS = "path_factor_weights"
#: the checkpoint's array of the condensed path's active particles, each one's place in the
#: order they came (1, 2, ...; 0 not active): :meth:`CondensedPath.order_ranks`
CONDENSED_ORDER = "path_condensed_order"
#: inexact-Newton forcing term: a PCG solve stops at this fraction of the Eq. (19) target
#: beta ||F|| (and reduces its right-hand side at least this much), so the linear error stays a
#: tenth of what Eq. (19) allows while no iterations are spent beyond it
FORCING = 0.1
#: ``solver.lps_tangent`` of an LPS material where the case leaves it out
DEFAULT_LPS_TANGENT = "newton-krylov"
#: the tangent of a material without one of its own (:mod:`perifrac.solvers.fd_tangent`)
FINITE_DIFFERENCE = "finite-difference"
#: most CG iterations of one ``newton-krylov`` solve: the majorant bounds the preconditioned
#: condition number by max(r, 1/r), r = d^2 kappa / (a mu) (perifrac.material.lps_tangent),
#: e.g. 1.2 at nu = 0.25 in plane stress and 5.8 in 3D at nu = 0.45 (r = 2 (1 + nu) / (5 (1 -
#: 2 nu))), where CG's error bound falls by (sqrt(5.8) - 1) / (sqrt(5.8) + 1) = 0.41 per
#: iteration: 1e-12 (linear.CG_RTOL) in 31. A solve that needs more than this has met
#: something the bound does not cover and fails
KRYLOV_MAXITER = 200


def stiffness_matrix(
    model: Model,
    bond_state: np.ndarray,
    preconditioner: bool = False,
    differences: tuple | None = None,
    scale: np.ndarray | None = None,
) -> sp.csr_matrix:
    """A = -dL/du on all n d degrees of freedom, intact bonds only, CSR, N/m^5; for a body
    read from a mesh or a point file, V_i times row i's, N/m^2 (:func:`row_volumes`). With
    ``preconditioner``, the preconditioner of the Krylov path instead: the material's
    bond-based majorant of A (LPS, ``preconditioner_coo``), or for a material without a
    tangent of its own A by differences on the bonds' pattern
    (:func:`perifrac.solvers.fd_tangent.preconditioner_coo`; ``differences`` is (the damage
    history, :func:`perifrac.solvers.fd_tangent.sparsity` of the model)). ``scale`` (nb,)
    multiplies each bond entry's stiffness (an assembled, additive tangent only): the secant
    of a softening law (:meth:`StaticSolve._secant_weights`)."""
    material = model.material
    x, bonds = model.lattice.points, model.bonds.arrays
    if preconditioner and isinstance(material, MatrixFreeTangent):
        rows, cols, vals = material.preconditioner_coo(x, bonds, bond_state)
    elif isinstance(material, AssembledTangent) and not preconditioner:
        rows, cols, vals = material.stiffness_coo(x, bonds, bond_state, scale)
    else:
        history, pattern = differences
        rows, cols, vals = fd_tangent.preconditioner_coo(model, bond_state, history, pattern)
    ndof = model.n * model.dim
    a = sp.csr_matrix((vals, (rows, cols)), shape=(ndof, ndof))
    weights = row_volumes(model)
    return a if weights is None else sp.diags(weights) @ a


def tangent_kind(spec: StaticSolver, material) -> str | None:
    """How the static solver takes the tangent of ``material``: ``solver.lps_tangent`` (the
    default where the case leaves it out) for a material with a matrix-free tangent (LPS),
    None (assembled) for one that assembles it (bond-based), ``finite-difference``
    (:mod:`perifrac.solvers.fd_tangent`) for any other."""
    if isinstance(material, MatrixFreeTangent):
        return spec.lps_tangent or DEFAULT_LPS_TANGENT
    if isinstance(material, AssembledTangent):
        return None
    return FINITE_DIFFERENCE


def row_volumes(model: Model) -> np.ndarray | None:
    """V_i of each degree of freedom's particle, shape (n d,), m^3, for a body with a volume
    per particle; None on a lattice.

    The force density's derivative has the entry c V_j in row i and c V_i in row j: it is
    symmetric only where every V is the same. Rows times V_i give the derivative of the
    forces, V_i L_i, the Hessian of the strain energy: symmetric again, so Cholesky and CG
    apply, and the right-hand side is scaled alike (:meth:`StaticSolver._solve`).
    """
    if model.lattice.volumes is None:
        return None
    return np.repeat(model.lattice.volumes, model.dim)


#: a load whose work on a free rigid motion is below this fraction of the largest it could be
#: is balanced to round-off (float64 sums of the per-particle loads); above it the pins
#: would carry a load of their own
UNBALANCED = 1e-8
#: on a perturbed lattice (geometry.perturbation) loads that balance on the lattice act at the
#: moved particles, and their moments lose the balance by the offsets' lever arms: at most
#: perturbation x dx over the body's size, a few 1e-4 of the bound in practice (the mode II
#: plate at dx = 2 mm, offsets up to 0.25 dx: 335 N m against a 1.6e5 N m couple of each
#: pair of sides). Below this fraction such a load is balanced (:func:`_balance`) instead of
#: refused; a load that is unbalanced by the case itself is of the order of the bound
PERTURBED_UNBALANCED = 1e-2


def check_supports(model: Model) -> None:
    """Refuse loads that the rigid-body pins would carry.

    The pins (:func:`rigid_pins`) hold only the rigid motions that no displacement condition
    holds. A load with a net force or moment along such a motion would be reacted by the
    pins, and the run would "converge" to a body hanging on three particles.

    Raises
    ------
    CaseError
        Naming the net force (and moment) on the rigid motions left free.
    """
    from scipy.linalg import null_space

    whole = model.whole  # on several ranks the whole body, on each (the same bits)
    points = whole(model.lattice.points)
    modes = rigid_modes(points)
    modes = modes / np.abs(modes).max(axis=0)
    fixed = whole(model.conditions.fixed).astype(bool).ravel()
    free = null_space(modes[fixed]) if fixed.any() else np.eye(modes.shape[1])
    if free.shape[1] == 0:
        return
    motions = modes @ free  # the rigid motions no condition holds, shape (n d, k)
    c = model.conditions
    volumes = model.weights if np.ndim(model.weights) == 0 else whole(model.weights)
    # a model built from parts has no case geometry: its lattice is taken as it is
    geometry = model.settings.geometry
    perturbed = geometry is not None and geometry.perturbation > 0.0
    for local in (c.b_load, c.b_const):
        loads = whole(local)
        f = (loads * np.reshape(volumes, (-1, 1))).ravel()
        work = motions.T @ f
        bound = np.abs(motions).T @ np.abs(f)
        small = np.all(np.abs(work) <= PERTURBED_UNBALANCED * bound)
        if perturbed and small and _balance(loads, motions, work, volumes):
            own = model.n_owned  # the balanced loads back on this rank's rows
            local[:own] = loads[model.global_ids[:own]]
            continue
        if np.any(np.abs(work) > UNBALANCED * bound):
            net = rigid_modes(points).T @ f  # force, then moment about the centroid
            d = points.shape[1]
            force = ", ".join(f"{v:.4g}" for v in net[:d])
            moment = ", ".join(f"{v:.4g}" for v in net[d:])
            raise CaseError(
                "boundary_conditions",
                f"a net force of ({force}) N and moment of ({moment}) N m",
                "the loads would move the body rigidly, and the static solver's rigid-body "
                "pins would carry them: add displacement conditions that hold the body, or "
                "balance the loads",
            )


def _balance(loads: np.ndarray, motions: np.ndarray, work: np.ndarray, volume) -> bool:
    """Remove from ``loads`` (force densities, shape (n, d), in place) their work ``work`` on
    the free rigid ``motions`` (n d, k), by the least-norm change of the forces on the loaded
    degrees of freedom alone: M_L^T df = -work, so that M^T (f + df) = 0; ``volume`` is the
    particles' (m^3, a scalar or one per particle). False, and nothing changed, where the
    loaded degrees of freedom cannot take it (a motion none of them moves along)."""
    loaded = np.flatnonzero(loads.reshape(-1))
    if not np.any(work) or loaded.size == 0:
        return not np.any(work)
    m = motions[loaded]
    change = np.linalg.lstsq(m.T, -work, rcond=None)[0]
    if np.abs(m.T @ change + work).max() > UNBALANCED * np.abs(work).max():
        return False
    df = np.zeros(loads.size)
    df[loaded] = change
    loads += df.reshape(loads.shape) / np.reshape(volume, (-1, 1))
    return True


def check_petsc(model: Model) -> None:
    """Refuse, with PETSc's linear system (``linear_solver: petsc`` or ``petsc-mumps``, one
    of which several ranks need), what it does not take yet: softening bonds, a tangent that
    is not assembled (LPS, the finite-difference tangent) and contact (platens, the
    short-range force), each of which runs on one process with the other linear solvers;
    and ``petsc-mumps`` on a PETSc built without MUMPS."""
    material = model.material
    damage = material.damage
    ranks = model.comm.size
    asked = model.settings.solver.linear_solver
    where = f"on {ranks} MPI ranks" if ranks > 1 else f"with solver.linear_solver: {asked}"
    if asked == "petsc-mumps" and linear.available(asked):
        from perifrac.solvers.distributed import has_mumps

        if not has_mumps():
            from petsc4py import PETSc

            version = ".".join(str(v) for v in PETSc.Sys.getVersion())
            raise CaseError(
                "solver.linear_solver",
                asked,
                f"needs a PETSc built with MUMPS, and this one ({version}) has none: "
                "`make petsc-mumps` installs one (docs/parallel.md), or take petsc",
            )
    instead = "run it without mpiexec" if ranks > 1 else "choose another linear_solver"
    if getattr(damage, "softening", False):
        raise CaseError(
            "material.damage.law",
            damage.name,
            f"the static solver does not take softening bonds {where} yet: {instead}",
        )
    if not isinstance(material, AssembledTangent):
        raise CaseError(
            "material.model",
            material.model,
            f"the static solver {where} assembles the bond-based tangent; "
            f"{material.model}'s is not: {instead}",
        )
    if model.settings.impactors or model.settings.contact.short_range:
        raise CaseError(
            "impactors" if model.settings.impactors else "contact.short_range",
            "given",
            f"the static solver does not take contact {where} yet: {instead}",
        )


def check_direct_memory(model: Model, asked: str) -> None:
    """Refuse, before the run starts, a stiffness matrix whose PARDISO factor would not fit
    in the memory available: PARDISO's own estimate from its symbolic analysis
    (:func:`perifrac.solvers.linear.pardiso_memory`), taken where the matrix has more than
    :data:`DIRECT_CHECK_ENTRIES` entries (the analysis costs about a matrix assembly: 34 s
    at 161M entries). A 3D lattice's factor fills in far beyond its matrix (the block of
    benchmarks/bench_petsc.py at dx = 2 mm: 161M matrix entries, 3.3G factor entries, 28 GB),
    so that a case that fits in memory as a model can still not be factored; PETSc's CG
    (``linear_solver: petsc``, on MPI ranks) needs the matrix and its multigrid only."""
    d = model.dim
    entries = (model.bonds.arrays.indices.size + model.n) * d * d
    if entries <= DIRECT_CHECK_ENTRIES:
        return
    a = stiffness_matrix(model, model.bonds.state0)
    free = ~model.conditions.fixed.astype(bool).ravel()
    a = a[free][:, free].tocsr()
    need, factor_entries = linear.pardiso_memory(a)
    unknowns, nnz = a.shape[0], a.nnz
    del a  # the estimate is against the memory the run then has
    avail = process.available_memory()
    if need > avail:
        raise CaseError(
            "solver.linear_solver",
            asked,
            f"PARDISO would need about {need / 2**30:.1f} GiB to factor the stiffness matrix "
            f"({unknowns} unknowns, {nnz} entries, {factor_entries} in its factor: its "
            f"symbolic analysis), {avail / 2**30:.1f} GiB available: set "
            "solver.linear_solver: petsc (conjugate gradients, `make petsc`) and run it on "
            "MPI ranks (docs/parallel.md)",
        )


def distributed_pins(model: Model, fixed: np.ndarray) -> np.ndarray:
    """:func:`rigid_pins` of the whole body on a rank of a parallel run: chosen on the whole
    body (the same on every rank), the flat local indices of those on this rank's owned
    particles."""
    d = model.dim
    pins = rigid_pins(model.whole(model.lattice.points), model.whole(fixed))
    own = model.n_owned
    local = np.full(model.n_global, -1, dtype=np.int64)
    local[model.global_ids[:own]] = np.arange(own)
    at = local[pins // d]
    mine = at >= 0
    return np.sort(at[mine] * d + pins[mine] % d)


def check_platens(model: Model) -> None:
    """Refuse, for impactors (platens) or the short-range force under the static solver,
    what their Newton step does not take yet: a tangent that is not assembled (the contact's
    stiffness is added to the assembled matrix). The post-failure dynamics, which would run
    without them, are refused by :func:`perifrac.contact.check_contact`. Softening bonds
    take them: the secant iteration and the path add the contact's stiffness to their solves
    (:meth:`StaticSolve._secant_solve`)."""
    spec = model.settings.solver
    kind = tangent_kind(spec, model.material)
    if kind == FINITE_DIFFERENCE:
        raise CaseError(
            "material.model",
            model.material.model,
            "has no assembled tangent, and the contact's stiffness (impactors, "
            "contact.short_range) is added to one under solver.type static: use explicit",
        )
    if kind is not None and kind != "assembled":
        raise CaseError(
            "solver.lps_tangent",
            kind,
            "the contact's stiffness (impactors, contact.short_range) is added to an "
            "assembled tangent: give solver.lps_tangent: assembled, or use explicit",
        )
    check_start(model)  # a platen that starts inside the body


#: a pin reaction (``solver_info.pin_reaction``: the pins' force over the load's, Euclidean
#: norms) above this at a load's equilibrium is warned about: balanced loads leave the pins
#: only the second-order couple of dead loads on the deformed body (measured: 1.1e-4 on the
#: mode I plate at dx = 10 mm while its pins turn it, 1e-7 once the free rotation is
#: removed; below 1e-5 on the self-equilibrated plates, tests/unit/solvers/test_static.py),
#: so pins carrying a hundredth of the load mean loads that do not balance on the body as
#: it deforms (large rotations), and a solution that hangs on its pins
PIN_WARNING = 1e-2
#: a soft pin's spring (a case with platens: :class:`StaticSolve`), as a fraction of the
#: stiffness matrix's mean diagonal. It is in Newton's matrix only, not in the residual, so
#: a converged load is the equilibrium of the body on its platens, with no pin reaction; it
#: makes the matrix regular along the rigid motions that only the contact holds (none at a
#: platen's first touch, where K p^2 has no stiffness). Newton then contracts the error along
#: a motion the contact holds by k_s / (k_s + k_c) per step, k_c the contact's stiffness
#: along it; one particle's k_c at a penetration of 1e-3 dx is about 1e-3 of the diagonal
#: (K = k / (2 dx), :func:`perifrac.contact.default_stiffness`), so 1e-6 leaves Newton's
#: rate. Along a motion nothing holds, a balanced residual (round-off, 1e-16 of the force)
#: moves the body by 1e-10 of the force over the diagonal, nothing to see
SOFT_PIN = 1e-6
#: the largest move of a particle in one Newton correction of a body held by soft pins, in
#: dx: a load that presses the body onto a platen it only touches meets no contact stiffness
#: (K p^2 at p = 0), so the first correction moves the body by the load over the soft pins'
#: springs (1e6 times too far); cut to half a spacing, the contact's own reach (a penetration
#: beyond 0.56 dx is too soft to mean anything, perifrac.contact.default_stiffness), Newton
#: then comes back to the contact's equilibrium from outside, halving the penetration's
#: excess per correction at worst
PLATEN_STEP = 0.5
#: a load that leaves a rigid motion held by soft pins alone unbalanced by more than this
#: fraction of the load (the residual's work along the motions, :meth:`StaticSolve._unheld`)
#: cannot reach equilibrium: the platens do not hold the body
UNHELD = 1e-3
#: removals of a free rigid motion per load (:meth:`StaticSolve._drop_rigid`): each is
#: followed by equilibrium again, whose correction (the dead loads' couple on the body turned
#: back, of the order of the removed rotation times the load) leaves a rigid part of second
#: order, the removed rotation times the strain; so one suffices in practice, and the limit
#: stops a case whose corrections feed the rigid part back
RIGID_ROUNDS = 3
#: the load-factor step of the difference that gives dR/dlambda under gauge control (the
#: force is linear in lambda up to the geometric terms, of the order of the strains, 1e-3)
LOAD_STEP = 1e-6
#: the gauge's step taken as at least this fraction of its target, for the convergence test
#: of a step that starts on its target
GAUGE_FLOOR = 1e-9
#: step lengths a Newton step with the softening tangent tries, in turn, before the secant
#: step (:meth:`StaticSolve._equilibrate_secant`)
LINE_SEARCH = (1.0, 0.5, 0.25, 0.125)
#: corrections a gauge step may take before it counts as not converged (and the path halves
#: it), where max_iterations is larger: Newton on the bordered system converges in 2-5 where
#: it converges at all (examples/petersson_beam.yaml), and a step that takes more is caught
#: on the kinks of the bonds' laws (bonds switching between loading and unloading), which a
#: smaller step avoids; at max_iterations = 50 such steps cost 5 times the path's converged
#: ones (measured: 500 of 579 corrections to a CMOD of 0.14 mm)
PATH_ITERATIONS = 12
#: the secant iteration's corrections per max_iterations, on a gauge step's last halvings
#: (StaticSolve.equilibrate_gauge): it converges linearly (0.86 per correction near the
#: notched bar's peak, measured), so it gets several times Newton's budget; the L-panel
#: just past its peak took 88 corrections (examples/l_panel_static.yaml)
SECANT_PATIENCE = 8


@dataclass(kw_only=True)
class StaticState(State):
    """The state of the static solver: the common fields only, with no u^{n-1} (each load's
    solution is at rest) and ``step`` counting linear solves. Its factorisations are rebuilt
    on resume, so a checkpoint holds no arrays of its own."""


class StaticSolve(QuasiStaticSolver):
    """The implicit static solver; see the module docstring."""

    tag = "static"
    schema = StaticSolver
    bytes_per_entry = BYTES_PER_ENTRY
    takes_platens = True  # impactors of prescribed velocity: perifrac.contact.Platens

    @classmethod
    def check_ranks(cls, spec: StaticSolver, ranks: int) -> None:
        """On several ranks the linear system is PETSc's (:mod:`perifrac.solvers.distributed`):
        ``solver.linear_solver: petsc``, with brittle bonds (no path following)."""
        if ranks > 1 and spec.linear_solver not in linear.PETSC_SOLVERS:
            raise CaseError(
                "solver.linear_solver",
                spec.linear_solver,
                f"the implicit static solver on {ranks} MPI ranks solves through PETSc: set "
                "solver.linear_solver: petsc (installed by `make petsc`, docs/parallel.md) "
                "or petsc-mumps (`make petsc-mumps`), or run it without mpiexec",
            )
        if ranks > 1 and spec.control is not None:
            raise CaseError(
                "solver.control",
                spec.control.type,
                f"path following runs on one process, not on {ranks} MPI ranks: run it "
                "without mpiexec",
            )

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Softening bonds (not taken yet), loads the rigid-body pins would carry
        (:func:`check_supports`), and a linear solver that is not installed."""
        spec = model.settings.solver
        damage = model.material.damage
        material = model.material
        additive = isinstance(material, AssembledTangent) and material.additive_stiffness
        if getattr(damage, "softening", False) and not additive:
            raise CaseError(
                "solver.type",
                "static",
                f"takes softening bonds ({damage.name}) with the bond-based model only, whose "
                f"secant stiffness is a sum over bonds; {material.model} with softening: use "
                "adr, damped or explicit",
            )
        if spec.control is not None:
            from perifrac.gauges import ControlGauge

            if not getattr(damage, "softening", False):
                raise CaseError(
                    "solver.control",
                    spec.control.type,
                    "path following needs a softening law (material.damage.law: bilinear, "
                    "trilinear or exponential); a brittle bond has no branch to follow: use "
                    "load_control (the critical-load search)",
                )
            ControlGauge(model, spec.control.gauge)  # a distance gauge of the case
        if spec.lps_tangent is not None and not isinstance(model.material, MatrixFreeTangent):
            raise CaseError(
                "solver.lps_tangent",
                spec.lps_tangent,
                f"is for material.model: lps; {model.material.model} has a bond-based tangent "
                "that is assembled: leave solver.lps_tangent out",
            )
        if model.comm.size > 1 or spec.linear_solver in linear.PETSC_SOLVERS:
            check_petsc(model)
        if model.settings.impactors or model.settings.contact.short_range:
            check_platens(model)
        if not model.settings.impactors:  # platens may hold what no condition does: soft pins
            check_supports(model)
        try:
            method = linear.choose(spec.linear_solver, model.n * model.dim)
        except ValueError as exc:
            raise CaseError("solver.linear_solver", spec.linear_solver, str(exc)) from None
        if method == "pardiso" and model.comm.size == 1:
            check_direct_memory(model, spec.linear_solver)

    @classmethod
    def matrix_reach(cls, spec: StaticSolver, tangent_reach: float) -> float:
        """The material's ``tangent_reach`` where its tangent is assembled (a material with a
        matrix-free one, LPS, unless ``solver.lps_tangent: assembled``, factors the bonds'
        pattern of its preconditioner), else the bonds' pattern."""
        if (spec.lps_tangent or DEFAULT_LPS_TANGENT) == "assembled":
            return tangent_reach
        return 1.0

    @classmethod
    def steps_per_part(cls, spec: StaticSolver) -> int:
        return (spec.max_iterations + 1) * (spec.max_breaking_solves + 1)

    @classmethod
    def part_bound(cls, model: Model, dt: float) -> float:
        return math.inf  # see increment_bound

    @classmethod
    def work_unit(cls, spec: StaticSolver) -> tuple[int, str]:
        # one solve, whose assembly touches every entry once
        return 1, "solve"

    @classmethod
    def init(cls, model: Model, dt: float) -> StaticState:
        """The undeformed body, unloaded (``dt`` is the post-failure dynamics' time step)."""
        return StaticState(
            **rest_fields(model, dt, cls.initial_load_factor(model.settings.solver))
        )

    def __init__(self, model: Model):
        super().__init__(model)
        n, d = model.n, model.dim
        fixed = model.conditions.fixed.astype(bool)
        #: several ranks: the whole body's pins, on the rank that owns each
        distributed = model.comm.size > 1
        if distributed:
            pins = distributed_pins(model, fixed)
        else:
            pins = rigid_pins(model.lattice.points, fixed)
        #: a case with platens: its pins are soft (:data:`SOFT_PIN`), springs in Newton's
        #: matrix only, so that a body held by its platens carries no pin reaction
        held_by_platens = bool(model.settings.impactors)
        self.soft_pins = pins if held_by_platens else np.zeros(0, dtype=np.int64)
        self.pins = np.zeros(0, dtype=np.int64) if held_by_platens else pins
        #: the rigid motions the pins hold (none where the supports hold them all), and what
        #: was removed of them (_drop_rigid): the sum of the removed motions' coefficients
        #: (perifrac.solvers.rigid.FreeMotion.measure), the removals, and the largest one
        #: before its removal as a fraction of the deformation
        self.rigid = None
        if distributed and model.comm.any(bool(pins.size)):  # the whole body's, by reductions
            own = model.n_owned
            volumes = None if model.lattice.volumes is None else model.lattice.volumes[:own]
            points = model.lattice.points[:own]
            self.rigid = DistributedFreeMotion(points, fixed[:own], volumes, model.comm)
        elif pins.size:
            self.rigid = FreeMotion(model.lattice.points, fixed, model.lattice.volumes)
        self.rigid_removed = np.zeros(3 if d == 2 else 6)
        self.rigid_removals = 0
        self.rigid_largest = 0.0
        self._warned: set[str] = set()  # the warnings given, once each per run
        #: the impactors as platens (perifrac.contact.Platens); below, the contact
        #: stiffness at the last residual's u on the free unknowns (platens and short-range
        #: force), and its Woodbury correction of the bonds' exact solver (_solve_contact),
        #: with that solver and its bond states
        self.platens = Platens(model, self.pseudo_period) if model.settings.impactors else None
        #: Silling's short-range force between particles without an intact bond (crack
        #: faces), with its stiffness in the Newton step as the platens'
        on = model.settings.contact.short_range
        self.short_range = ShortRange(model) if on else None
        self.contact_stiffness: sp.csr_matrix | None = None
        self._contact_fix: tuple | None = None
        self.contact_refactorisations = 0
        solve_mask = ~fixed.ravel()
        solve_mask[self.pins] = False
        solve_mask[model.n_owned * d :] = False  # a rank's ghosts are their owners' unknowns
        self.free = np.flatnonzero(solve_mask)
        #: the soft pins' places among the free unknowns, and their springs' stiffness
        #: (set by _assemble, a SOFT_PIN fraction of the matrix's mean diagonal)
        self._soft_rows = np.searchsorted(self.free, self.soft_pins)
        self.soft_stiffness = 0.0
        weights = row_volumes(model)
        self.rhs_weights = None if weights is None else weights[self.free]
        self.method = linear.choose(self.spec.linear_solver, self.free.size)
        self.tangent = tangent_kind(self.spec, model.material)
        #: newton-krylov: the factor is the majorant's, A is applied without a matrix;
        #: finite-difference: A v by differences of the force, the factor of A on the bonds'
        #: pattern by the same differences
        self.krylov = self.tangent in ("newton-krylov", FINITE_DIFFERENCE)
        #: the damage history the tangent is taken at (the state's, set by each solve)
        self.history: dict[str, np.ndarray] | None = None
        #: the bonds' pattern and its column groups, for the finite-difference tangent
        fd = self.tangent == FINITE_DIFFERENCE
        self.fd_sparsity = fd_tangent.sparsity(model) if fd else None
        self.krylov_iterations = 0
        self.loose_shift = 0.0  # the unit row's diagonal of loose particles (_assemble)
        self.pin_reaction = 0.0
        self._nbroke = np.zeros(n, dtype=np.int64)
        self.loose = np.zeros(self.free.size, dtype=bool)  # set by _assemble
        #: the linear system (perifrac.solvers.systems): PETSc's distributed matrix and KSP
        #: (perifrac.solvers.distributed), on one rank or many, else a factorisation whose
        #: broken bonds correct it by a low-rank update where the solve is direct and the
        #: material's stiffness is a sum over bonds (LPS's majorant is; the differences are
        #: the material's own tangent), else CG on the stale factor
        self.linear: LinearSystem
        if self.method in linear.PETSC_SOLVERS:
            from perifrac.solvers.distributed import PetscSystem

            direct = self.method == "petsc-mumps"
            self.linear = PetscSystem(model, self.free, self._local_stiffness, direct)
        else:
            additive = model.material.additive_stiffness or self.tangent == "newton-krylov"
            near_null = rigid_modes(model.lattice.points)[self.free] if d else None
            self.linear = FactoredSystem(self.method, self.free.size, self._assemble,
                                         self._free_stiffness, self._free_change, near_null,
                                         additive)  # fmt: skip
        #: a softening law: equilibrium on the bonds' secants (_equilibrate_secant)
        self.softening = bool(getattr(model.material.damage, "softening", False))
        self.secant_iterations = 0
        #: the counts of a resumed run's earlier part (published at its checkpoint; solve)
        self._counted: dict = {}
        self._entry_rows = model.bonds.rows() if self.softening else None
        #: the bond entries with an end on the displacement drive (_drive_coupling)
        self._drive_entries = None
        if self.softening:
            c = model.conditions
            moved = np.any(c.fixed.astype(bool) & (c.u_fix_load != 0.0), axis=1)
            self._drive_entries = moved[self._entry_rows] | moved[model.bonds.arrays.indices]
        #: a path's steps on the process zone's unknowns (perifrac.solvers.condensed)
        self.condensed = None
        if CondensedPath.eligible(self):
            self.condensed = CondensedPath(self, GAUGE_FLOOR, LINE_SEARCH)
        #: the bonds' events as the path's predictor (perifrac.solvers.events)
        self.events = None
        if (self.condensed is not None and self.spec.path_iteration == "events"
                and EventPredictor.eligible(self)):  # fmt: skip
            self.events = EventPredictor(self.condensed)
        self._condensed_counts: dict[str, int] = {}  # its counts, once it stopped

    def increment_bound(self, state: State) -> float:
        return math.inf

    def solve(self, state: State, recorder) -> str:
        self._counted = dict(state.extra.get("solver_info") or {})
        status = super().solve(state, recorder)
        self.publish(state)
        return status

    def publish(self, state: State) -> None:
        """``state.extra['solver_info']``: the linear solver and its counts so far (with a
        resumed run's earlier part), at the end and at a path's safe points."""
        before = self._counted
        system = self.linear
        counts = {
            "factorisations": system.factorisations,
            "pcg_iterations": system.pcg_iterations,
            "low_rank_solves": system.low_rank_solves,
        }
        if self.softening:
            counts["secant_iterations"] = self.secant_iterations
        if self.condensed is not None or self._condensed_counts:
            counts |= self.condensed.counts() if self.condensed else self._condensed_counts
        if self.events is not None:  # its tangent's updates, and the steps it left
            counts["event_updates"] = self.events.updates
            counts["event_fallbacks"] = self.events.failures
        if self.platens is not None or self.short_range is not None:
            counts["contact_refactorisations"] = self.contact_refactorisations
        if self.tangent is not None:
            counts["krylov_iterations"] = self.krylov_iterations
        extra = system.counts()  # PETSc's: ksp_iterations, pc_setups
        counts |= extra
        total = {k: v + before.get(k, 0) for k, v in counts.items()}
        if "condensed_unknowns" in counts:  # a size, not a count: the run's last
            total["condensed_unknowns"] = counts["condensed_unknowns"]
        info = {"linear_solver": self.method}  # the order summary.json has always had
        info |= {k: total.pop(k) for k in ("factorisations", "pcg_iterations", "low_rank_solves")}
        pinned = int(self.model.comm.sum(int(self.pins.size)))  # the whole body's
        info |= {"pinned_dofs": pinned, "pin_reaction": self.pin_reaction}
        if self.soft_pins.size:
            info["soft_pins"] = int(self.soft_pins.size)
        removed = self._rigid_record(before.get("rigid_motion_removed"))
        if removed is not None:
            info["rigid_motion_removed"] = removed
        keys = ("secant_iterations", "contact_refactorisations", *CondensedPath.COUNTS,
                "event_updates", "event_fallbacks")  # fmt: skip
        info |= {k: total[k] for k in keys if k in total}
        if self.tangent is not None:
            info["tangent" if self.tangent == FINITE_DIFFERENCE else "lps_tangent"] = self.tangent
            info["krylov_iterations"] = total["krylov_iterations"]
        if extra:
            info |= {"ranks": self.model.comm.size} | {k: total[k] for k in extra}
        state.extra["solver_info"] = info

    def _rigid_record(self, before: dict | None) -> dict | None:
        """``solver_info.rigid_motion_removed``: the free rigid motion removed over the run
        (translation, m, and rotation, rad: :func:`perifrac.solvers.rigid.as_report`), with a
        resumed run's earlier part; None where none was."""
        if self.rigid_removals == 0 and before is None:
            return None
        d = self.model.dim
        record = as_report(self.rigid_removed, d)
        record |= {"removals": self.rigid_removals, "largest_fraction": self.rigid_largest}
        if before is not None:
            for key in ("translation", "rotation"):
                record[key] = [a + b for a, b in zip(before[key], record[key], strict=True)]
            record["removals"] += before["removals"]
            record["largest_fraction"] = max(
                record["largest_fraction"], before["largest_fraction"]
            )
        return record

    def _unheld(self, r: np.ndarray, ref: float) -> str | None:
        """Why a load on a body held by soft pins found no equilibrium, where its residual
        ``r`` (n d,) pushes along a rigid motion that no displacement condition holds (the
        platens not yet, or no more, in contact) by more than :data:`UNHELD` of the load's
        norm ``ref``; None else."""
        if not self.soft_pins.size or ref == 0.0:
            return None
        # the free motions on unit lever arms (forces, and moments over the body's size)
        push = float(np.linalg.norm(self.rigid.motions[self.free].T @ r[self.free]))
        if push <= UNHELD * ref:
            return None
        return (
            f"the loads push the body along a rigid motion that nothing holds ({push / ref:.3g} "
            "of the load): the platens do not hold it (not in contact yet, or the body came "
            "apart); start the platens touching the body, or hold it by displacement conditions"
        )

    def _warn_once(self, recorder, key: str, text: str) -> None:
        """A warning line on the terminal, once per run for each ``key``."""
        if key not in self._warned:
            self._warned.add(key)
            recorder.note(f"warning: {text}")

    def _drop_rigid(self, state: State, recorder, rounds: int) -> bool:
        """At a converged load: remove the free rigid motion from u where it exceeds
        :data:`~perifrac.solvers.rigid.RIGID_LEFTOVER` of the deformation (True: the load is
        then to be equilibrated again). The free motions have no stiffness, so removing one
        turns the internal forces by its rotation only: the dead loads' residual that the
        next corrections take (none for a body driven by displacements alone). At the load's
        last equilibrium (False), a warning where the pins carry more than
        :data:`PIN_WARNING` of the load, or where a free rigid motion above the threshold
        is left after :data:`RIGID_ROUNDS` removals."""
        if self.rigid is None:
            return False
        rigid = self.rigid
        if self.soft_pins.size:  # only what the platens' contact does not hold is a datum
            rigid = rigid.within(unheld_combos(rigid.motions[self.free], self.contact_stiffness))
            if rigid.free == 0:
                return False
        coefficients, fraction = rigid.measure(state.u)
        if fraction > RIGID_LEFTOVER and rounds < RIGID_ROUNDS:
            rigid.remove(state.u, coefficients)
            self.rigid_removed += coefficients
            self.rigid_removals += 1
            self.rigid_largest = max(self.rigid_largest, fraction)
            if self.rigid_removals == 1:
                report = as_report(coefficients, self.model.dim)
                moved = ", ".join(f"{v:.3g}" for v in report["translation"])
                turned = ", ".join(f"{v:.3g}" for v in report["rotation"])
                recorder.note(
                    f"a rigid motion the supports leave free, {fraction:.3g} of the "
                    f"deformation, removed at load factor {state.load_factor:.6g} (translation "
                    f"({moved}) m, rotation ({turned}) rad); the removals are summed in "
                    "summary.json, solver_info.rigid_motion_removed"
                )
            return True
        if fraction > RIGID_LEFTOVER:
            self._warn_once(
                recorder,
                "rigid",
                f"a free rigid motion of {fraction:.3g} of the deformation is left at load "
                f"factor {state.load_factor:.6g} after {RIGID_ROUNDS} removals",
            )
        if self.pin_reaction > PIN_WARNING:
            self._warn_once(
                recorder,
                "pins",
                f"the rigid-body pins carry {self.pin_reaction:.3g} of the load at load factor "
                f"{state.load_factor:.6g} (solver_info.pin_reaction): the loads do not balance "
                "on the deformed body, and the solution hangs on the pins; hold the body by "
                "displacement conditions",
            )
        return False

    # -- linear algebra ----------------------------------------------------------------------
    def _assemble(self, bond_state: np.ndarray, scale: np.ndarray | None = None) -> sp.csr_matrix:
        """A on the free degrees of freedom; those of loose particles (every bond broken) get
        a unit row of the matrix's mean diagonal, and the solve leaves them where they are.

        A loose particle has no stiffness, so A would be singular; it carries no force either,
        so unless a load acts on it (then Eq. 19 cannot be met, and the load fails) its
        position does not matter.
        """
        a = stiffness_matrix(self.model, bond_state, self.krylov, self._differences(), scale)
        a = a[self.free][:, self.free].tocsr()
        diag = a.diagonal()
        self.loose = diag == 0.0
        if self.loose.any():
            self.loose_shift = diag[~self.loose].mean()
            a = (a + sp.diags(np.where(self.loose, self.loose_shift, 0.0))).tocsr()
        if self.soft_pins.size:  # springs in the matrix only, not in the residual
            self.soft_stiffness = SOFT_PIN * float(diag[~self.loose].mean())
            springs = np.zeros(a.shape[0])
            springs[self._soft_rows] = self.soft_stiffness
            a = (a + sp.diags(springs)).tocsr()
        return a

    def _differences(self) -> tuple | None:
        """(the damage history, the bonds' sparsity) of the finite-difference tangent, None
        for a material with a tangent of its own."""
        return None if self.fd_sparsity is None else (self.history, self.fd_sparsity)

    def _free_stiffness(self, bond_state: np.ndarray) -> sp.csr_matrix:
        """The stiffness of ``bond_state``'s intact entries on the free unknowns (no loose
        rows, no soft pins): what bonds broken since a factorisation took off."""
        a = stiffness_matrix(self.model, bond_state, self.krylov, self._differences())
        return a[self.free][:, self.free]

    def _free_change(self, change: np.ndarray) -> sp.csr_matrix:
        """:meth:`_change_matrix` on the free unknowns."""
        return self._change_matrix(change)[self.free][:, self.free]

    def _local_stiffness(self, bond_state: np.ndarray) -> sp.csr_matrix:
        """A rank's rows of A on its local degrees of freedom (PETSc's assembly)."""
        return stiffness_matrix(self.model, bond_state)

    def _solve(self, state: State, rhs: np.ndarray, rtol: float) -> np.ndarray:
        if self.rhs_weights is not None:  # the rows of A times V_i (row_volumes)
            rhs = rhs * self.rhs_weights
        self.history = state.history
        if self.contact_stiffness is not None:
            x = self._solve_contact(state, rhs)
        else:
            x = self._solve_system(state, rhs, rtol)
        x[self.loose] = 0.0  # loose particles stay put (see _assemble)
        return x

    def _solve_contact(self, state: State, rhs: np.ndarray) -> np.ndarray:
        """(A + K_c) du = rhs exactly, K_c the contact stiffness of the last residual
        (:attr:`contact_stiffness`: the platens' d x d block per particle in contact, the
        short-range force's four per pair): Woodbury's identity on the bonds' exact solver
        (:meth:`~perifrac.solvers.systems.FactoredSystem.exact`), its columns kept while the
        bonds and that solver stay (a few new ones per Newton step as the contact set
        grows); where the contact spans more unknowns than ``low_rank_limit`` (or the solver
        has no low-rank correction), A + K_c is factored anew."""
        kc = self.contact_stiffness
        system = self.linear
        spans = int(np.count_nonzero(np.diff(kc.indptr)))
        if not system.low_rank_limit or spans > system.low_rank_limit:
            self.contact_refactorisations += 1
            a = system.matrix_for(state.bond_state) + kc
            return np.asarray(linear.factor(self.method, a, system.near_null).solve(rhs))
        base = system.exact(state.bond_state)
        held = self._contact_fix
        if held is None or held[0] is not base or not np.array_equal(held[1], state.bond_state):
            fix = linear.LowRankCorrection(base, self.free.size)
            self._contact_fix = held = (base, state.bond_state.copy(), fix)
        held[2].update(kc)
        system.low_rank_solves += 1
        return np.asarray(held[2].solve(rhs)).reshape(rhs.shape)

    def _solve_system(self, state: State, rhs: np.ndarray, rtol: float) -> np.ndarray:
        """A du = rhs to ``rtol`` (relative, where the solve is iterative): the linear
        system's, or the Krylov path's (:meth:`_solve_krylov`)."""
        if self.krylov:
            return self._solve_krylov(state, rhs, rtol)
        return self.linear.solve(state.bond_state, rhs, rtol)

    def _solve_krylov(self, state: State, rhs: np.ndarray, rtol: float) -> np.ndarray:
        """A du = rhs by CG to ``rtol`` (relative), A applied without its matrix, preconditioned
        by the majorant of these bond states: its factor, corrected for the bonds broken since
        where it can be, else factored anew."""
        bond_state = state.bond_state
        system = self.linear
        precond = system.exact(bond_state)
        if precond is system.correction and system.correction.rank:
            system.low_rank_solves += 1
        m = self.model
        shape = (m.n, m.dim)
        full = np.zeros(m.n * m.dim)
        shift = np.where(self.loose, self.loose_shift, 0.0)

        def product(v):
            full[self.free] = v
            if self.tangent == FINITE_DIFFERENCE:
                av = fd_tangent.tangent_product(m, bond_state, state.history, full.reshape(shape))
            else:
                av = m.material.tangent_product(
                    m.lattice.points, m.bonds.arrays, bond_state, full.reshape(shape)
                )
            av = av.reshape(-1)[self.free]
            if self.rhs_weights is not None:  # rows times V_i, as the matrix's (row_volumes)
                av = av * self.rhs_weights
            return av + shift * v

        n = self.free.size
        op = spla.LinearOperator((n, n), matvec=product, dtype=float)
        x, its = linear.preconditioned_cg(op, rhs, precond, KRYLOV_MAXITER, rtol=rtol)
        self.krylov_iterations += its
        if x is None:
            raise RuntimeError(f"CG did not reach rtol {rtol:.1e} in {KRYLOV_MAXITER} iterations")
        return x

    # -- equilibrium -------------------------------------------------------------------------
    def _residual(
        self, state: State, lam: float, trial: tuple | None = None
    ) -> tuple[np.ndarray, float, float]:
        """L u + b, and the Eq. (19) norms over the unknowns (pins count as supports); L of
        ``trial`` (bond states, damage history) where given, else of the state's."""
        m = self.model
        c = m.conditions
        bond_state, history = trial if trial is not None else (state.bond_state, state.history)
        m.exchange(state.u)  # a rank's ghosts: their owners' u
        f = evaluate_force(m, state.u, bond_state, history)
        b = lam * c.b_load + c.b_const
        kc = None
        if self.platens is not None:  # the platens' pushes act as loads on the body
            b = b + self.platens.force_density(state.u, lam)
            kc = self.platens.tangent(state.u, lam)
        if self.short_range is not None:  # an internal force, as the bonds'
            self.short_range.add(state.u, bond_state, f)
            ks = self.short_range.tangent(state.u, bond_state)
            kc = ks if kc is None else kc + ks
        if kc is not None:
            self.contact_stiffness = kc[self.free][:, self.free].tocsr() if kc.nnz else None
        r = (f + b).ravel()
        total = m.comm.sum  # over the ranks (a serial run's sums as they are)
        psi = math.sqrt(total(float(np.sum(r[self.free] ** 2))))
        ref = math.sqrt(total(float(np.sum(b.ravel()[self.free] ** 2))))
        fixed = c.fixed.astype(bool).ravel()  # a rank's ghosts carry no conditions
        if ref == 0.0:
            ref = math.sqrt(total(float(np.sum(f.ravel()[fixed] ** 2))))
        if m.comm.any(bool(self.pins.size)):
            # a dead load, self-equilibrated on the reference body, leaves a second-order
            # couple on the deformed one: the pins take it; reported, relative to the load
            pinned = math.sqrt(total(float(np.sum(r[self.pins] ** 2))))
            self.pin_reaction = pinned / ref if ref else 0.0
        state.force[:] = f
        return r, psi, ref

    def equilibrate(self, state: StaticState, lam: float, recorder, cap: int | None) -> Outcome:
        """Solve at load factor ``lam``, breaking bonds until none breaks or it runs away."""
        if self.softening:  # a fresh factor per load (a path keeps its own: equilibrate_gauge)
            self.linear.drop()
            return self._equilibrate_secant(state, lam, recorder, cap)
        m = self.model
        c = m.conditions
        spec = self.spec
        lat = m.lattice
        fixed = c.fixed.astype(bool)
        state.u[fixed] = (lam * c.u_fix_load + c.u_fix_const)[fixed]
        state.load_factor = lam
        resume = recorder.take("equilibrate")
        broken = resume["broken"] if resume else 0
        solves = resume["solves"] if resume else 0
        breaking_rounds = resume["rounds"] if resume else 0
        rigid_rounds = 0
        while True:
            for it in range(spec.max_iterations + 1):
                r, psi, ref = self._residual(state, lam)
                state.extra["residual"] = psi / ref if ref > 0 else 0.0
                if ref == 0.0 or psi <= spec.beta * ref:  # paper Eq. (19)
                    break
                if it == spec.max_iterations:
                    why = self._unheld(r, ref) or "Eq. (19) not met by the Newton-type iteration"
                    return Outcome(False, broken, solves, why)
                # inexact Newton: the linear error a FORCING fraction of the Eq. (19) target
                rtol = min(FORCING, max(linear.CG_RTOL, FORCING * spec.beta * ref / psi))
                failed = None
                try:
                    du = self._solve(state, r[self.free], rtol)
                except (RuntimeError, ArithmeticError) as exc:
                    if m.comm.size > 1 and not isinstance(exc, CollectiveError):
                        raise  # one rank's own: the run's failure path ends every rank
                    failed = f"the linear solve failed ({exc})"
                else:
                    if not np.all(np.isfinite(du)):
                        failed = "the linear solve failed"
                if m.comm.any(failed is not None):  # every rank fails the load alike
                    why = failed or "the linear solve failed on another MPI rank"
                    return Outcome(False, broken, solves, why)
                if self.soft_pins.size:  # a body on its platens: at most PLATEN_STEP dx a step
                    du = du * min(1.0, PLATEN_STEP * m.lattice.dx / float(np.abs(du).max()))
                flat = state.u.reshape(-1)
                flat[self.free] += du
                solves += 1
                state.step += 1  # a StaticState counts linear solves
                recorder.status(state, broken, f"{state.step} solves")
            # the history the last residual's force saw (the judgement may grow it)
            seen = {k: v.copy() for k, v in state.history.items()}
            entries = m.kernels.break_bonds(
                lat.points,
                state.u,
                m.bonds.arrays,
                state.bond_state,
                m.material.law(state.history),
                self._nbroke,
                m.workspace(),
            )
            entries = int(m.comm.sum(entries))  # every rank takes the same branch
            recorder.tick(state)
            if entries == 0 and self._drop_rigid(state, recorder, rigid_rounds):
                rigid_rounds += 1  # the pins moved with the body: equilibrium again
                continue
            if entries == 0:  # the last residual's force is L u of this very state
                state.force_of = (state.u.copy(), state.bond_state.copy(), seen)
                return Outcome(True, broken, solves)
            broken += entries // 2
            breaking_rounds += 1
            recorder.status(state, broken, f"{state.step} solves")
            if cap is not None and broken > cap:
                return Outcome(False, broken, solves, "runaway breaking")
            if breaking_rounds >= spec.max_breaking_solves:
                return Outcome(False, broken, solves, "still breaking after max_breaking_solves")
            recorder.loop["equilibrate"] = {
                "broken": broken,
                "solves": solves,
                "rounds": breaking_rounds,
            }
            recorder.safe_point(state)

    # -- softening bonds: the secant iteration -------------------------------------------------
    def _judged(self, state: State) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(bond states, damage history) of the bonds judged at the state's u
        from its committed ones: m = max(m, s), broken where s >= s_c (the stepping kernels'
        rule, on copies; the state keeps its own until the load converges)."""
        m = self.model
        bond_state = state.bond_state.copy()
        history = {k: v.copy() for k, v in state.history.items()}
        m.kernels.break_bonds(
            m.lattice.points,
            state.u,
            m.bonds.arrays,
            bond_state,
            m.material.law(history),
            self._nbroke,
            m.workspace(),
        )
        return bond_state, history

    def accept(self, state: State, judged: tuple, recorder) -> None:
        """A converged load's end: the ``judged`` bond states and history (of its own u)
        become the state's, and the last residual's force is that of this very state."""
        bond_state, history = judged
        state.bond_state[:] = bond_state
        for key, value in history.items():
            state.history[key][:] = value
        seen = {k: v.copy() for k, v in history.items()}
        state.force_of = (state.u.copy(), state.bond_state.copy(), seen)
        recorder.tick(state)

    def _secant_weights(
        self, stretch: np.ndarray, bond_state: np.ndarray, history: dict[str, np.ndarray]
    ) -> np.ndarray:
        """Each bond entry's stiffness weight on its secant at the entries' ``stretch``: 0
        broken, g(m) stretched (the force kernel's f = c g(m) s), 1 compressed (full force) or
        elastic, shape (nb,)."""
        stretched = stretch > 0.0
        g = 1.0 - self.model.material.damage.bond_damage(history, bond_state)  # 0 broken
        return np.where(stretched | (bond_state == BROKEN), g, 1.0)

    def _secant_solve(
        self, weights: np.ndarray, rhs: np.ndarray, secant: np.ndarray | None = None
    ) -> np.ndarray:
        """A(weights) du = rhs exactly: the factor (kept from solve to solve and from step to
        step), corrected by the low rank of the entries whose weight changed since it was
        made where that spans few unknowns; else a new factor
        (:meth:`~perifrac.solvers.systems.FactoredSystem.weights_solver`). A
        tangent's weights (negative on the softening branch) are factored as a symmetric
        indefinite matrix (past a limit point of the load factor the structure's tangent is
        indefinite, and a Cholesky factor of it does not exist); ``secant`` (the bonds'
        secant weights, symmetric positive definite) is the fallback where the solver cannot.
        The contact's stiffness of the last residual (platens, short-range force) joins A by
        Woodbury's identity on that solver, made anew for each solve (the solver changes with
        the weights). Raises ArithmeticError where even that fails."""
        if self.rhs_weights is not None:  # the rows of A times V_i (row_volumes)
            rhs = rhs * (self.rhs_weights if rhs.ndim == 1 else self.rhs_weights[:, None])
        solver = self.linear.weights_solver(weights, secant)
        if self.contact_stiffness is not None:  # the contact's K_c: Woodbury on this solver
            fix = linear.LowRankCorrection(solver, self.free.size)
            fix.update(self.contact_stiffness)
            solver = fix
        if rhs.ndim == 2 and self.method not in linear.DIRECT:  # an iterative solve: by columns
            x = np.stack([np.asarray(solver.solve(col)).reshape(-1) for col in rhs.T], axis=1)
        else:
            x = np.asarray(solver.solve(rhs)).reshape(rhs.shape)
        x[self.loose] = 0.0  # loose particles stay put (see _assemble)
        return x

    def _stretches(self, u: np.ndarray) -> np.ndarray:
        """Each bond entry's stretch at ``u``, shape (nb,)."""
        b = self.model.bonds.arrays
        out = np.empty(b.indices.size)
        entry_stretches(self.model.lattice.points, u, b.indptr, b.indices, b.length, out)
        return out

    def opening_gauge(self, state: StaticState) -> BondStretchGauge | None:
        """The stretch of the most stretched bond on its softening branch (intact, between
        s_y and s_c) as a gauge: the crack's opening where it is still cohesive, which grows
        while the crack opens, wherever the case's own gauge is; None without such a bond."""
        if not self.softening:
            return None
        damage = self.model.material.damage
        stretch = self._stretches(state.u)
        sy = np.broadcast_to(np.asarray(damage.elastic_limit, dtype=float), stretch.shape)
        sc = np.broadcast_to(np.asarray(damage.critical, dtype=float), stretch.shape)
        soft = (state.bond_state == INTACT) & (stretch > sy) & (stretch < sc)
        if not soft.any():
            return None
        k = int(np.flatnonzero(soft)[np.argmax(stretch[soft])])
        rows = self._entry_rows
        return BondStretchGauge(self.model.lattice.points, rows[k], self.model.bonds.indices[k])

    def equilibrate_gauge(
        self, state: StaticState, gauge, target: float, recorder, patient: bool = True
    ) -> Outcome:
        """Equilibrium where the control ``gauge`` (:class:`perifrac.gauges.ControlGauge`)
        reads ``target``, the load factor an unknown: :meth:`_equilibrate_secant`. Unless
        ``patient`` (a step that may still be halved), Newton in at most
        :data:`PATH_ITERATIONS` corrections; where ``patient``, the secant iteration alone
        in :data:`SECANT_PATIENCE` times ``solver.max_iterations`` (it converges linearly,
        and it gets through the states where Newton's tangent cycles between the bonds'
        branches: the L-panel's, examples/l_panel_static.yaml, just past its peak). The
        factor is kept from step to step, corrected for the entries whose weight changed
        since (:meth:`_secant_solve`), and made anew only where that correction spans too
        many unknowns; its weights go into the checkpoint (:meth:`path_arrays`), and the
        correction's numbers depend on the factor and the weights alone
        (:class:`~perifrac.solvers.linear.CanonicalCorrection`), so a run resumed at a step's
        start repeats its iterates bit for bit."""
        iterations = self.spec.max_iterations
        iterations = SECANT_PATIENCE * iterations if patient else min(iterations, PATH_ITERATIONS)
        if self.condensed is not None:
            saved = state.copy()
            try:
                return self.condensed.equilibrate(
                    state, gauge, target, recorder, iterations, not patient
                )
            except Unfit as exc:  # the full iteration from here on
                state.restore(saved)
                recorder.note(f"  the condensed iteration stops ({exc}); the full one goes on")
                self._condensed_counts = self.condensed.counts()
                self.condensed = None
        return self._equilibrate_secant(
            state, state.load_factor, recorder, None, (gauge, target), iterations, not patient
        )

    def path_arrays(self) -> dict[str, np.ndarray]:
        """What a path's checkpoint keeps of the solver: the bond entries' weights of its
        factor (:data:`FACTOR_WEIGHTS`), where it has one."""
        system = self.linear
        if system.factor is None or system.factored_weights is None:
            return {}
        arrays = {FACTOR_WEIGHTS: system.factored_weights}
        if self.condensed is not None and self.condensed.base is not None:
            arrays[CONDENSED_ORDER] = self.condensed.order_ranks()
        return arrays

    def resume_path(self, arrays: dict[str, np.ndarray]) -> None:
        """Make the factor of a checkpoint's :meth:`path_arrays` again: the same matrix, so
        the same factor, and the path goes on as it would have."""
        weights = arrays.get(FACTOR_WEIGHTS)
        if weights is not None:
            self.linear.refactor_weights(np.asarray(weights, dtype=np.float64))
            self.linear.factorisations -= 1  # made again: the run's earlier part counted it
            ranks = arrays.get(CONDENSED_ORDER)
            if self.condensed is not None and ranks is not None:
                self.condensed.resume(np.asarray(weights, dtype=np.float64), ranks)

    def _load_derivative(self, state: State, lam: float, judged: tuple, r: np.ndarray):
        """dR/dlambda on the unknowns, R = L u + b at the bonds ``judged``: the loads'
        pattern and the forces of the displacement drive moved by :data:`LOAD_STEP` (a
        difference of the force kernel; the bond states held, so it is the secant's: the
        bordered Newton step adds :meth:`_drive_coupling` for the tangent's)."""
        c = self.model.conditions
        fixed = c.fixed.astype(bool)
        saved = state.u[fixed].copy()
        state.u[fixed] += LOAD_STEP * c.u_fix_load[fixed]
        moved, _, _ = self._residual(state, lam + LOAD_STEP, judged)
        state.u[fixed] = saved
        return (moved - r)[self.free] / LOAD_STEP

    def _drive_coupling(self, change: np.ndarray, drive: np.ndarray) -> np.ndarray:
        """D[free, fixed] times the drive's pattern ``drive`` (n, d), D the stiffness of the
        bond entries' weight ``change``: what turns dR/dlambda on the secants (the
        difference of :meth:`_load_derivative`, bond states held) into dR/dlambda on the
        weights of the tangent, for the bonds between a driven particle and a free one that
        soften (a bond of the load point loading past s_y: on its secant the bordered
        system's load column is off by the difference, and Newton converges only linearly;
        measured on examples/petersson_beam.yaml, a factor 0.3 per iteration)."""
        change = np.where(self._drive_entries, change, 0.0)  # the others leave it alone
        if not np.any(change):
            return np.zeros(self.free.size)
        return self._change_matrix(change)[self.free] @ drive.reshape(-1)

    def _change_matrix(self, change: np.ndarray) -> sp.csr_matrix:
        """D = the stiffness of the bond entries times ``change`` (nb,) on all n d degrees of
        freedom (:func:`stiffness_matrix`'s, the entries of change 0 left out): assembled from
        the changed entries alone where the material can (``entry_stiffness_coo``), at the
        cost of those entries, not of the body's."""
        m = self.model
        subset = getattr(m.material, "entry_stiffness_coo", None)
        if subset is None:
            return stiffness_matrix(m, weighted(change), scale=change)
        entries = np.flatnonzero(change)
        owners = m.bonds.rows() if self._entry_rows is None else self._entry_rows
        rows, cols, vals = subset(m.lattice.points, owners, m.bonds.arrays, entries, change)
        ndof = m.n * m.dim
        a = sp.csr_matrix((vals, (rows, cols)), shape=(ndof, ndof))
        weights = row_volumes(m)
        return a if weights is None else sp.diags(weights) @ a

    def _equilibrate_secant(
        self,
        state: StaticState,
        lam: float,
        recorder,
        cap: int | None,
        control=None,
        iterations: int | None = None,
        tangent: bool = True,
    ) -> Outcome:
        """Equilibrium at ``lam`` with softening bonds, or, with ``control`` (a gauge and its
        target), where the gauge reads its target, lambda an unknown.

        Each evaluation judges the bonds at the current u from the last converged load's
        history (m = max(m, s), broken past s_c; none kept between iterations, so no iterate
        leaves damage behind) and takes the Eq. (19) residual with them. Each correction is a
        Newton step with the consistent tangent of the bond forces (each bond's stiffness
        times :meth:`~perifrac.damage.softening.Softening.tangent_weights`: negative on the
        softening branch, the secant where a bond unloads), with a backtracking line search
        on the residual (:data:`LINE_SEARCH`); where none of its lengths lowers it, or the
        tangent cannot be factored, a secant step (each bond on its secant: symmetric
        positive definite) instead. Under gauge control each correction solves the bordered
        system of the gauge's constraint by two solves with one matrix, A a = R and
        A b = dR/dlambda: du = a + dlambda b, dlambda from the linearised gauge. The judged
        states become the state's once Eq. (19) holds (and the gauge reads its target to
        beta of the step): the damage of a converged load is that of its own displacement,
        and it never decreases. ``iterations`` caps the corrections (``solver.max_iterations``
        where None); without ``tangent``, every correction is a secant step.
        """
        m = self.model
        c = m.conditions
        spec = self.spec
        fixed = c.fixed.astype(bool)
        drive = np.where(fixed, c.u_fix_load, 0.0)
        if control is None:
            state.u[fixed] = (lam * c.u_fix_load + c.u_fix_const)[fixed]
            state.load_factor = lam
        else:
            gauge, target = control
            scale = max(abs(target - gauge.value(state.u)), GAUGE_FLOOR * abs(target))
        before = state.history[MAX_STRETCH]
        flat = state.u.reshape(-1)
        solves = 0

        def evaluate():
            judged = self._judged(state)
            r, psi, ref = self._residual(state, state.load_factor, judged)
            rel = psi / ref if ref > 0 else 0.0
            if control is not None:
                gap = target - gauge.value(state.u)
                return judged, r, max(rel, abs(gap) / scale), gap
            return judged, r, rel, 0.0

        def move(u0: np.ndarray, lam0: float, du: np.ndarray, dlam: float, alpha: float):
            flat[self.free] = u0 + alpha * du
            state.load_factor = lam0 + alpha * dlam
            state.u[fixed] = (state.load_factor * c.u_fix_load + c.u_fix_const)[fixed]

        def correction(weights, judged, r, gap, secant=None):
            if control is None:
                return self._secant_solve(weights, r[self.free], secant), 0.0
            q = self._load_derivative(state, state.load_factor, judged, r)
            if secant is not None:  # the drive's bonds on their tangents, as A's
                q = q - self._drive_coupling(weights - secant, drive)
            du, b = self._secant_solve(weights, np.stack([r[self.free], q], axis=1), secant).T
            grad = gauge.gradient(state.u)
            g_free = grad.reshape(-1)[self.free]
            slope = float(g_free @ b + np.sum(grad * drive))
            if slope == 0.0:
                raise ArithmeticError("the gauge does not move with the load")
            dlam = (gap - float(g_free @ du)) / slope
            return du + dlam * b, dlam

        judged, r, merit, gap = evaluate()
        limit = spec.max_iterations if iterations is None else iterations
        rounds = 0  # removals of a free rigid motion (_drop_rigid)
        for it in range(limit + 1):
            bond_state, history = judged
            broken = int(np.count_nonzero(bond_state != state.bond_state)) // 2
            state.extra["residual"] = merit
            if merit <= spec.beta and it < limit and self._drop_rigid(state, recorder, rounds):
                rounds += 1  # the pins moved with the body: judged again
                judged, r, merit, gap = evaluate()
                bond_state, history = judged
                broken = int(np.count_nonzero(bond_state != state.bond_state)) // 2
                state.extra["residual"] = merit
            if merit <= spec.beta:  # paper Eq. (19) (and the gauge on its target)
                self.accept(state, judged, recorder)
                return Outcome(True, broken, solves)
            if cap is not None and broken > cap:
                return Outcome(False, broken, solves, "runaway breaking")
            if it == limit:
                return Outcome(False, broken, solves, "Eq. (19) not met by the Newton iteration")
            u0, lam0 = flat[self.free].copy(), state.load_factor
            stretch = self._stretches(state.u)
            secant = self._secant_weights(stretch, bond_state, history)
            accepted = False
            du = None
            if tangent:  # else the secant iteration alone
                newton = m.material.damage.tangent_weights(stretch, before, bond_state)
                try:
                    du, dlam = correction(newton, judged, r, gap, secant)
                    solves += 1
                except (RuntimeError, ArithmeticError):
                    du = None
            if du is not None and np.all(np.isfinite(du)) and math.isfinite(dlam):
                for alpha in LINE_SEARCH:
                    move(u0, lam0, du, dlam, alpha)
                    trial = evaluate()
                    if trial[2] < merit:
                        judged, r, merit, gap = trial
                        accepted = True
                        break
            if not accepted:
                move(u0, lam0, np.zeros_like(u0), 0.0, 0.0)
                try:
                    du, dlam = correction(secant, judged, r, gap)
                except (RuntimeError, ArithmeticError) as exc:
                    return Outcome(False, broken, solves, f"the linear solve failed ({exc})")
                if not (np.all(np.isfinite(du)) and math.isfinite(dlam)):
                    return Outcome(False, broken, solves, "the linear solve failed")
                move(u0, lam0, du, dlam, 1.0)
                solves += 1
                self.secant_iterations += 1
                judged, r, merit, gap = evaluate()
            state.step += 1  # a StaticState counts corrections
            recorder.status(state, broken, f"{state.step} solves")
        raise AssertionError("unreachable")  # pragma: no cover - the loop returns
