"""Rigid motions on any body (issue 32, item 4): the static solver's pins hold every rigid
motion the supports leave free, on unstructured bodies by far-apart particles, and a free
rigid motion left in a converged load larger than 1e-3 of the deformation is removed and
reported.

The issue's case: a 3D plate read from a tetrahedral mesh, held only along x on both grips
(one at ux = 0, the other driven), came back turned about x by 6.3e-4 rad, the size of the
applied strain: its pins fell back to "any particle", and a pin whose particle's Poisson
contraction is not zero turned the whole body to meet it.
"""

from __future__ import annotations

from itertools import permutations

import meshio
import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.run import run_case
from perifrac.solvers.rigid import RIGID_LEFTOVER, FreeMotion, rigid_pins, scaled_modes
from tests.conftest import plate_case

#: the mesh's cube edge and the cubes along x, y, z: a 24 x 12 x 4 mm plate
H, CUBES = 0.002, (12, 6, 2)
#: the applied strain: the right grip's ux over the plate's length (the order of a brittle
#: solid's at failure, as the issue's 6.3e-4 rad was of its)
STRAIN = 1.0e-3
#: the 2D plate's end forces, N, and their strain: FORCE / (E B t), B = 20 mm, t = 1 m,
#: E = 22 GPa (paper section 4, plate_case's material)
FORCE = 200.0
POINT_STRAIN = FORCE / (22.0e9 * 0.02 * 1.0)


def _tet_plate(path, jitter: float = 0.2, seed: int = 3) -> str:
    """A plate of CUBES cubes of H, six tetrahedra each (Kuhn's split, as
    examples/bar_mesh_3d.py's ``--cells tetra``), the inner nodes moved by up to ``jitter``
    H at random (so no particle lies on a lattice line through another), as a VTU file."""
    nx, ny, nz = CUBES
    ijk = np.stack(
        np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1), indexing="ij"), -1
    ).reshape(-1, 3)
    inner = (ijk > 0) & (ijk < np.array(CUBES))
    shift = np.random.default_rng(seed).uniform(-jitter, jitter, ijk.shape) * inner
    nodes = (ijk + shift) * H

    def node(i, j, k):
        return (i * (ny + 1) + j) * (nz + 1) + k

    tets = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                for order in permutations(range(3)):  # a path 000 -> 111 along the axes
                    step = [0, 0, 0]
                    path_ = [node(i, j, k)]
                    for axis in order:
                        step[axis] = 1
                        path_.append(node(i + step[0], j + step[1], k + step[2]))
                    tets.append(path_)
    meshio.Mesh(nodes, [("tetra", np.array(tets))]).write(path)
    return str(path)


def _grips(length: float, dim: int) -> dict:
    """The sets of the particles within H of either end along x of a body ``length`` long."""
    big = [1.0] * (dim - 1)  # m: beyond the plate on every other side
    low = [-1.0] * (dim - 1)
    return {
        "left": {"box": {"lower": [-1.0, *low], "upper": [H, *big]}},
        "right": {"box": {"lower": [length - H, *low], "upper": [1.0, *big]}},
    }


def _mesh_plate(tmp_path) -> dict:
    """The issue's plate: held only along x on both grips, the right one pulled to STRAIN."""
    length = CUBES[0] * H
    data = plate_case("3d", geometry={"mesh": _tet_plate(tmp_path / "plate.vtu")})
    data["discretization"]["dx"] = H
    data["material"]["partial_volume"] = "paper-reference"
    data["sets"] = _grips(length, 3)
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left", "ux": 0.0, "scale": "none"},
        {"type": "displacement", "set": "right", "ux": STRAIN * length},
    ]
    data["solver"] = {"type": "static", "linear_solver": "splu", "increments": 1}
    return data


def _free_rotation(result) -> tuple[np.ndarray, float]:
    """The free rigid part of the result's u (FreeMotion.measure: translation, m, then the
    rotations about z (, x, y), rad) and its size against the deformation."""
    m = result.model
    free = FreeMotion(m.lattice.points, m.conditions.fixed.astype(bool), m.lattice.volumes)
    return free.measure(result.state.u)


