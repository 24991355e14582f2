"""Rigid indenters and short-range contact (issue 18's must-shows): the work of a moving
indenter's contact force is the target's strain plus kinetic energy, a free indenter's lost
momentum is the target's gain, and the short-range force keeps a cut body's halves apart."""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from tests.conftest import plate_case

#: the plate's top particles lie at y = 19 mm (plate_case: 40 x 20 mm at dx = 2 mm, cell
#: centres); the circle of 5 mm radius starts 0.3 mm above them
TOP = 0.019
RADIUS = 0.005


def _indented(impactor: dict, steps: int = 600) -> dict:
    data = plate_case(solver={"type": "explicit", "steps": steps})
    ball = {"name": "ball", "shape": "circle", "center": [0.02, TOP + RADIUS + 3e-4]}
    data["impactors"] = [{**ball, "radius": RADIUS, **impactor}]
    data["output"] = {"vtk": False, "plots": False, "history_every": 50}
    return data


def test_a_moving_indenters_work_is_the_strain_plus_kinetic_energy():
    # 2 m/s down, prescribed: 0.3 mm to contact, then about 0.5 mm into the plate in 900
    # steps of 0.44 us; critical_stretch none: no bond breaks
    data = _indented({"velocity": [0.0, -2.0]}, steps=900)
    data["sets"] = {"base": {"boundary": "bottom"}}  # held: fixed supports do no work
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "base", "ux": 0.0, "uy": 0.0, "scale": "none"}
    ]
    result = run_case(from_mapping(data), None)
    h = {k: np.asarray(v) for k, v in result.history.items()}
    assert h["broken_bonds"][-1] == 0
    work = h["impactor:ball:work"]
    energy = h["strain_energy"] + h["kinetic_energy"]  # both zero at the start
    assert work[-1] > 0.0 and h["impactor:ball:fy"][-1] > 0.0  # pushed up by the plate
    # the rows past a quarter of the final work: within 1 % (the bound; measured
    # 0.3-0.6 %); the central difference conserves a staggered energy (u^{n-1} . K u^n),
    # which differs from the row's by O(omega dt) of the energy's growth
    late = work >= 0.25 * work[-1]
    assert late.sum() >= 3
    assert np.all(np.abs(energy[late] / work[late] - 1.0) < 0.01)
    # the prescribed motion: X = X0 + v t
    y0 = TOP + RADIUS + 3e-4
    assert np.allclose(h["impactor:ball:y"], y0 - 2.0 * h["time"], rtol=0.0, atol=1e-15)
    # its velocity, the backward difference of those positions: v within their rounding
    assert np.allclose(h["impactor:ball:vy"], -2.0, rtol=1e-9, atol=0.0)


def test_a_free_indenters_lost_momentum_is_the_targets_gain():
    mass, v0 = 0.5, -5.0  # kg, m/s: about a quarter of the free plate's 1.92 kg
    data = _indented({"velocity": [0.0, v0], "mass": mass}, steps=800)
    result = run_case(from_mapping(data), None)
    m, state = result.model, result.state
    target = m.density * m.volume * state.velocity.sum(axis=0)  # rho V (u^n - u^{n-1}) / dt
    ball = mass * state.impactors[0, 2:4]  # V^{n-1/2}: the same half step
    lost = mass * np.array([0.0, v0]) - ball
    assert abs(lost[1]) > 1e-3 * mass * abs(v0)  # it was slowed down noticeably
    assert np.all(np.abs(target - lost) <= 1e-10 * np.linalg.norm(lost))


def test_the_stiffness_default_is_the_bond_stiffness_over_two_dx(build):
    from perifrac.contact import default_stiffness

    m = build(_indented({"velocity": [0.0, -1.0]}))
    acc = np.empty(m.n)
    m.material.stability_sum(m.bonds.arrays, acc)
    assert default_stiffness(m) == acc.max() / (2.0 * m.lattice.dx)


@pytest.mark.parametrize(
    ("impactor", "key"),
    [
        ({"shape": "sphere"}, "impactors[0].shape"),
        ({"velocity": [0.0, -1.0, 0.0]}, "impactors[0].velocity"),
        ({"name": "tip"}, "impactors[0].name"),
    ],
)
def test_an_impactor_the_body_cannot_take_is_refused(build, impactor, key):
    data = _indented({"velocity": [0.0, -1.0], **impactor})
    data["probes"] = [{"name": "tip", "point": [0.02, 0.019]}]
    with pytest.raises(CaseError) as err:
        build(data)
    assert err.value.key == key


