"""A Model built in Python from its parts, without a case file's object: the way a user
script builds one, stepped by a solver to the same bits as the same body from a case."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from perifrac.bonds.search import find_bonds
from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.conditions import Conditions
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.geometry.lattice import build_lattice
from perifrac.geometry.regions import select_boundary
from perifrac.material.bond_based import BondBased
from perifrac.material.constants import micromodulus_constant
from perifrac.material.kernels import get_kernel
from perifrac.model import Bonds, Model, Settings
from perifrac.run.recorder import Recorder
from perifrac.schema import ExplicitSolver, StaticSolver
from perifrac.solvers.registry import solver_class
from tests.conftest import PAPER_MATERIAL, plate_case

DX = 0.002  # the plate of tests.conftest.plate_case
HORIZON = 3 * DX  # m = 3, as there
SIZE = (0.04, 0.02)  # m, as there
STEPS = 10  # as there
VELOCITY = 1.0  # m/s upward, any value that deforms the clamped plate


def plate_from_parts() -> Model:
    """The plate of :func:`plate_case`, clamped at its left side and moving up at VELOCITY,
    built from a lattice, its bonds, the bond-based material and the conditions."""
    lattice = build_lattice(np.zeros(2), np.asarray(SIZE), DX)
    volume = DX**2  # thickness 1 m
    kernel = get_kernel("quartic")
    e = PAPER_MATERIAL["youngs_modulus"]
    material = BondBased(
        kernel=kernel,
        dimension="plane_stress",
        youngs_modulus=e,
        c0=micromodulus_constant(kernel, "plane_stress", e, HORIZON),
        damage=CriticalStretch(math.inf),  # bonds never break
        horizon=HORIZON,
        dx=DX,
        volume=volume,
        partial_volume="paper-current",
    )
    found = find_bonds(lattice.points, HORIZON, ())
    xi = lattice.points[found.indices] - lattice.points[found.rows()]
    cv, vfac = material.bond_constants(found.lengths, xi)
    state0 = np.ones(found.n_entries, dtype=np.uint8)  # all intact
    n, d = lattice.n, lattice.dim
    left = select_boundary(lattice, "left", 1)
    fixed = np.zeros((n, d), np.uint8)
    fixed[left] = 1
    velocity = np.zeros((n, d))
    velocity[:, 1] = VELOCITY
    z = np.zeros((n, d))
    conditions = Conditions(
        fixed, z.copy(), z.copy(), z.copy(), z.copy(), velocity, {"left": fixed.astype(bool)}
    )
    return Model(
        lattice=lattice,
        volume=volume,
        horizon=HORIZON,
        density=PAPER_MATERIAL["density"],
        bonds=Bonds(found.indptr, found.indices, found.lengths, cv, vfac, state0),
        material=material,
        conditions=conditions,
        settings=Settings(solver=ExplicitSolver(type="explicit", steps=STEPS)),
    )


def plate_from_case() -> Model:
    data = plate_case()
    data["sets"] = {"left": {"boundary": "left", "layers": 1}}
    data["boundary_conditions"] = [{"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0}]
    data["initial_conditions"] = [{"set": "all", "velocity": [0.0, VELOCITY]}]
    return build_model(from_mapping(data))


def _solve(model: Model):
    dt = model.stable_dt() * 0.8  # any step below the stable one; the same for both
    solver = solver_class(model.settings.solver)
    state = solver.init(model, dt)
    solver(model).solve(state, Recorder(model, None, True))
    return state


def test_a_model_from_parts_solves_as_the_same_model_from_a_case():
    ours, theirs = plate_from_parts(), plate_from_case()
    assert ours.stable_dt() == theirs.stable_dt()
    a, b = _solve(ours), _solve(theirs)
    assert a.step == b.step == STEPS
    assert np.abs(a.u).max() > 0.0  # it moved
    assert np.array_equal(a.u, b.u)
    assert np.array_equal(a.u_prev, b.u_prev)
    assert np.array_equal(a.force, b.force)


def test_figures_outline_a_model_from_parts_by_its_lattice():
    from perifrac.output.overlay import model_scene

    parts, case = plate_from_parts(), plate_from_case()
    bare, drawn = model_scene(parts), model_scene(case)
    # no case geometry: the lattice's box, no holes or pre-cracks
    assert np.array_equal(bare.lower, parts.lattice.lower)
    assert np.array_equal(bare.upper, parts.lattice.upper)
    assert bare.holes == [] and bare.cracks == []
    # from a case: the case's own outline, at the same dx and m
    assert (drawn.dx, drawn.m) == (bare.dx, bare.m)


def test_the_static_solver_takes_a_model_from_parts():
    """A model from parts has no case geometry (``settings.geometry`` None); the static
    solver's support check used to read its perturbation and raise AttributeError (issue
    28): held in x alone on its left side (the pins then take the free rigid motions, and
    the check runs) and pulled in x at its right side, it solves as from a case."""
    ours, theirs = plate_from_parts(), plate_from_case()
    for model in (ours, theirs):
        model.conditions.fixed[:, 1] = 0  # uy free: a rigid motion for the pins
        right = select_boundary(model.lattice, "right", 1)
        model.conditions.b_load[right, 0] = 1.0e9  # N/m^3, along x: the clamp holds it
        model.conditions.velocity[:] = 0.0
        model.settings = dataclasses.replace(
            model.settings, solver=StaticSolver(type="static", increments=1)
        )
        cls = solver_class(model.settings.solver)
        cls.check(model, model.stable_dt())  # as the run driver does before solving
    a, b = _solve(ours), _solve(theirs)
    assert a.extra["residual"] <= StaticSolver(type="static").beta  # paper Eq. (19)
    assert np.abs(a.u[:, 0]).max() > 0.0  # it moved
    assert np.array_equal(a.u, b.u)
