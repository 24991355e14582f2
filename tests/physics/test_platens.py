"""Platens (impactors of prescribed velocity) and crack-face contact under the static solver
(issue 32, item 5): a bar compressed by a flat punch carries E A strain, the platen's force
is the support's reaction, each particle in contact sits at the depth where K p^2 balances
its bonds, a round platen's Newton step (its tangent's geometric part) converges as the
punch's, and a closed crack's faces, kept apart by the short-range force, carry the
compression of the uncracked plate."""

import math

import numpy as np

from perifrac.case import from_mapping
from perifrac.contact import default_stiffness
from perifrac.run import run_case
from tests.conftest import PAPER_MATERIAL, plate_case

#: a 20 x 40 mm bar at dx = 2 mm (cell centres: the top row at y = 39 mm), plane stress
WIDTH, HEIGHT, TOP = 0.02, 0.04, 0.039
#: the platen's travel at lambda = 1 (m): 1 s of pseudo-time per unit load factor
#: (QuasiStaticSolver.pseudo_period) at 40 um/s; the bar takes about 12 um of it (strain
#: 3e-4), the contact's penetration the rest (measured)
SPEED = 4.0e-5


def _bar(platen: dict, increments: int = 1) -> dict:
    """The bar on a frictionless support (its bottom row held in y only; the pins hold x),
    pressed from above by ``platen`` under the static solver."""
    data = plate_case(solver={"type": "static", "increments": increments})
    data["geometry"]["size"] = [WIDTH, HEIGHT]
    data["sets"] = {"base": {"boundary": "bottom"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "base", "uy": 0.0, "scale": "none"}
    ]
    data["impactors"] = [{"name": "platen", "velocity": [0.0, -SPEED], **platen}]
    return data


PUNCH = {"shape": "punch", "center": [0.01, TOP], "normal": [0.0, -1.0], "radius": 0.02}


def test_a_punch_compresses_a_bar_by_e_a_strain_in_equilibrium():
    result = run_case(from_mapping(_bar(PUNCH, increments=2)), None)
    m, state, h = result.model, result.state, result.history
    x, u = m.lattice.points, state.u
    beta = m.settings.solver.beta
    # the platen where the load factor puts it: X0 + v lambda T, T = 1 s
    assert np.array_equal(h["impactor:platen:y"], TOP - SPEED * h["load_factor"])
    force = h["impactor:platen:fy"][-1]
    assert force > 0.0  # pushed back up by the bar
    # equilibrium: the platen's force is the support's reaction; their difference is the
    # sum of the free degrees of freedom's residual, at most sqrt(n d) beta ||b|| <= sqrt(n
    # d) beta F (Eq. 19; measured 3e-8 F at a residual of 3.6e-8)
    bound = math.sqrt(m.n * m.dim) * beta * force
    assert np.all(np.abs(h["impactor:platen:fy"] - h["reaction_base_y"]) <= bound)
    # the drive is the platen alone: drive_force is its force, and the load its travel (m)
    assert np.array_equal(h["drive_force"], h["impactor:platen:fy"])
    assert np.allclose(h["load"], SPEED * h["load_factor"], rtol=1e-15, atol=0.0)
    peak = result.summary["peak_force"]
    assert peak["value"] == force and peak["load_unit"] == "m"
    # each particle of the top row at the depth p where K p^2 is the force density of its
    # bonds, to the Eq. (19) residual (a particle's share of beta ||b||; measured 3.5e-8 of
    # K p^2, beta = 5e-7)
    top = np.isclose(x[:, 1], TOP)
    depth = x[top, 1] + u[top, 1] - h["impactor:platen:y"][-1]
    k = default_stiffness(m)
    pushed = k * depth**2
    b_norm = math.sqrt(float(np.sum(pushed**2)))
    assert np.all(depth > 0.0)
    # the platen pushes down by K p^2, the bonds (L u) back up
    assert np.all(np.abs(state.force[top, 1] - pushed) <= beta * b_norm)
    # the closed form: a uniform uniaxial stress, F = E A strain, the strain read between
    # the rows at 11 and 29 mm (a horizon and more from either end, where the PD surface
    # effect softens the bar); measured F / (E A strain) = 0.9958 (the free sides' surface
    # effect); within 1 %
    row = {round(y * 1e3): u[np.isclose(x[:, 1], y), 1].mean() for y in np.unique(x[:, 1])}
    strain = (row[11] - row[29]) / 0.018  # shortening over the 18 mm between them
    area = WIDTH * m.settings.geometry.thickness  # m^2: plane stress, the default 1 m
    closed = PAPER_MATERIAL["youngs_modulus"] * area * strain
    assert abs(force / closed - 1.0) < 0.01


