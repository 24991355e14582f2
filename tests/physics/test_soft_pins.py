"""A body held by its platens alone under the static solver (issue 32, item 5: "a Brazilian
disc or a compression test runs without unbreakable caps"): the rigid-body pins are soft,
springs in Newton's matrix only, so a converged load is the body's equilibrium on its
platens: the two platens' forces balance, no pin carries anything, and a body that nothing
holds fails with a message that says so instead of hanging on its pins."""

import math

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.run import run_case
from perifrac.solvers.static import SOFT_PIN, UNHELD
from tests.conftest import plate_case

#: a 20 x 20 mm block at dx = 2 mm: the rows of particles at y = 1 and 19 mm
SIZE, BOTTOM, TOP = 0.02, 0.001, 0.019
#: the top platen's travel per unit load factor (1 s of pseudo-time), m/s: 10 um, a strain
#: of 5e-4 over the block
SPEED = 1.0e-5


def _block(platens: list[dict], increments: int = 2, **solver) -> dict:
    data = plate_case(solver={"type": "static", "increments": increments, **solver})
    data["geometry"]["size"] = [SIZE, SIZE]
    data["impactors"] = platens
    data["output"]["plots"] = True
    return data


def _punch(name: str, y: float, normal: float, speed: float) -> dict:
    # wider than the block (half-width 15 mm): a uniform compression, no punch edge on it
    return {"name": name, "shape": "punch", "center": [0.01, y], "normal": [0.0, normal],
            "radius": 0.015, "velocity": [0.0, -speed]}  # fmt: skip


def test_a_block_between_two_platens_is_held_by_them_alone(tmp_path):
    data = _block([_punch("top", TOP, -1.0, SPEED), _punch("bottom", BOTTOM, 1.0, 0.0)])
    result = run_case(from_mapping(data), tmp_path / "run")
    m, h, info = result.model, result.history, result.summary["solver_info"]
    beta = m.settings.solver.beta
    assert result.summary["status"] == "completed"
    assert h["residual"][-1] <= beta
    # no displacement condition: 3 rigid motions, held by soft pins, none by hard ones
    assert info["soft_pins"] == 3 and info["pinned_dofs"] == 0 and info["pin_reaction"] == 0.0
    top, bottom = h["impactor:top:fy"][-1], h["impactor:bottom:fy"][-1]
    assert top > 0.0  # pushed back up by the block
    # the platens balance each other to the Eq. (19) residual over the free degrees of
    # freedom, at most sqrt(n d) beta ||b||, ||b|| <= the platens' force (measured 1e-12)
    bound = math.sqrt(m.n * m.dim) * beta * top
    assert abs(top + bottom) <= bound
    # the block moves down with the top platen: its bottom row sits on the bottom platen (the
    # contact's penetration, a small part of the top's travel), the top row sits 10 um lower
    x, u = m.lattice.points, result.state.u
    low, high = np.isclose(x[:, 1], BOTTOM), np.isclose(x[:, 1], TOP)
    assert np.all(u[low, 1] < 0.0) and np.all(u[high, 1] < u[low, 1])
    # the curve of a platen-driven run: the platen's force against its travel
    assert "load_curve" not in result.summary
    assert (tmp_path / "run" / "load_curve.png").stat().st_size > 1000
    assert result.summary["peak_force"]["value"] == top


def test_soft_pins_leave_no_sideways_or_turning_motion():
    # both platens move, in opposite directions: the block's rigid motion along x and its
    # rotation are held by nothing but the soft pins' springs, which the residual never
    # sees; a symmetric load leaves them at round-off (the springs' SOFT_PIN, 1e-6 of the
    # diagonal, turn round-off forces of 1e-16 into 1e-10 of the deformation)
    data = _block([_punch("top", TOP, -1.0, SPEED), _punch("bottom", BOTTOM, 1.0, -SPEED)])
    result = run_case(from_mapping(data), None)
    u = result.state.u
    assert SOFT_PIN == 1e-6
    assert np.abs(u[:, 0].mean()) <= 1e-9 * np.abs(u[:, 1]).max()
    # squeezed from both sides: the mean vertical motion is zero to the same round-off
    assert np.abs(u[:, 1].mean()) <= 1e-9 * np.abs(u[:, 1]).max()


