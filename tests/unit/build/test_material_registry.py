"""The case file's ``material`` as a tagged union keyed by ``model``, open to a material
registered at run time (``scaled_material.py``, its own file and one registry line), and
the factories that answer what depends on the material."""

from __future__ import annotations

import numpy as np
import pytest

from perifrac.build import build_model
from perifrac.build.registry import FACTORIES, calibrated_factor, material_factory
from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.output.checkpoint import case_hash
from perifrac.schema import (
    MATERIAL_SCHEMAS,
    BondMaterial,
    Case,
    LpsMaterial,
    register_material_schema,
)
from tests.conftest import plate_case
from tests.unit.build.scaled_material import NAME, ScaledFactory, ScaledMaterial

LPS = dict(material__model="lps", material__poissons_ratio=0.25)  # any nu in range


def _error(data: dict) -> CaseError:
    with pytest.raises(CaseError) as err:
        from_mapping(data)
    assert "\n" not in str(err.value)
    return err.value


def test_the_model_picks_the_schema_class_and_bond_is_the_default():
    assert type(from_mapping(plate_case()).material) is BondMaterial
    assert type(from_mapping(plate_case(**LPS)).material) is LpsMaterial
    assert type(from_mapping(plate_case(material__model=NAME)).material) is ScaledMaterial
    assert {"bond", "lps", NAME} <= set(MATERIAL_SCHEMAS) and NAME in FACTORIES


def test_dumps_and_hashes_keep_every_key_of_the_material():
    case = from_mapping(plate_case(material__model=NAME, material__scale=2.0))
    dumped = case.model_dump()["material"]
    assert dumped["model"] == NAME and dumped["scale"] == 2.0
    assert Case(**case.model_dump()) == case
    assert Case.model_validate_json(case.model_dump_json()) == case
    other = from_mapping(plate_case(material__model=NAME, material__scale=3.0))
    assert case_hash(other) != case_hash(case)
    lps = from_mapping(plate_case(**LPS))
    assert lps.model_dump()["material"]["poissons_ratio"] == 0.25
    assert "kernel" not in lps.model_dump()["material"]  # not an LPS key


def test_an_unknown_model_names_the_registered_ones():
    err = _error(plate_case(material__model="softening"))
    assert err.key == "material.model" and err.value == "softening"
    assert all(name in err.allowed for name in ("bond", "lps", NAME))


def test_another_materials_key_is_dropped_at_its_default_and_refused_otherwise():
    # plate_case writes the bond-based kernel: quartic, the default, as the examples do
    assert from_mapping(plate_case(material__model=NAME, material__kernel="quartic"))
    err = _error(plate_case(material__model=NAME, material__kernel="constant"))
    assert (err.key, err.value) == ("material.kernel", "constant")
    assert err.allowed == "is for material.model: bond"
    err = _error(plate_case(material__scale=2.0))
    assert (err.key, err.allowed) == ("material.scale", "is for material.model: scaled")
    err = _error(plate_case(**LPS, material__breaking="lammps"))
    assert err.key == "material.breaking" and "lps takes perifrac only" in err.allowed


def test_errors_keep_their_nested_location():
    err = _error(plate_case(material__model="lps"))
    assert (err.key, err.allowed) == ("material.poissons_ratio", "is required")
    err = _error(plate_case(material__model=NAME, material__scale=-1.0))
    assert err.key == "material.scale"
    err = _error(plate_case(material__model=NAME, material__scael=2.0))
    assert err.key == "material.scael" and "did you mean 'scale'" in err.allowed


def test_a_registered_material_builds_a_model():
    one = build_model(from_mapping(plate_case(material__model=NAME)))
    two = build_model(from_mapping(plate_case(material__model=NAME, material__scale=2.0)))
    assert two.material.c0 == 2.0 * one.material.c0
    np.testing.assert_array_equal(two.bonds.cv, 2.0 * one.bonds.cv)


def test_a_registered_material_takes_no_blocks_or_toughness_table():
    data = plate_case(material__model=NAME)
    data["sets"] = {"right": {"box": {"lower": [0.02, 0.0], "upper": [0.04, 0.02]}}}
    data["blocks"] = [{"name": "b", "set": "right"}]
    with pytest.raises(CaseError, match=r"^blocks: .*material.model: bond"):
        build_model(from_mapping(data))
    source = {"source": "calibrated"}
    case = from_mapping(plate_case(material__model=NAME, material__critical_stretch=source))
    with pytest.raises(CaseError, match="material.model scaled has no toughness table"):
        calibrated_factor(case)


def test_the_factories_answer_what_depends_on_the_material():
    bond, lps = from_mapping(plate_case()).material, from_mapping(plate_case(**LPS)).material
    scaled = from_mapping(plate_case(material__model=NAME, material__scale=2.0)).material
    assert material_factory(bond).describe(bond) == "quartic kernel"
    assert material_factory(lps).describe(lps) == "lps, nu = 0.25"
    assert material_factory(scaled).describe(scaled) == "constant kernel, c0 x 2"
    # the assembled LPS tangent couples particles 2 delta apart (perifrac.build.materials.lps)
    assert [material_factory(m).tangent_reach for m in (bond, lps, scaled)] == [1.0, 2.0, 1.0]
    assert calibrated_factor(from_mapping(plate_case())) is None  # source none


def test_a_name_keeps_its_schema_class():
    register_material_schema(NAME, ScaledMaterial)  # the same class again: nothing happens
    with pytest.raises(ValueError, match="is ScaledMaterial already"):
        register_material_schema(NAME, type("Other", (ScaledMaterial,), {}))
    with pytest.raises(ValueError, match="must be Literal"):
        register_material_schema("other", ScaledMaterial)
    assert isinstance(FACTORIES[NAME], ScaledFactory)
