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

Numba keys a cached function on its own source file only: after editing a material's force,
delete ``src/perifrac/kernels/__pycache__`` so that the integrators compile it anew.

Everything else a solver needs from a material runs in Python, on the model's
:class:`~perifrac.bonds.arrays.BondArrays`: the stability sum for the time step, the
Gershgorin density of ADR, the tangent stiffness triplets of the static solver and the
strain energy density of the outputs. A material whose tangent is costly to assemble (LPS,
whose dilatation couples particles 2 delta apart) adds ``tangent_product(x, bonds, state, v)``
(A v without the matrix, shape (n, d)) and ``preconditioner_coo(x, bonds, state)`` (the
triplets of a bond-based matrix that bounds A, a sum over bonds): the static solver's
``solver.lps_tangent: newton-krylov`` takes them, and refuses the key for a material without.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from perifrac.bonds.arrays import BondArrays


def particle_force(params, damage, bonds, state, i, xf, uf, d, allow_break, scratch, t):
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


class Material(Protocol):
    """What a material supplies: its kernel parameters, per-bond constants, elastic constants
    and the bond sums the solvers need. Arrays are the model's (n particles, nb bond entries,
    d dimensions)."""

    #: the scalars the force kernels take; its type selects the :func:`particle_force` overload
    params: NamedTuple
    #: workspace floats per bond entry of the force (:meth:`perifrac.model.Model.workspace`)
    scratch_per_entry: int
    #: ``plane_stress``, ``plane_strain`` or ``3d``: the setting of its elastic constants
    dimension: str
    #: whether the tangent stiffness is a sum of one term per bond entry, so that the
    #: stiffness of some bonds is :meth:`stiffness_coo` with only those intact: the static
    #: solver then corrects its factor for broken bonds by a low-rank update
    additive_stiffness: bool
    #: its name in ``material.model`` (``bond``, ``lps``), which summary.json reports
    model: str

    @property
    def critical_stretch(self) -> float:
        """s0 (inf where bonds never break)."""

    @property
    def youngs_modulus(self) -> float:
        """E, Pa."""

    @property
    def poisson(self) -> float:
        """Poisson's ratio of the model."""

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
        """The material with the per-particle constants that need its bonds (LPS: the
        weighted volume); ``exchange`` (a rank's halo, None serially) fills the ghost rows.
        A material with none returns itself."""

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

    def stiffness_coo(self, x: np.ndarray, bonds: BondArrays, state: np.ndarray) -> tuple:
        """(rows, cols, vals) of the tangent stiffness A = -dL/du, intact bonds only."""

    def strain_energy_density(
        self, x: np.ndarray, u: np.ndarray, bonds: BondArrays, state: np.ndarray, out: np.ndarray
    ) -> None:
        """W per particle at displacement u (n, d), shape (n,), J/m^3."""