def test_a_body_no_platen_holds_fails_with_a_message_that_says_so(tmp_path):
    # one platen pushing down, nothing underneath: no equilibrium; hard pins would carry the
    # whole push at three particles
    data = _block([_punch("top", TOP, -1.0, SPEED)], max_iterations=8)
    result = run_case(from_mapping(data), tmp_path / "run")
    assert result.summary["status"] != "completed"
    text = str(result.summary)
    assert "nothing holds" in text and "platens do not hold it" in text
    assert UNHELD == 1e-3


#: near-critical local damping for the 10 mm block: 2 rho omega with omega = (pi / L)
#: sqrt(E / rho) = 9.5e5 rad/s at L = 10 mm, E = 22 GPa, rho = 2400 kg/m^3 gives 4.6e9
#: kg/(m^3 s); the paper's 1e6 (concrete panels of 250 mm) relaxes this block in 320k steps
SMALL_BLOCK_DAMPING = 2.0e9


@pytest.mark.parametrize("solver", ["damped", "adr"])
def test_relaxation_holds_platens_where_its_load_factor_puts_them(solver):
    # platens under the relaxation solvers (issue 32, item 5: "platens under the
    # quasi-static solvers"): a 10 x 10 mm block between two, relaxed to Eq. (19), carries
    # the static solver's force to the residuals of both (measured: 1946.827 N static,
    # 1946.828 damped, 1946.827 adr)
    forces = {}
    for kind in ("static", solver):
        data = _block([_punch("top", 0.009, -1.0, SPEED), _punch("bottom", BOTTOM, 1.0, 0.0)])
        data["geometry"]["size"] = [0.01, 0.01]
        data["output"]["plots"] = False
        if kind != "static":
            extra = {"damping": SMALL_BLOCK_DAMPING} if kind == "damped" else {}
            data["solver"] = {"type": kind, "increments": 2, **extra}
        result = run_case(from_mapping(data), None)
        h, m = result.history, result.model
        assert result.summary["status"] == "completed"
        beta = m.settings.solver.beta
        assert h["residual"][-1] <= beta
        # the platens stand where the load factor puts them, X0 + v lambda T (T = 1 s)
        assert np.array_equal(h["impactor:top:y"], 0.009 - SPEED * np.asarray(h["load_factor"]))
        top, bottom = h["impactor:top:fy"][-1], h["impactor:bottom:fy"][-1]
        bound = math.sqrt(m.n * m.dim) * beta * top
        assert abs(top + bottom) <= bound  # they balance each other, to Eq. (19)
        forces[kind] = top
    bound = math.sqrt(25 * 2) * 5.0e-7 * forces["static"]  # 25 particles, beta = 5e-7
    assert abs(forces[solver] - forces["static"]) <= 2.0 * bound


def test_adr_refuses_the_short_range_force_and_relaxation_post_failure(tmp_path, capsys):
    import yaml

    from perifrac.cli import main

    cases = {
        "contact.short_range: got True": {"solver": {"type": "adr", "increments": 2},
                                          "contact": {"short_range": True}},
        "solver.post_failure": {"solver": {
            "type": "damped", "post_failure": {"duration": 1.0e-6},
            "load_control": {"coarse": 0.5, "fine": 0.1, "max": 1.0}}},
    }  # fmt: skip
    for k, (key, change) in enumerate(cases.items()):
        data = _block([_punch("top", TOP, -1.0, SPEED), _punch("bottom", BOTTOM, 1.0, 0.0)])
        data.update(change)
        path = tmp_path / f"c{k}.yaml"
        path.write_text(yaml.safe_dump(data))
        rc = main(["run", str(path), "--out", str(tmp_path / f"o{k}"), "--quiet"])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and key in err[0], err
        assert not (tmp_path / f"o{k}").exists()


def test_a_load_a_platen_holds_is_not_refused_as_one_the_pins_would_carry():
    # a block pressed down by a force on its top row onto a platen that stands still: the
    # load has a net force no displacement condition takes (without platens it is refused
    # before the run: static.check_supports), and the platen holds it
    data = _block([_punch("bottom", BOTTOM, 1.0, 0.0)])
    data["sets"] = {"cap": {"boundary": "top"}}
    data["boundary_conditions"] = [{"type": "force", "set": "cap", "total": [0.0, -1000.0]}]
    data["output"]["plots"] = False
    result = run_case(from_mapping(data), None)
    h, m = result.history, result.model
    assert result.summary["status"] == "completed"
    beta = m.settings.solver.beta
    # the platen carries the 1 kN at lambda = 1, to the Eq. (19) residual
    assert h["impactor:bottom:fy"][-1] == pytest.approx(
        -1000.0, abs=math.sqrt(m.n * 2) * beta * 1e3
    )
