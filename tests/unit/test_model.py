"""Model building: constants per dimension, sets, no-fail states, 3D and plane strain runs."""

import math

import numba
import numpy as np
import pytest

from perifrac.bonds.arrays import UNBREAKABLE
from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from tests.conftest import plate_case, two_threads


@pytest.mark.parametrize("dimension", ["plane_stress", "plane_strain", "3d"])
def test_c0_per_unit_volume(build, dimension):
    data = plate_case(dimension, geometry__thickness=0.5)
    model = build(data)
    delta = 0.006  # m = 3 at dx = 2 mm
    e = 22e9  # paper section 4
    closed = {
        "plane_stress": 315 / (8 * math.pi),
        "plane_strain": 42 / math.pi,
        "3d": 72 / math.pi,
    }[dimension]  # quartic, docs/theory.md section 1
    if dimension == "3d":
        assert model.material.c0 == pytest.approx(closed * e / delta**4)
        assert model.volume == pytest.approx(0.002**3)
    else:  # 2D constants are per unit thickness
        assert model.material.c0 == pytest.approx(closed * e / delta**3 / 0.5)
        assert model.volume == pytest.approx(0.002**2 * 0.5)


def test_no_fail_set_marks_bonds(build):
    data = plate_case()
    data["sets"] = {"edge": {"boundary": "left", "layers": 2}}
    data["material"]["no_fail"] = ["edge"]
    model = build(data)
    rows = model.bonds.rows()
    edge = model.sets["edge"]
    touching = edge[rows] | edge[model.bonds.indices]
    assert np.all(model.bonds.state0[touching] == UNBREAKABLE)
    assert np.all(model.bonds.state0[~touching] != UNBREAKABLE)


def test_paper_s0_refused_in_3d(build):
    data = plate_case("3d")
    data["material"]["critical_stretch"] = {"source": "paper"}
    with pytest.raises(CaseError, match="critical_stretch.source"):
        build(data)


def test_3d_side_refused_in_2d(build):
    data = plate_case()
    data["geometry"]["fictitious_layers"] = ["back"]
    with pytest.raises(CaseError, match="fictitious_layers"):
        build(data)


@pytest.mark.parametrize("dimension", ["plane_strain", "3d"])
def test_tension_runs_and_stretches(dimension):
    data = plate_case(dimension)
    data["sets"] = {"left_end": {"boundary": "left"}}
    right = [0.04, 0.0] + ([0.0] if dimension == "3d" else [])
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left_end", "ux": 0.0},
        {"type": "traction", "boundary": "right", "traction": [1.0e6] + right[1:]},
    ]
    # C near critical for the 40 mm plate's first axial mode: 2 rho omega, omega = pi c / (2 L)
    # with c = sqrt(E / rho) = 3028 m/s, so 2 2400 (pi 3028 / 0.08) = 5.7e8 kg/(m^3 s)
    data["solver"] = {"type": "damped", "beta": 1e-3, "check_interval": 100, "damping": 5.7e8}
    result = run_case(from_mapping(data))
    assert result.summary["status"] == "completed"
    u = result.state.u
    assert u[:, 0].max() > 0.0
    # 1 MPa on E = 22 GPa over 40 mm: a stretch of order 1.8e-6 m at the free end
    assert 0.5 < u[:, 0].max() / (1e6 / 22e9 * 0.04) < 2.0


@two_threads
def test_thread_count_does_not_change_results():
    data = plate_case(solver={"type": "explicit", "steps": 50})
    data["initial_conditions"] = [{"set": "left_half", "velocity": [1.0, 0.5]}]
    data["sets"] = {"left_half": {"box": {"lower": [0.0, 0.0], "upper": [0.02, 0.02]}}}
    data["material"]["critical_stretch"] = {"source": "value", "value": 1e-4}
    top = numba.get_num_threads()
    runs = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        try:
            runs.append(run_case(from_mapping(data)))
        finally:
            numba.set_num_threads(top)
    one, two = runs
    assert np.array_equal(two.state.u, one.state.u)
    assert np.array_equal(two.state.bond_state, one.state.bond_state)


def test_lattice_calibration_scales_c0_and_keeps_g0(build):
    from perifrac.material.calibration import lattice_calibration
    from perifrac.material.kernels import get_kernel

    energy = {"source": "energy"}
    plain = build(plate_case(material__critical_stretch=energy))
    cal = build(plate_case(material__critical_stretch=energy, material__calibration="lattice"))
    factor = lattice_calibration(get_kernel("quartic"), "plane_stress", 3, "paper-current")
    assert cal.material.c0 == pytest.approx(plain.material.c0 * factor, rel=1e-14)
    # G0 is proportional to c0 s0^2 (docs/theory.md section 1): the fracture energy stays 110 J/m^2
    c, p = cal.material, plain.material
    assert c.c0 * c.critical_stretch**2 == pytest.approx(p.c0 * p.critical_stretch**2, rel=1e-12)
    # the strength s0 = ft / E does not depend on c0
    strength = {"source": "strength"}
    a = build(plate_case(material__critical_stretch=strength))
    b = build(plate_case(material__critical_stretch=strength, material__calibration="lattice"))
    assert a.material.critical_stretch == b.material.critical_stretch


def test_unknown_calibration_is_refused(build):
    with pytest.raises(CaseError, match="material.calibration"):
        build(plate_case(material__calibration="magic"))