def test_the_3d_mesh_plate_held_in_x_is_left_unturned(tmp_path):
    case = from_mapping(_mesh_plate(tmp_path))
    result = run_case(case)
    s = result.summary
    assert s["status"] == "completed"
    # free: y and z translations and the rotation about x; 3 pins hold them
    assert s["solver_info"]["pinned_dofs"] == 3
    coefficients, fraction = _free_rotation(result)
    # the must-show: the rotation about x below 1e-3 of the strain. Measured: before
    # this fix 7.5e-4 rad (0.75 of the strain, as the 6.3e-4 rad); with the pins
    # chosen far apart 2.2e-4 rad before the removal, 9.7e-9 rad (1e-5 of the strain) after
    assert abs(coefficients[4]) < RIGID_LEFTOVER * STRAIN
    assert fraction < RIGID_LEFTOVER
    removed = s["solver_info"]["rigid_motion_removed"]
    assert removed["removals"] >= 1 and removed["largest_fraction"] > RIGID_LEFTOVER
    # what was removed turned about x only: the grips hold the rotations about y and z
    about_x, *others = removed["rotation"]
    assert max(map(abs, others)) < 1e-12 * abs(about_x)
    # the grips keep their prescribed ux exactly: the free motions do not move them
    fixed = result.model.conditions.fixed.astype(bool)
    u, want = result.state.u, result.model.conditions.u_fix_load
    assert np.array_equal(u[fixed], want[fixed])
    # and the pins carry no load: the drive is balanced by the grips alone
    assert s["solver_info"]["pin_reaction"] < 1e-6


def test_pins_on_an_unstructured_body_hold_by_the_body_s_size():
    """A cloud on no lattice: the pins sit at far-apart particles, so the pinned rows of the
    free rigid motions (scaled to the body: 1 is a lever arm of the body's size) are well
    conditioned; "any particle" held a rotation by whatever lever its particle had."""
    rng = np.random.default_rng(0)
    for dim, count in ((2, 3), (3, 6)):
        pts = rng.random((400, dim)) * np.array([0.04, 0.02, 0.004][:dim])
        pins = rigid_pins(pts, np.zeros((400, dim), dtype=bool))
        assert pins.size == count
        modes, _ = scaled_modes(pts)
        smallest = np.linalg.svd(modes[pins], compute_uv=False).min()
        # measured 0.999 (2D) and 0.98 (3D); "any particle" gave 0.60 and 0.030 (a rotation
        # about x or y held across a fraction of the 4 mm thickness)
        assert smallest > 0.5


def _point_plate(tmp_path, jitter: float = 0.2, seed: int = 5) -> dict:
    """A free 2D point-file plate of 20 x 10 particles of H, each moved by up to ``jitter`` H
    at random (the end columns along x only, so that their rows stay symmetric about the
    mid-height and the end forces balance in moment), pulled by FORCE along x on each end's
    column: a self-equilibrated body on no lattice, its three rigid motions held by pins."""
    nx, ny = 20, 10
    x, y = np.meshgrid((np.arange(nx) + 0.5) * H, (np.arange(ny) + 0.5) * H)
    pts = np.stack([x.ravel(), y.ravel()], axis=1)
    shift = np.random.default_rng(seed).uniform(-jitter, jitter, pts.shape) * H
    end = (x.ravel() < H) | (x.ravel() > (nx - 1) * H)
    shift[end, 1] = 0.0
    pts += shift
    path = tmp_path / "plate.txt"
    volume = H * H  # m^3: plate_case's unit thickness
    path.write_text("".join(f"{float(a)!r} {float(b)!r} {volume!r}\n" for a, b in pts))
    data = plate_case(geometry={"points": str(path)})
    data["discretization"]["dx"] = H
    data["material"]["partial_volume"] = "paper-reference"
    data["sets"] = _grips(nx * H, 2)
    data["boundary_conditions"] = [
        {"type": "force", "set": "left", "total": [-FORCE, 0.0]},
        {"type": "force", "set": "right", "total": [FORCE, 0.0]},
    ]
    data["solver"] = {"type": "static", "linear_solver": "splu", "increments": 1}
    return data


def test_a_free_2d_point_body_is_left_unturned_and_says_so(tmp_path, capsys):
    result = run_case(from_mapping(_point_plate(tmp_path)), quiet=False)
    err = capsys.readouterr().err
    assert "a rigid motion the supports leave free" in err and "removed at load factor" in err
    s = result.summary
    assert s["status"] == "completed"
    assert s["solver_info"]["pinned_dofs"] == 3  # x, y and the rotation: held by pins alone
    coefficients, fraction = _free_rotation(result)
    # measured: before this fix a free rigid motion of 0.05 of the deformation, its rotation
    # 5.4e-3 of the strain; after it, round-off (1e-16 of the deformation)
    assert fraction < RIGID_LEFTOVER
    assert abs(coefficients[2]) < RIGID_LEFTOVER * POINT_STRAIN
    removed = s["solver_info"]["rigid_motion_removed"]
    assert removed["removals"] >= 1 and len(removed["rotation"]) == 1
    # the pins carry only the dead loads' second-order couple (below 1e-5 on the lattice
    # plates, tests/unit/solvers/test_static.py)
    assert s["solver_info"]["pin_reaction"] < 1e-5


