"""What the build layer knows of one material: :class:`MaterialFactory`.

A material of the case file's ``material.model`` has a schema class in the input layer (its
keys: :class:`perifrac.schema.MaterialSpec`) and a factory here, which makes the material
object of a case (:class:`perifrac.material.interface.Material`) and answers the questions
about the case that depend on which material it is: the toughness table's factor, how far
its assembled tangent reaches, ``perifrac info``'s line, the blocks and surface factors it
takes, the keys it refuses off a lattice. :func:`perifrac.build.registry.register_material`
registers the schema class and the factory under one name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from perifrac.errors import CaseError
from perifrac.schema import Case, MaterialSpec

if TYPE_CHECKING:
    from perifrac.bonds.search import BondFamily
    from perifrac.material.blocks import Blocks
    from perifrac.material.interface import Material

#: the key a toughness-table error names
CALIBRATED = "material.critical_stretch.source"


class MaterialFactory:
    """One material's factory; a material subclasses it, sets :attr:`schema` and writes
    :meth:`build`. The other members have defaults that fit a material without the feature:
    no toughness table, the bonds' own tangent pattern, no blocks, no surface correction."""

    #: the schema class of its ``material`` mapping (its ``model`` names the material)
    schema: ClassVar[type[MaterialSpec]]
    #: how far apart, in horizons, the particles its assembled tangent couples: 1 where the
    #: tangent has the bonds' own pattern
    #: (:meth:`perifrac.solvers.interface.Solver.matrix_reach`)
    tangent_reach: ClassVar[float] = 1.0

    def build(self, case: Case, horizon: float, volume: float) -> Material:
        """The material of ``case`` at ``horizon`` (m) and lattice particle ``volume`` (m^3),
        without bonds yet; raises :class:`CaseError` on keys it does not take."""
        raise NotImplementedError

    def describe(self, spec: MaterialSpec) -> str:
        """The material's law in ``perifrac info``'s ``case`` line."""
        return spec.model

    def toughness_factor(self, case: Case) -> float:
        """The toughness table's factor K_PD / sqrt(E' G0) of ``case``, which
        ``critical_stretch.source: calibrated`` divides s0 by; raises :class:`CaseError`
        where the table has none."""
        raise CaseError(
            CALIBRATED,
            "calibrated",
            f"material.model {case.material.model} has no toughness table: use paper, energy, "
            "strength or value",
        )

    def blocks(
        self,
        case: Case,
        sets: dict[str, np.ndarray],
        material: Material,
        horizon: float,
        volume: float,
    ) -> Blocks:
        """The material blocks of ``case`` (it has some), block 0 being ``material``."""
        raise CaseError(
            "blocks", case.blocks[0].name, "are for material.model: bond (one bond-based body)"
        )

    def check_off_lattice(self, case: Case, key: str) -> None:
        """Refuse the material keys that need a lattice, for a body read from the file of
        ``key`` (``geometry.mesh`` or ``geometry.points``)."""

    def surface_factors(
        self,
        case: Case,
        material: Material,
        points: np.ndarray,
        family: BondFamily,
        exchange=None,
    ) -> np.ndarray | None:
        """Per bond entry of ``family`` the factor of the surface correction on its constant
        (``points`` (n, d), m: the family's rows; ``exchange``: a rank's halo), or None
        where the case asks for none."""
        return None
