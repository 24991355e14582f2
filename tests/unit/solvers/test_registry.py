"""The solver registry: one class per ``solver.type`` of the schema, each keeping the
:class:`~perifrac.solvers.interface.Solver` protocol."""

import typing

import pytest

from perifrac.schema import Solver as SolverUnion
from perifrac.solvers.interface import Solver
from perifrac.solvers.registry import SOLVERS, solver_class


def _schema_classes() -> dict[str, type]:
    members = typing.get_args(typing.get_args(SolverUnion)[0])
    return {typing.get_args(c.model_fields["type"].annotation)[0]: c for c in members}


def test_every_schema_solver_is_registered_with_its_schema_class():
    schema = _schema_classes()
    assert set(SOLVERS) == set(schema)
    for tag, cls in SOLVERS.items():
        assert cls.tag == tag and cls.schema is schema[tag]


#: what the protocol asks of a solver class: its attributes and methods, by name
MEMBERS = sorted(
    set(Solver.__annotations__)
    | {k for k, v in vars(Solver).items() if callable(v) or isinstance(v, classmethod)}
    - set(vars(typing.Protocol))
    - {"__init__", "__subclasshook__"}
)


@pytest.mark.parametrize("tag", sorted(SOLVERS))
def test_every_solver_keeps_the_protocol(tag):
    cls = SOLVERS[tag]
    missing = [m for m in MEMBERS if not hasattr(cls, m)]
    assert not missing, (tag, missing)


def test_a_case_picks_its_solver_class():
    spec = _schema_classes()["adr"](type="adr")
    assert solver_class(spec) is SOLVERS["adr"]