class _Notes:
    """A recorder's ``note``, kept."""

    def __init__(self):
        self.lines: list[str] = []

    def note(self, text: str) -> None:
        self.lines.append(text)


def _free_lattice_plate():
    """A free lattice plate pulled up on top and down at the bottom (the paper's mode I
    plates' loading), its static solver and an unloaded state."""
    from perifrac.build import build_model
    from perifrac.solvers.static import StaticSolve

    data = plate_case(solver={"type": "static", "linear_solver": "splu"})
    data["boundary_conditions"] = [
        {"type": "traction", "boundary": "top", "traction": [0.0, 1.0e6]},
        {"type": "traction", "boundary": "bottom", "traction": [0.0, -1.0e6]},
    ]
    model = build_model(from_mapping(data))
    solver = StaticSolve(model)
    return model, solver, StaticSolve.init(model, 1.0)


def test_a_free_rigid_motion_is_removed_and_a_stubborn_one_warned_about():
    model, solver, state = _free_lattice_plate()
    assert solver.rigid.free == 3  # nothing holds the plate: pins alone
    rotation = 1.0e-4  # rad, about z: a rigid u, so its fraction of the deformation is inf
    c = model.lattice.points - model.lattice.points.mean(axis=0)
    state.u[:] = rotation * np.stack([-c[:, 1], c[:, 0]], axis=1) + [1e-6, -2e-6]
    notes = _Notes()
    assert solver._drop_rigid(state, notes, 0)
    assert np.abs(state.u).max() < 1e-15  # removed to round-off
    info = solver._rigid_record(None)
    np.testing.assert_allclose(info["rotation"], [rotation], rtol=1e-12)
    np.testing.assert_allclose(info["translation"], [1e-6, -2e-6], rtol=1e-9)
    assert info["removals"] == 1 and "removed at load factor" in notes.lines[0]
    # after RIGID_ROUNDS removals in one load, what is left is warned about, once
    from perifrac.solvers.static import RIGID_ROUNDS

    state.u[:] = rotation * np.stack([-c[:, 1], c[:, 0]], axis=1)
    assert not solver._drop_rigid(state, notes, RIGID_ROUNDS)
    assert not solver._drop_rigid(state, notes, RIGID_ROUNDS)
    left = [line for line in notes.lines if "is left at load factor" in line]
    assert len(left) == 1 and left[0].startswith("warning:")


def test_pins_that_carry_the_load_are_warned_about():
    from perifrac.solvers.static import PIN_WARNING

    _, solver, state = _free_lattice_plate()
    notes = _Notes()
    solver.pin_reaction = 0.5 * PIN_WARNING
    assert not solver._drop_rigid(state, notes, 0)
    assert notes.lines == []  # the dead loads' second-order couple: nothing to say
    solver.pin_reaction = 2.0 * PIN_WARNING
    assert not solver._drop_rigid(state, notes, 0)
    assert len(notes.lines) == 1 and "pins carry 0.02 of the load" in notes.lines[0]


@pytest.mark.parametrize("solver", ["adr", "damped"])
def test_relaxation_warns_of_the_free_rigid_motion_it_leaves(tmp_path, capsys, solver):
    # the free point plate under the relaxation solvers, which hold no pins: the rigid
    # motion their residual drives is measured at each converged load and warned about once
    # (issue 32: "removed and reported, or warned about")
    data = _point_plate(tmp_path)
    data["solver"] = {"type": solver, "increments": 1}
    result = run_case(from_mapping(data), quiet=False)
    err = capsys.readouterr().err
    s = result.summary
    assert s["status"] == "completed"
    left = s["solver_info"]["rigid_motion_left"]
    _, fraction = _free_rotation(result)
    # measured 3.6e-3 (adr) and 3.9e-3 (damped) of the deformation: above RIGID_LEFTOVER
    assert fraction > RIGID_LEFTOVER
    assert left == {"largest_fraction": fraction, "load_factor": 1.0}
    assert err.count("warning: a free rigid motion of") == 1
