"""Byte codes of the bond constants: exact tables, the fallback, and the same force with or
without them (perifrac.bonds.codes)."""

import dataclasses

import numpy as np
import pytest

from perifrac.bonds.codes import MAX_CODES, bond_codes
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case


def test_tables_give_back_every_entry_bit_for_bit():
    rng = np.random.default_rng(3)
    pairs = rng.standard_normal((40, 2))
    pick = rng.integers(0, 40, 5000)
    length, cv = pairs[pick, 0].copy(), pairs[pick, 1].copy()
    cv[::7] = -0.0  # a signed zero is its own pair, as its bits are
    codes, lt, ct = bond_codes(length, cv)
    assert codes.dtype == np.uint8
    assert np.array_equal(lt[codes].view(np.uint64), length.view(np.uint64))
    assert np.array_equal(ct[codes].view(np.uint64), cv.view(np.uint64))
    assert lt.size == np.unique(np.stack([length, cv]).view(np.uint64), axis=1).shape[1]


def test_more_pairs_than_a_byte_names_give_no_codes():
    values = np.arange(MAX_CODES + 1, dtype=float)
    assert bond_codes(values, np.ones_like(values)) is None
    exact = bond_codes(values[:MAX_CODES], np.ones(MAX_CODES))
    assert exact is not None and exact[1].size == MAX_CODES


def test_a_lattice_model_carries_codes(build):
    model = build(plate_case())
    material = model.material
    assert material.code is not None
    assert np.array_equal(material.length_table[material.code], model.bonds.lengths)
    assert np.array_equal(material.cv_table[material.code], model.bonds.cv)


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_steps_with_and_without_codes_are_bitwise_equal(build, dimension):
    data = plate_case(dimension, material__critical_stretch={"source": "value", "value": 1e-3})
    model = build(data)
    plain = dataclasses.replace(
        model,
        material=dataclasses.replace(model.material, code=None, length_table=None, cv_table=None),
    )
    states = []
    for m in (model, plain):
        st = initial_state(m, 1e-9)
        st.u[:] = 2e-6 * np.random.default_rng(1).standard_normal(st.u.shape)
        st.u_prev[:] = st.u
        broke = advance(m, st, 3, 0.0, 0.0, 0.0, 0.0)
        states.append((broke, st.u.copy(), st.bond_state.copy()))
    assert states[0][0] > 0  # bonds broke, so breaking went through the codes too
    assert states[0][0] == states[1][0]
    assert np.array_equal(states[0][1], states[1][1])
    assert np.array_equal(states[0][2], states[1][2])


def test_a_model_refuses_codes_of_other_bonds(build):
    small = build(plate_case())
    big = build(plate_case(geometry__size=[0.06, 0.02]))
    with pytest.raises(ValueError, match="bond codes cover"):
        dataclasses.replace(big, material=small.material)
