"""The material registry: ``material.model`` -> its factory
(:class:`~perifrac.build.materials.base.MaterialFactory`).

A material registers its schema class (the input layer's
:data:`perifrac.schema.MATERIAL_SCHEMAS`) and its factory with one call,
:func:`register_material`; the built-in ones are registered below. The build layer, the
resource guards, the run summary and ``perifrac info`` ask the factory of a case's material
(:func:`material_factory`) what depends on the material, instead of branching on its name.
"""

from __future__ import annotations

from perifrac.build.materials.base import MaterialFactory
from perifrac.build.materials.bond import BondFactory
from perifrac.build.materials.lps import LpsFactory
from perifrac.schema import Case, MaterialSpec, register_material_schema

#: ``material.model`` -> its factory
FACTORIES: dict[str, MaterialFactory] = {}


def register_material(name: str, schema: type[MaterialSpec], factory: MaterialFactory) -> None:
    """Register the material ``name``: ``schema`` the keys of ``material.model: name``
    (:func:`perifrac.schema.register_material_schema`) and ``factory`` what builds it.
    Raises ``ValueError`` where ``name`` has another schema class already, or where the
    factory's :attr:`~perifrac.build.materials.base.MaterialFactory.schema` is not
    ``schema``."""
    if factory.schema is not schema:
        raise ValueError(f"the factory of {name!r} is for {factory.schema.__name__}")
    register_material_schema(name, schema)
    FACTORIES[name] = factory


def material_factory(spec: MaterialSpec) -> MaterialFactory:
    """The factory of a case's ``material`` mapping ``spec``."""
    try:
        return FACTORIES[spec.model]
    except KeyError:
        raise ValueError(
            f"material.model {spec.model!r} has a schema but no factory: register both with "
            "perifrac.build.registry.register_material"
        ) from None


def calibrated_factor(case: Case) -> float | None:
    """The factor that ``critical_stretch.source: calibrated`` divides the paper's s0 by (its
    material's toughness table), None for any other source; raises
    :class:`~perifrac.errors.CaseError` where the table has none for the case's settings."""
    if case.material.critical_stretch.source != "calibrated":
        return None
    return material_factory(case.material).toughness_factor(case)


register_material("bond", BondFactory.schema, BondFactory())
register_material("lps", LpsFactory.schema, LpsFactory())
