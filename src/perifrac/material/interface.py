"""What a material supplies to the solvers (issue 15's material interface).

A material is a Python object (:class:`Material`) plus one Numba-level function, the force
on a particle with breaking. The integrators (:mod:`perifrac.kernels.forces`,
:mod:`perifrac.kernels.adr`) call the generic :func:`particle_force`; each material registers
its implementation with ``numba.extending.overload`` for the type of its own parameter
NamedTuple (``Material.params``), so the integrators import no material, Numba picks the law
from the argument's type at compile time, and the compiled integrators stay in the on-disk
cache (a factory closing over a material's njit function would be compiled anew in every
process). The bond-based model of the paper (:mod:`perifrac.material.bond_based`) is the
first implementation.

A state-based material needs a first pass over every particle before any force: the
dilatation theta_i of :mod:`perifrac.material.lps`. The kernels call the generic
:func:`first_pass` once per force evaluation, before the loop over :func:`particle_force`;
the bond-based overload does nothing, so it compiles away and the bond-based kernels stay
bitwise and as fast. The first pass sees the bond states before the step breaks any (as
Peridigm's dilatation does): the bonds a force pass breaks leave the next step's dilatation.
A rank of a parallel run needs its ghosts' share of that pass before the forces: it runs the
pass alone (the backend's ``first_pass`` kernel), exchanges what the pass wrote
(:meth:`Material.split_params`), then calls the force kernels with params that skip it.

Numba keys a cached function on its own source file only; perifrac keys its cache folder on
the sources of ``material/``, ``damage/``, ``kernels/`` and ``bonds/``
(:mod:`perifrac.numba_cache`), so an edit of a material's force compiles the integrators
anew.

Everything else a solver needs from a material runs in Python, on the model's
:class:`~perifrac.bonds.arrays.BondArrays`: the stability sum for the time step, the
Gershgorin density of ADR and the strain energy density of the outputs. The static solver
takes the tangent stiffness triplets of an :class:`AssembledTangent`; a material whose tangent
is costly to assemble (LPS, whose dilatation couples particles 2 delta apart) is a
:class:`MatrixFreeTangent` (A v without the matrix, and the triplets of a bond-based matrix
that bounds A, a sum over bonds), which ``solver.lps_tangent: newton-krylov`` takes; for any
other the solver applies a J v by finite differences of the force
(:mod:`perifrac.solvers.fd_tangent`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from perifrac.bonds.arrays import BondArrays
from perifrac.damage.interface import DamageModel


def particle_force(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
    """Internal force density on particle i (N/m^3) and the bond entries it broke.

    A stub for Numba: a material overloads it for the type of its ``params``; in Python it
    only raises.

    Parameters
    ----------
    params
        The material's parameter NamedTuple (:meth:`Material.kernel_params`).
    damage
        Its damage model's kernel parameters
        (:meth:`perifrac.damage.interface.DamageModel.kernel_params`), which the loop hands
        to :func:`~perifrac.damage.interface.judge_bond` and
        :func:`~perifrac.damage.interface.damaged_coef` for every entry.
    bonds
        The model's :class:`~perifrac.bonds.arrays.BondArrays`.
    state
        Bond states, shape (nb,), uint8; entries that break here turn to 0 (with
        ``allow_break``).
    i
        The particle.
    xf, uf
        Positions and displacements, flattened to shape (n d,), m.
    d
        The dimension, 2 or 3.
    allow_break
        1 where bonds may break, 0 where not: an int, since Numba's parfor alias analysis
        takes a bool passed to an inlined function for an array alias and would drop the
        parallel loop's no-alias attributes (and with them LLVM's vectorisation).
    scratch, t
        Workspace of :meth:`perifrac.model.Model.workspace` and the calling thread's row.

    Returns
    -------
    tuple
        (f0, f1, f2, broke): the force density's components (f2 = 0 in 2D) and the number of
        bond entries broken.
    """
    raise NotImplementedError("particle_force runs in Numba kernels only, via an overload")


def first_pass(params, damage, bonds, state, xf, uf, d):
    """The pass over every particle that the forces need first (a state-based material's
    dilatation), written into the material's own arrays in ``params``; returns nothing.

    A stub for Numba like :func:`particle_force`: a material overloads it for its ``params``
    type (the bond-based one with a body that does nothing). ``damage``, ``bonds``,
    ``state``, ``xf``, ``uf`` and ``d`` are those of :func:`particle_force`; ``state`` is
    read, never written.
    """
    raise NotImplementedError("first_pass runs in Numba kernels only, via an overload")


@runtime_checkable
class Material(Protocol):
    """What a material supplies: its kernel parameters, its damage model, per-bond constants,
    elastic constants, the bond sums the solvers need and what the outputs report of it.
    Arrays are the model's (n particles, nb bond entries, d dimensions).

    ``tests/unit/material/test_conformance.py`` runs every material (bond-based, LPS, blocks
    and a test material of its own) through every solver, a checkpoint's round trip and two
    MPI ranks, and checks ``isinstance(material, Material)``. A material that also supplies
    its tangent stiffness is an :class:`AssembledTangent` (bond-based) or a
    :class:`MatrixFreeTangent` (LPS); the static solver takes a matrix-free J v by finite
    differences of the force from any other (:mod:`perifrac.solvers.fd_tangent`).
    :class:`~perifrac.material.defaults.MaterialDefaults` gives a new material the members
    that follow from the others.
    """

    #: its name in ``material.model`` (``bond``, ``lps``), which summary.json reports
    model: str
    #: ``plane_stress``, ``plane_strain`` or ``3d``: the setting of its elastic constants
    dimension: str
    #: workspace floats per bond entry of the force (:meth:`perifrac.model.Model.workspace`);
    #: a material that stores its terms there in :mod:`perifrac.material.scratch`'s layout
    #: (at least d floats an entry) gets the bond-force stress in the frames
    #: (:func:`perifrac.kernels.fields.bond_stress`), one that keeps none (0) Hooke's law
    #: on the fitted strain
    scratch_per_entry: int
    #: whether the tangent stiffness is a sum of one term per bond entry, so that the
    #: stiffness of some bonds is the material's with only those intact: the static solver
    #: then corrects its factor for broken bonds by a low-rank update
    additive_stiffness: bool
    #: how its bonds fail and what they remember (:class:`perifrac.damage.interface.
    #: DamageModel`)
    damage: DamageModel

    @property
    def params(self) -> NamedTuple:
        """The scalars and arrays its force kernels take (no damage model's: see
        :meth:`law`); the type selects the :func:`particle_force` overload."""

    def law(self, history: Mapping[str, np.ndarray]) -> tuple[NamedTuple, NamedTuple]:
        """The kernels' ``law``: (:attr:`params`, the damage model's kernel parameters over a
        solver state's damage ``history``)."""

    @property
    def critical_stretch(self) -> float:
        """The damage model's smallest stretch of failure (inf where bonds never break)."""

    @property
    def onset_stretch(self) -> float:
        """The stretch up to which every bond is elastic (a softening law's s_y; the critical
        stretch of a brittle rule): the quasi-static solvers bound their increments by it."""

    @property
    def youngs_modulus(self) -> float:
        """E, Pa."""

    @property
    def poisson(self) -> float:
        """Poisson's ratio of the model."""

    @property
    def contact_modulus(self) -> float:
        """The micro-modulus c of Silling's short-range contact force, N/m^6 (2D: per unit
        thickness), which ``contact.stiffness`` multiplies (:mod:`perifrac.contact`)."""

    def summary(self) -> dict:
        """Its entries in summary.json: ``c0`` (None where it has none), the damage model's
        (``critical_stretch`` ...), ``model``, ``poissons_ratio`` and its own."""

    def info_lines(self, factor: float | None) -> list[tuple[str, str]]:
        """``perifrac info``'s (label, text) lines; ``factor``: the toughness factor that a
        calibrated critical stretch was divided by, None elsewhere."""

    def bond_constants(
        self,
        lengths: np.ndarray,
        vectors: np.ndarray,
        volumes: np.ndarray | None = None,
        radii: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(cv, vfac) of the bonds of reference lengths ``lengths`` (nb,) and vectors xi
        ``vectors`` (nb, d), m (see BondArrays); off a lattice, with the neighbours' volumes
        V_j and equivalent radii r_j (nb,)."""

    def on_bonds(self, bonds: BondArrays, exchange=None) -> Material:
        """The material with what needs its bonds (LPS: the weighted volume; bond-based: the
        byte codes of the bond constants); ``exchange`` (a rank's halo, None serially) fills
        the ghost rows. A material with none returns itself."""

    def check_bonds(self, bonds: BondArrays) -> None:
        """Raise ValueError where what :meth:`on_bonds` made belongs to other bonds (a model
        built from parts calls it)."""

    def split_params(self) -> tuple[NamedTuple, tuple[np.ndarray, ...]] | None:
        """For a rank of a parallel run, whose ghosts need the first pass's values before the
        force pass: (the params of a force pass that skips :func:`first_pass`, the
        per-particle arrays that pass writes, each shape (n,)); the rank runs the pass
        itself and exchanges those arrays in between. None for a material without a first
        pass (bond-based): a rank then runs its kernels as they are."""

    def stability_sum(self, bonds: BondArrays, out: np.ndarray) -> None:
        """Per particle the stiffness sum of the Silling-Askari bound, shape (n,), N/m^4."""

    def gershgorin_density(self, x: np.ndarray, bonds: BondArrays, out: np.ndarray) -> None:
        """ADR's fictitious density per degree of freedom, shape (n, d)."""

    def strain_energy_density(
        self,
        x: np.ndarray,
        u: np.ndarray,
        bonds: BondArrays,
        state: np.ndarray,
        out: np.ndarray,
        history=None,
    ) -> None:
        """W per particle at displacement u (n, d), shape (n,), J/m^3; ``history`` the
        state's damage history (None: none)."""


@runtime_checkable
class AssembledTangent(Protocol):
    """A material that assembles its tangent stiffness (bond-based): the static solver
    factors it."""

    def stiffness_coo(
        self, x: np.ndarray, bonds: BondArrays, state: np.ndarray, scale=None
    ) -> tuple:
        """(rows, cols, vals) of the tangent stiffness A = -dL/du at the reference
        configuration, intact bonds only, N/m^5; each bond entry's stiffness times ``scale``
        (nb,) where given (the secant of a softening law, for materials with
        ``additive_stiffness``)."""


@runtime_checkable
class MatrixFreeTangent(Protocol):
    """A material whose tangent is costly to assemble (LPS): ``solver.lps_tangent:
    newton-krylov`` applies it without a matrix, preconditioned by a bond-based bound."""

    def tangent_product(
        self, x: np.ndarray, bonds: BondArrays, state: np.ndarray, v: np.ndarray
    ) -> np.ndarray:
        """A v without the matrix, shape (n, d), N/m^3."""

    def preconditioner_coo(self, x: np.ndarray, bonds: BondArrays, state: np.ndarray) -> tuple:
        """(rows, cols, vals) of a bond-based matrix that bounds A, a sum over bonds."""
