"""A body ready to solve, built from its parts: particles, bonds, material, conditions, and
the run's settings as plain data. No case file's object is inside: a user may build a
:class:`Model` in Python from parts, and :func:`perifrac.build.build_model` builds one from a
case (the case -> model layer, where every check of the case file happens).

A serial model holds the whole body; a rank of a parallel run holds its own particles and
their ghosts in a :class:`~perifrac.parallel.partition.LocalModel`, which extends this class
and overrides its parallel hooks (``comm``, ``n_owned``, ``exchange`` ...): the solvers call
them and are the same code serially and on a rank.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from functools import cache, cached_property
from typing import TYPE_CHECKING, ClassVar

import numba
import numpy as np

from perifrac.bonds.arrays import BondArrays
from perifrac.bonds.search import BondFamily
from perifrac.conditions import Conditions
from perifrac.geometry.lattice import Lattice
from perifrac.kernels.backend import NUMBA, Backend
from perifrac.material.blocks import BlockMap
from perifrac.material.interface import Material
from perifrac.material.scratch import ROW_PADDING
from perifrac.schema import Contact as ContactSpec
from perifrac.schema import Geometry, Output, RunOptions
from perifrac.serial import SERIAL

if TYPE_CHECKING:
    from pydantic import BaseModel


@cache
def _protocol_members() -> tuple[str, ...]:
    """The members :class:`~perifrac.material.interface.Material` asks of a material."""
    names = set(Material.__annotations__) | {
        k for k in vars(Material) if not k.startswith("_") and k != "mro"
    }
    return tuple(sorted(names))


def _missing_members(material) -> list[str]:
    """The members of the material protocol that ``material`` lacks, looked up without
    evaluating them (``isinstance`` on the Protocol would compute every property: the
    contact modulus's integral, the kernel parameters)."""
    absent = object()
    return [
        k for k in _protocol_members() if inspect.getattr_static(material, k, absent) is absent
    ]


@dataclass(frozen=True)
class Bonds(BondFamily):
    """The bond part: the neighbour search's CSR result with each entry's constants and its
    initial state beside it.

    Attributes
    ----------
    cv
        The material's per-bond constant (:meth:`Material.bond_constants`; bond-based: c(|xi|)
        V, with the reference partial volume folded in for the ``paper-reference`` and
        ``none`` rules, and the surface correction), shape (nb,), N/m^4.
    vfac
        Reference partial-volume factors V_ij / V of Eq. (21), shape (nb,), float32 (they
        weigh bonds in damage and the deformation gradient).
    state0
        Initial bond states (1 intact, 2 unbreakable), shape (nb,), uint8.
    """

    cv: np.ndarray
    vfac: np.ndarray
    state0: np.ndarray

    @cached_property
    def arrays(self) -> BondArrays:
        """The bonds and their constants as the kernels' bundle (the same arrays)."""
        return BondArrays(self.indptr, self.indices, self.lengths, self.cv, self.vfac)


@dataclass(frozen=True, kw_only=True)
class Settings:
    """What the solvers and outputs need of a run's settings, as plain data.

    Attributes
    ----------
    solver
        The solver's spec, a member of :data:`perifrac.schema.Solver` (its ``type`` picks the
        class, :func:`perifrac.solvers.registry.solver_class`).
    output
        History, VTK frame and plot settings.
    checkpoints
        When checkpoints are written (a case file's ``run`` mapping).
    name
        The run's name, in titles and ``summary.json``.
    case_hash
        What ties a checkpoint to the case that wrote it
        (:func:`perifrac.output.checkpoint.case_hash`; empty for a model built without one).
    geometry
        The case's geometry mapping (outline, holes, pre-cracks), which the figures draw
        (:func:`perifrac.output.overlay.model_scene`); None for a model built without a case,
        whose figures outline the lattice's box.
    gauges
        The case's ``gauges`` specs (:mod:`perifrac.gauges`), checked against the body.
    impactors, contact
        The case's ``impactors`` specs and its ``contact`` settings (:mod:`perifrac.contact`);
        none and off for a model built without them.
    """

    solver: BaseModel
    output: Output = field(default_factory=Output)
    checkpoints: RunOptions = field(default_factory=RunOptions)
    name: str = "model"
    case_hash: str = ""
    geometry: Geometry | None = None
    gauges: list = field(default_factory=list)
    impactors: list = field(default_factory=list)
    contact: ContactSpec = field(default_factory=ContactSpec)


@dataclass(kw_only=True)
class Model:
    """A discretised body.

    Attributes
    ----------
    lattice
        The particles: reference positions (n, d) m, dx, the box and its fictitious layers.
    volume
        Particle volume V, m^3 (dx^2 t in 2D); for a body read from a mesh or a point file
        the nominal one, dx^d (times t), and ``lattice.volumes`` holds each particle's.
    horizon
        delta, m.
    density
        Mass density rho, kg/m^3.
    bonds
        The bonds and their constants (:class:`Bonds`).
    material
        The material law (:class:`~perifrac.material.interface.Material`).
    conditions
        Loads and constraints (:class:`~perifrac.conditions.Conditions`).
    settings
        The run's settings (:class:`Settings`).
    sets
        Named particle masks, each shape (n,), bool.
    probes
        Per probe name, the particles its reading averages over.
    kernels
        The backend whose kernels the solvers call (:mod:`perifrac.kernels.backend`; the
        Numba one unless a model is built with another).
    blocks
        Which material block each particle belongs to (:mod:`perifrac.material.blocks`);
        None for a body of one material.
    growth
        What growing each grown pre-crack tip did (:class:`perifrac.build.growth.Growth`);
        empty where every tip is cut.
    """

    #: whether rows beyond ``n_owned`` are ghosts that ``exchange`` refreshes (a rank of a
    #: parallel run); the solvers then step one call per step, exchanging between calls
    distributed: ClassVar[bool] = False

    lattice: Lattice
    volume: float
    horizon: float
    density: float
    bonds: Bonds
    material: Material
    conditions: Conditions
    settings: Settings
    sets: dict[str, np.ndarray] = field(default_factory=dict)
    probes: dict[str, np.ndarray] = field(default_factory=dict)
    kernels: Backend = NUMBA
    blocks: BlockMap | None = None
    growth: tuple = ()

    def __post_init__(self) -> None:
        missing = _missing_members(self.material)
        if missing:
            raise TypeError(
                f"{type(self.material).__name__} is not a perifrac Material: it lacks "
                f"{', '.join(missing)} (perifrac.material.interface.Material)"
            )
        self.material.check_bonds(self.bonds.arrays)

    @property
    def n(self) -> int:
        """Particles held here (on a rank of a parallel run: its own ones and its ghosts)."""
        return self.lattice.n

    @property
    def dim(self) -> int:
        return self.lattice.dim

    # -- the parallel hooks: a serial model's; LocalModel overrides them ----------------------
    @property
    def comm(self):
        """The communicator the reductions go through (a no-op one here)."""
        return SERIAL

    @property
    def n_owned(self) -> int:
        """Particles this process updates: rows 0 .. n_owned - 1 (all of them here)."""
        return self.lattice.n

    @property
    def global_ids(self) -> np.ndarray:
        """Index in the whole body of each particle held here, shape (n,)."""
        return np.arange(self.lattice.n)

    @property
    def n_global(self) -> int:
        """Particles in the whole body."""
        return self.lattice.n

    @property
    def entries_global(self) -> int:
        """Bond entries in the whole body (each bond counts twice)."""
        return self.bonds.n_entries

    def exchange(self, values: np.ndarray) -> None:
        """Refresh the ghost rows of ``values`` (n, d) from their owners (none here)."""

    def gather_owned(self, values: np.ndarray) -> np.ndarray | None:
        """The owned rows of ``values`` (n, ...) of the whole body, in global order, on rank 0
        (None elsewhere): ``values`` itself here."""
        return values

    def whole(self, values: np.ndarray) -> np.ndarray:
        """The owned rows of ``values`` (n, ...) of the whole body, in global order, on every
        rank (collective): ``values`` itself here. For the checks and the pins that need the
        whole body, once per run."""
        return values

    @property
    def weights(self):
        """What a density is integrated with (:func:`~perifrac.geometry.lattice.integrate`):
        the lattice's one particle volume (a float, m^3), or the per-particle volumes of a
        body read from a mesh or a point file, shape (n,), m^3."""
        return self.volume if self.lattice.volumes is None else self.lattice.volumes

    @cached_property
    def bond_weights(self) -> np.ndarray:
        """What damage (Eq. 5) and the strain weigh each bond entry by, shape (nb,), float32:
        V_ij / V_j (``bonds.vfac``) on a lattice, where every V_j is the same; V_ij / V, the
        neighbour's volume relative to the nominal one, on a body read from a file."""
        if self.lattice.volumes is None:
            return self.bonds.vfac
        relative = self.lattice.volumes[self.bonds.indices] / self.volume
        return (self.bonds.vfac * relative).astype(np.float32)

    def particle_volumes(self) -> np.ndarray:
        """Every particle's volume, shape (n,), m^3."""
        if self.lattice.volumes is None:
            return np.full(self.n, self.volume)
        return self.lattice.volumes

    def stable_dt(self) -> float:
        """Silling-Askari bound min_i sqrt(2 rho / sum_j V_ij c_j / |xi_j|), s
        (docs/theory.md section 2)."""
        acc = np.empty(self.n)
        self.material.stability_sum(self.bonds.arrays, acc)
        return math.sqrt(2.0 * self.density / self.comm.max(float(acc.max())))

    def workspace(self) -> np.ndarray:
        """Scratch rows for the force kernels: one per Numba thread, the material's floats per
        bond entry (:mod:`perifrac.material.scratch`) of the particle with the most bonds and
        a padding, so that no two threads' rows share a cache line; shape
        (NUMBA_NUM_THREADS, scratch_per_entry max_degree + ROW_PADDING).

        A new array per call (a few kB), so no two solvers ever share one.
        """
        degree = int(np.diff(self.bonds.indptr).max()) if self.n else 0
        per = self.material.scratch_per_entry
        width = per * max(degree, 1) + ROW_PADDING
        return np.empty((numba.config.NUMBA_NUM_THREADS, width))