def test_quasi_static_solvers_refuse_the_contact_they_cannot_move():
    # the quasi-static solvers take prescribed impactors as platens (static: test_platens.py;
    # damped and adr: test_soft_pins.py), not free ones, which need time to move in
    for solver in ("adr", "damped", "static"):
        data = _indented({"velocity": [0.0, -1.0], "mass": 1.0})
        data["solver"] = {"type": solver}
        with pytest.raises(CaseError) as err:
            run_case(from_mapping(data), None)
        assert err.value.key == "impactors[0].mass"
    # the short-range force: static and damped take it, adr does not (its fictitious
    # density has no bound for the pairs' stiffness)
    data = plate_case(solver={"type": "adr"})
    data["contact"] = {"short_range": True}
    with pytest.raises(CaseError) as err:
        run_case(from_mapping(data), None)
    assert err.value.key == "contact.short_range"


def _halves(short_range: bool) -> dict:
    """A plate cut through along x = 20 mm (no bond across), its halves thrown at each other
    at 20 m/s each, free."""
    data = plate_case(solver={"type": "explicit", "steps": 300})
    data["geometry"]["cracks"] = [{"points": [[0.02, 0.0], [0.02, 0.02]]}]
    data["sets"] = {
        "left": {"box": {"lower": [0.0, 0.0], "upper": [0.02, 0.02]}},
        "right": {"box": {"lower": [0.02, 0.0], "upper": [0.04, 0.02]}},
    }
    data["initial_conditions"] = [
        {"set": "left", "velocity": [20.0, 0.0]},
        {"set": "right", "velocity": [-20.0, 0.0]},
    ]
    data["contact"] = {"short_range": short_range}
    data["output"] = {"vtk": False, "plots": False}
    return data


def test_short_range_contact_keeps_the_halves_apart_and_momentum():
    # without it the two columns nearest the cut (19 and 21 mm) pass through each other:
    # 300 steps at 0.44 us and 20 m/s close 2.6 mm each way
    gaps = {}
    for on in (False, True):
        result = run_case(from_mapping(_halves(on)), None)
        m, u = result.model, result.state.u
        y = m.lattice.points + u
        left = m.lattice.points[:, 0] < 0.02
        gaps[on] = float(y[~left, 0].min() - y[left, 0].max())
        momentum = (m.density * m.volume * result.state.velocity).sum(axis=0)
        scale = m.density * m.volume * m.n * 20.0
        assert np.all(np.abs(momentum) <= 1e-12 * scale)  # Newton's third law, pair by pair
    assert gaps[False] < 0.0  # interpenetrated
    assert gaps[True] > 0.0


def test_the_lammps_peri_example_runs_shrunken():
    # examples/peri_indenter.yaml, the first 60 of its 1000 steps: the sphere (100 m/s, from
    # 0.05 mm above the disc) has pressed 0.55 mm in; the force on it is up and growing
    from tests.conftest import run_example

    sets = ["solver.steps=60", "output.vtk=false", "output.plots=false"]
    result = run_example("examples/peri_indenter.yaml", sets)
    assert result.model.n == 3487  # LAMMPS's create_atoms on the deck's cylinder
    fy = np.asarray(result.history["impactor:sphere:fy"])
    assert fy[-1] > fy[-2] > 0.0
    assert result.model.conditions.fixed.sum() == 0  # the deck holds nothing


@pytest.mark.parametrize("kind", ["impactors", "contact.short_range"])
def test_a_mesh_body_refuses_contact(tmp_path, build, kind):
    # the contact forces take one particle volume (perifrac.contact): a body with a volume
    # per particle is refused on one line
    from tests.physics.test_nonuniform import irregular_triangles, mesh_case

    data = mesh_case(irregular_triangles(tmp_path / "plate.msh"))
    if kind == "impactors":
        ball = {"name": "ball", "shape": "circle", "center": [0.02, 0.03], "radius": 0.005}
        data["impactors"] = [{**ball, "velocity": [0.0, -1.0]}]
    else:
        data["contact"] = {"short_range": True}
    with pytest.raises(CaseError) as err:
        build(data)
    assert err.value.key == kind and "\n" not in str(err.value)