def test_a_round_platens_newton_step_converges_as_a_punchs():
    # a circle of 10 mm radius over the bar's top edge: its tangent has the geometric part
    # (perifrac.kernels.contact.indenter_tangent); with it Newton converges quadratically.
    # Measured: 4 linear solves in all (the first load has no contact yet; the punch takes
    # 3 per load), against 19 with the bonds' matrix alone (the contact tangent zeroed)
    radius = 0.01
    # 100 um down: the nearest particles, 1 mm either side of its axis, are 50 um from its
    # rim at the start (R - sqrt(R^2 - 1 mm^2))
    circle = {"shape": "circle", "center": [0.01, TOP + radius], "radius": radius}
    circle["velocity"] = [0.0, -1.0e-4]
    result = run_case(from_mapping(_bar(circle, increments=2)), None)
    h = result.history
    assert h["residual"][-1] <= result.model.settings.solver.beta
    assert h["impactor:platen:fy"][-1] > 0.0
    m = result.model
    bound = math.sqrt(m.n * m.dim) * m.settings.solver.beta * h["impactor:platen:fy"][-1]
    assert abs(h["impactor:platen:fy"][-1] - h["reaction_base_y"][-1]) <= bound
    assert result.state.step <= 8  # linear solves over both loads: twice the measured 4
    assert np.all(np.abs(h["impactor:platen:fx"]) <= bound)  # symmetric about the bar's axis


def _compressed(contact: bool | None, crack: bool = True) -> dict:
    """The 40 x 20 mm plate with a crack from its bottom edge to mid-height at x = 20 mm (no
    bond across it), its left side held in x, its right side moved 20 um left (strain 5e-4);
    ``contact`` the short-range force (None: the key left out), its reach the particles'
    spacing (spacing_factor 1: any closing of a pair across the crack is resisted; the
    default 0.9 lets a pair close by a tenth of its spacing first)."""
    data = plate_case(solver={"type": "static", "increments": 2})
    if crack:
        data["geometry"]["cracks"] = [{"points": [[0.02, 0.0], [0.02, 0.01]]}]
    data["sets"] = {"left": {"boundary": "left"}, "right": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left", "ux": 0.0, "scale": "none"},
        {"type": "displacement", "set": "right", "ux": -2.0e-5},
    ]
    if contact is not None:
        data["contact"] = {"short_range": contact, "spacing_factor": 1.0}
    return data


def test_closed_crack_faces_carry_the_uncracked_plates_compression():
    closure, force, solves = {}, {}, {}
    for label, data in (
        ("off", _compressed(False)),
        ("on", _compressed(True)),
        ("uncracked", _compressed(None, crack=False)),
    ):
        result = run_case(from_mapping(data), None)
        m, u, h = result.model, result.state.u, result.history
        x = m.lattice.points
        beta = m.settings.solver.beta
        assert h["residual"][-1] <= beta
        # the drive's force is the held side's reaction (Eq. 19, as the punch's bound)
        bound = math.sqrt(m.n * m.dim) * beta * h["drive_force"][-1]
        assert abs(h["drive_force"][-1] - h["reaction_left_x"][-1]) <= bound
        # the faces' particles, 1 mm either side of the crack, below it
        left = np.isclose(x[:, 0], 0.019) & (x[:, 1] < 0.01)
        right = np.isclose(x[:, 0], 0.021) & (x[:, 1] < 0.01)
        closure[label] = float(np.max(u[left, 0] - u[right, 0]))
        force[label] = h["drive_force"][-1]
        solves[label] = result.state.step
    # measured: the faces close 21.5 um without the contact force (the bottom halves ride
    # with their sides), 0.45 um with it (its penalty), against 1.0 um of elastic shortening
    # over the 2 mm of the uncracked plate
    assert closure["on"] < 0.05 * closure["off"]
    assert closure["on"] < closure["uncracked"]
    # measured: 133.1 kN without (the ligament alone), 222.6 kN with, 223.0 kN uncracked
    assert force["off"] < 0.7 * force["uncracked"]
    assert abs(force["on"] / force["uncracked"] - 1.0) < 0.01
    # Newton with the contact's tangent: as many solves as the uncracked plate (measured 6)
    assert solves["on"] <= solves["uncracked"] + 2
