"""Bond breaking: a notched bar pulled apart breaks bonds only across the notched section."""

import numpy as np

from perifrac.case import from_mapping
from perifrac.kernels.fields import damage_field
from perifrac.run import run_case
from tests.conftest import PAPER_MATERIAL

LENGTH, HEIGHT, DX = 0.1, 0.02, 0.002  # m: a bar of 50 x 10 particles


def notched_bar(no_fail=()):
    return {
        "name": "notched_bar",
        "geometry": {
            "size": [LENGTH, HEIGHT],
            # a notch from the top edge down to mid-height, at mid-length
            "cracks": [{"points": [[0.5 * LENGTH, HEIGHT], [0.5 * LENGTH, 0.5 * HEIGHT]]}],
        },
        "discretization": {"dx": DX, "horizon_factor": 3},
        "material": dict(
            PAPER_MATERIAL,
            kernel="quartic",
            critical_stretch={"source": "value", "value": 1.0e-3},
            no_fail=list(no_fail),
        ),
        "sets": {
            "left_end": {"boundary": "left", "layers": 3},
            "right_end": {"boundary": "right", "layers": 3},
        },
        "boundary_conditions": [
            {"type": "displacement", "set": "left_end", "ux": 0.0, "uy": 0.0},
            # 3e-4 m over 0.1 m: a nominal strain 3 x s0, reached over the ramp. The end moves
            # at 0.15 m/s, so the wave it sends has a strain v / sqrt(E / rho) = 5e-5 << s0
            {"type": "displacement", "set": "right_end", "ux": 3.0e-4, "uy": 0.0},
        ],
        "solver": {
            "type": "explicit",
            "duration": 2.5e-3,
            "load_factor": {"type": "ramp", "duration": 2.0e-3},
        },
        "output": {"vtk": False, "plots": False},
    }


def _broken_midpoints(result):
    m = result.model
    rows = m.bonds.rows()
    broken = result.state.bond_state == 0
    x = m.lattice.points
    return 0.5 * (x[rows[broken]] + x[m.bonds.indices[broken]])


def test_bonds_break_only_across_the_notched_section():
    result = run_case(from_mapping(notched_bar()))
    mids = _broken_midpoints(result)
    assert mids.shape[0] > 0
    horizon = 3 * DX
    # every broken bond straddles the section x = L/2 (its midpoint within a horizon of it)
    assert np.all(np.abs(mids[:, 0] - 0.5 * LENGTH) <= horizon)
    dmg = damage_field(result.model.bonds.indptr, result.state.bond_state, result.model.bonds.vfac)
    x = result.model.lattice.points
    # a broken bond's ends lie within 1.5 horizons of the section (midpoint within one)
    near = np.abs(x[:, 0] - 0.5 * LENGTH) <= 1.5 * horizon
    assert dmg[~near].max() == 0.0
    # the ligament below the notch has separated: damage reaches the bottom edge
    assert dmg[near & (x[:, 1] < DX)].max() > 0.3
    # both ends of each broken bond were judged identically: entries break in pairs
    assert np.count_nonzero(result.state.bond_state == 0) % 2 == 0


def test_no_fail_set_keeps_its_bonds():
    data = notched_bar(no_fail=["middle"])
    data["sets"]["middle"] = {"box": {"lower": [0.04, 0.0], "upper": [0.06, HEIGHT]}}
    result = run_case(from_mapping(data))
    m = result.model
    broken = result.state.bond_state == 0
    protected = m.sets["middle"]
    ends = protected[m.bonds.rows()[broken]] | protected[m.bonds.indices[broken]]
    assert not ends.any()
