"""The solvers by ``solver.type``, the discriminator of :data:`perifrac.schema.Solver`.

Adding a solver: a class that keeps :class:`~perifrac.solvers.interface.Solver` (its ``tag``
and ``schema`` class among its attributes), its schema class in the ``Solver`` union of
:mod:`perifrac.schema`, and the class in :data:`SOLVERS` here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from perifrac.solvers.adr import AdaptiveRelaxation
from perifrac.solvers.damped import DampedRelaxation
from perifrac.solvers.explicit import ExplicitDynamics
from perifrac.solvers.static import StaticSolve

if TYPE_CHECKING:
    from pydantic import BaseModel

    from perifrac.solvers.interface import Solver

#: every solver, by its tag
SOLVERS: dict[str, type[Solver]] = {
    cls.tag: cls for cls in (ExplicitDynamics, DampedRelaxation, AdaptiveRelaxation, StaticSolve)
}


def solver_class(spec: BaseModel) -> type[Solver]:
    """The class of the solver a case's ``solver`` mapping ``spec`` selects."""
    return SOLVERS[spec.type]
