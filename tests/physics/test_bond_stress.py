"""The frames' stress is the one the bonds carry (issue 32): the bond-force stress of
:func:`perifrac.kernels.fields.bond_stress`, summed over a column of particles, equals the
force across the column's plane where the field does not change along the body within a
horizon, and a slab's sum divided by its width averages it where it does; at equilibrium
that force is the reaction of the pulled end.

Measured at dx = 1 mm before this test was cut to 2 mm (bond-based; LPS at nu = 0.25): the
bar's columns to 1e-5; the plate's slabs of one horizon 0.26 % (bond) and 0.66 % (LPS) off
at most; Hooke's law on the fitted strain, which the frames wrote before, 0.4 % and
5.5 % off on the bar and 1.2 % and 8.9 % on the plate's column."""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.run import run_case
from perifrac.solvers.forcing import evaluate_force, particle_stress

DX = 0.002


def plate(model: str, hole: bool) -> dict:
    """A 100 mm long plate, 20 mm wide (40 mm with a central hole of radius 8 mm), its left
    3 columns held in x, its right 3 pulled 10 um in x; the static solver."""
    geometry = {"size": [0.1, 0.02]}
    if hole:
        geometry = {"size": [0.1, 0.04], "holes": [{"center": [0.05, 0.02], "radius": 0.008}]}
    material = {
        "youngs_modulus": 22e9,
        "density": 2400.0,
        "critical_stretch": {"source": "value", "value": 1.0},  # no bond breaks
    }
    if model == "lps":
        material.update(model="lps", poissons_ratio=0.25)
    return {
        "name": "plate",
        "geometry": geometry,
        "discretization": {"dx": DX},
        "material": material,
        "sets": {
            "left": {"boundary": "left", "layers": 3},
            "right": {"boundary": "right", "layers": 3},
        },
        "boundary_conditions": [
            {"type": "displacement", "set": "left", "ux": 0.0},
            {"type": "displacement", "set": "right", "ux": 1e-5},
        ],
        "solver": {"type": "static"},
        "output": {"vtk": False, "plots": False},
    }


def _section_forces(model: str, hole: bool) -> tuple[np.ndarray, float]:
    """(the x-force across the plane of each interior column, from the bond stress; the
    pulled end's reaction), N."""
    result = run_case(from_mapping(plate(model, hole)), None)
    m, state = result.model, result.state
    sig = particle_stress(m, state)
    x, vol = m.lattice.points, m.particle_volumes()
    force = evaluate_force(m, state.u, state.bond_state, state.history)
    right = m.sets["right"]
    reaction = -float((force[right, 0] * vol[right]).sum())  # what holds the end in place
    centres = np.unique(np.round(x[:, 0] / DX - 0.5).astype(int))
    inner = centres[6:-6]  # clear of the 3 held columns and their horizon (3 dx)
    sums = []
    for c in inner:
        col = np.abs(x[:, 0] - (c + 0.5) * DX) < 1e-3 * DX
        sums.append(float((sig[col, 0, 0] * vol[col]).sum()) / DX)
    return np.array(sums), reaction


@pytest.mark.parametrize("model", ["bond", "lps"])
def test_every_column_of_a_bar_carries_the_reaction(model):
    sums, reaction = _section_forces(model, hole=False)
    assert reaction > 0.0
    # a uniform bar: the sum over a column is the force across its plane where the field
    # does not change along the bar within a horizon; next to the grips it does (measured
    # at 2 mm: 2.2e-4 at the column 7 dx from the end, 1.2e-6 mid-bar, bond-based)
    np.testing.assert_allclose(sums, reaction, rtol=1e-3)
    mid = sums[len(sums) // 2 - 2 : len(sums) // 2 + 2]
    np.testing.assert_allclose(mid, reaction, rtol=1e-5)


@pytest.mark.parametrize("model", ["bond", "lps"])
def test_slabs_of_a_plate_with_a_hole_carry_the_reaction(model):
    """Beside the hole the field changes within a horizon, and one column's sum swings
    about the force across its plane (measured at 2 mm, largest: 1.55 % bond-based, 3.2 %
    LPS, alternating in sign from column to column). A slab of one horizon's width (3
    columns) averages it out: the section force as docs/case-files.md states it."""
    sums, reaction = _section_forces(model, hole=True)
    slabs = np.convolve(sums, np.ones(3) / 3, mode="valid")
    # the bound, at every slab, through the hole's too (measured: 0.34 % and 0.72 %)
    assert np.max(np.abs(slabs / reaction - 1.0)) < 0.01
