"""Hostile meshes and point files (issue 33, "meshes and point files"): node indices out of
range, cells and points given twice, overlapping cells, a tilted 2D mesh, empty fields and
doubled header columns, near-coincident particles, bond-less bodies, implausible volumes,
and the boundary layers of a point-file body. Each refusal is one line with exit status 2,
before the run directory is claimed: nothing is written."""

from __future__ import annotations

import meshio
import numpy as np
import pytest
import yaml

from perifrac.build import build_body
from perifrac.case import from_mapping
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.errors import CaseError
from perifrac.geometry.imported import NEAR
from perifrac.geometry.mesh import read_mesh
from perifrac.geometry.points import read_points
from tests.conftest import plate_case

#: plate_case's spacing and 2D thickness, m
DX, T = 0.002, 1.0
#: two quads side by side, 2 x 1 cells of DX; nodes with z = 0 (VTU stores 3 coordinates)
NODES = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]]) * DX
QUADS = np.array([[0, 1, 4, 3], [1, 2, 5, 4]])


def _mesh(tmp_path, cells, nodes=NODES, name="m.vtu") -> str:
    path = tmp_path / name
    meshio.Mesh(np.asarray(nodes, dtype=float), cells).write(path)
    return str(path)


def _grid(nx: int = 10, ny: int = 5, h: float = DX) -> np.ndarray:
    """Cell centres of an nx x ny lattice of spacing h from the origin, shape (nx ny, 2), m."""
    x, y = np.meshgrid((np.arange(nx) + 0.5) * h, (np.arange(ny) + 0.5) * h)
    return np.stack([x.ravel(), y.ravel()], axis=1)


def _points(tmp_path, pts, volume: float = DX * DX * T, name: str = "p.txt") -> str:
    """A point file of ``pts`` (n, 2), each of ``volume`` (default: a lattice cell's)."""
    path = tmp_path / name
    path.write_text("".join(f"{float(x)!r} {float(y)!r} {volume!r}\n" for x, y in pts))
    return str(path)


def _data(geometry: dict, **overrides) -> dict:
    """plate_case on a file's body, pulled by 1 N along x (a load: no 'no load' warning)."""
    data = plate_case(geometry=geometry, material__partial_volume="paper-reference", **overrides)
    data.setdefault("boundary_conditions", [{"type": "force", "set": "all", "total": [1.0, 0]}])
    return data


def _refused(tmp_path, capsys, geometry: dict, key: str) -> str:
    """`perifrac run` of the case: exit 2, one error line naming ``key``, and no run directory;
    the line."""
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(_data(geometry)))
    out = tmp_path / "run"
    rc = main(["run", str(case), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == EXIT_BAD_INPUT, err
    assert len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {key}: got "), err[0]
    assert not out.exists()  # refused before the run directory is claimed: nothing written
    return err[0]


# -- items 1 and 2: node indices out of range ------------------------------------------------


@pytest.mark.parametrize("node", [9, -1])  # past the last of 6 (IndexError); -1 wrapped to 5
def test_a_mesh_cell_naming_a_node_out_of_range_is_refused(tmp_path, capsys, node):
    path = _mesh(tmp_path, [("quad", np.array([[0, 1, 4, 3], [1, 2, node, 4]]))])
    line = _refused(tmp_path, capsys, {"mesh": path}, "geometry.mesh")
    assert path in line
    assert f"cell 1 of cell block 0 (quad) names node {node}" in line
    assert "6 nodes are numbered 0 to 5" in line


def test_a_lower_dimensional_cell_out_of_range_is_refused(tmp_path, capsys):
    # a boundary line naming node 6 of 6: it would fail in the group's incidence matrix
    path = _mesh(tmp_path, [("quad", QUADS), ("line", np.array([[0, 6]]))])
    line = _refused(tmp_path, capsys, {"mesh": path}, "geometry.mesh")
    assert "cell 0 of cell block 1 (line) names node 6" in line


# -- items 3 and 4: cells and points given twice, overlapping cells ---------------------------


def test_a_mesh_cell_given_twice_is_refused(tmp_path, capsys):
    path = _mesh(tmp_path, [("quad", np.array([[0, 1, 4, 3], [1, 2, 5, 4], [2, 5, 4, 1]]))])
    line = _refused(tmp_path, capsys, {"mesh": path}, "geometry.mesh")
    assert "cell 1 of cell block 0 (quad) and cell 2 of cell block 0 (quad) have the same" in line


def test_a_point_given_twice_is_refused_naming_both_lines(tmp_path, capsys):
    pts = _grid()
    path = _points(tmp_path, np.vstack([pts, pts[3:4]]))  # line 51 repeats line 4
    line = _refused(tmp_path, capsys, {"points": path}, "geometry.points")
    assert "line 4 and line 51 are 0 m apart" in line


def test_quads_with_their_own_triangles_are_refused_as_overlapping(tmp_path, capsys):
    # the first quad's two triangles beside it: its area and mass would count twice
    triangles = np.array([[0, 1, 4], [0, 4, 3]])
    path = _mesh(tmp_path, [("quad", QUADS), ("triangle", triangles)])
    line = _refused(tmp_path, capsys, {"mesh": path}, "geometry.mesh")
    assert "cell 0 of cell block 1 (triangle) and cell 0 of cell block 0 (quad) overlap" in line


def test_two_triangulations_of_one_square_are_refused_by_their_shared_edge(tmp_path):
    # no cell's nodes are all another's, but (0, 1) and (0, 3) split the square along both
    # diagonals: triangles 0 and 2 lie on the same side of their edge 0-1
    tris = np.array([[0, 1, 4], [0, 4, 3], [0, 1, 3], [1, 4, 3]])
    err = pytest.raises(CaseError, read_mesh, _mesh(tmp_path, [("triangle", tris)]), 2, T).value
    assert "cell 0 of cell block 0 (triangle) and cell 2 of cell block 0 (triangle)" in str(err)
    assert "same side of their shared edge (nodes [0, 1])" in err.allowed


def test_a_cell_copied_on_its_own_nodes_is_refused_as_coincident(tmp_path):
    # the first quad again on a copy of its nodes (6..9): no shared node, the same centroid
    nodes = np.vstack([NODES, NODES[[0, 1, 4, 3]]])
    quads = np.vstack([QUADS, [[6, 7, 8, 9]]])
    err = pytest.raises(CaseError, read_mesh, _mesh(tmp_path, [("quad", quads)], nodes), 2, T)
    assert "cell 0 of cell block 0 (quad) and cell 2 of cell block 0 (quad) are 0 m apart" in str(
        err.value
    )


def test_a_hexahedron_with_its_own_tetrahedron_is_refused(tmp_path):
    cube = np.array(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    ) * DX  # fmt: skip
    cells = [("hexahedron", np.arange(8)[None]), ("tetra", np.array([[0, 1, 3, 4]]))]
    err = pytest.raises(CaseError, read_mesh, _mesh(tmp_path, cells, cube), 3, 1.0).value
    assert "cell 0 of cell block 1 (tetra) and cell 0 of cell block 0 (hexahedron) overlap" in (
        err.allowed
    )


def test_sound_meshes_of_either_orientation_are_accepted(tmp_path):
    """No false overlap: quads and a triangle listed clockwise and counter-clockwise, and a
    2 x 1 x 1 hexahedral bar with one cell's bottom and top swapped (inward VTK order)."""
    nodes = np.vstack([NODES, [[1, 2, 0]] * np.array(DX)])
    cells = [("quad", np.array([[0, 1, 4, 3], [1, 4, 5, 2]])), ("triangle", np.array([[3, 6, 4]]))]
    body = read_mesh(_mesh(tmp_path, cells, nodes), 2, T)
    np.testing.assert_allclose(body.volumes, [DX * DX, DX * DX, 0.5 * DX * DX])
    bar = np.array([[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1, 2)]) * DX
    left = [0, 1, 4, 3, 6, 7, 10, 9]
    right = [7, 8, 11, 10, 1, 2, 5, 4]  # the right cube's top face first: mirrored
    body = read_mesh(
        _mesh(tmp_path, [("hexahedron", np.array([left, right]))], bar, "b.vtu"), 3, 1
    )
    np.testing.assert_allclose(body.volumes, [DX**3, DX**3])


# -- item 5: a 2D mesh off the plane z = const -------------------------------------------------


def test_a_tilted_2d_mesh_is_refused_with_its_out_of_plane_extent(tmp_path, capsys):
    tilted = NODES + np.outer(NODES[:, 0], [0, 0, 0.5])  # z = x / 2: z spans 2 mm over 4 mm
    line = _refused(tmp_path, capsys, {"mesh": _mesh(tmp_path, [("quad", QUADS)], tilted)},
                    "geometry.mesh")  # fmt: skip
    assert "not in a plane z = const: z spans 0.002 m (0 to 0.002)" in line
    assert "in-plane extent of 0.004 m" in line


def test_a_2d_mesh_in_another_plane_z_const_is_accepted(tmp_path):
    raised = NODES + [0.0, 0.0, 0.25]  # the plane z = 0.25 m: z is dropped, nothing projected
    body = read_mesh(_mesh(tmp_path, [("quad", QUADS)], raised), 2, T)
    np.testing.assert_allclose(body.volumes, [DX * DX, DX * DX])


# -- item 6: point files' fields, headers and near-coincident particles -----------------------


def test_an_empty_csv_field_is_refused_naming_the_line(tmp_path, capsys):
    # every row lacks its y: x,,volume,block read as x, y = volume, volume = block (1 m^3)
    path = tmp_path / "p.csv"
    path.write_text("".join(f"{x!r},,{DX * DX!r},1\n" for x, _ in _grid().tolist()))
    line = _refused(tmp_path, capsys, {"points": str(path)}, "geometry.points")
    assert "line 1 has an empty field ('0.001,,4e-06,1')" in line


def test_a_header_naming_a_column_twice_is_refused(tmp_path, capsys):
    path = tmp_path / "p.txt"
    rows = "".join(f"{x!r} {x!r} {y!r} {DX * DX!r}\n" for x, y in _grid().tolist())
    path.write_text("x x y volume\n" + rows)
    line = _refused(tmp_path, capsys, {"points": str(path)}, "geometry.points")
    assert "names ['x'] more than once" in line
    path.write_text("x y volume block block_id\n" + rows)  # block_id is block
    assert "names ['block'] more than once" in _refused(
        tmp_path, capsys, {"points": str(path)}, "geometry.points"
    )


def test_a_2d_point_file_whose_z_varies_is_refused(tmp_path, capsys):
    path = tmp_path / "p.txt"
    rows = [f"{x!r} {y!r} {0.1 * x!r} {DX * DX!r}" for x, y in _grid().tolist()]
    path.write_text("x y z volume\n" + "\n".join(rows) + "\n")
    line = _refused(tmp_path, capsys, {"points": str(path)}, "geometry.points")
    assert "line 3 has z = 0.0003, line 2 z = 0.0001" in line


def test_near_coincident_particles_are_refused_naming_both_and_their_distance(tmp_path, capsys):
    pts = _grid()
    path = _points(tmp_path, np.vstack([pts, pts[7] + [1.4e-10, 0.0]]))  # the report's pair
    line = _refused(tmp_path, capsys, {"points": path}, "geometry.points")
    # r = DX / sqrt(pi) each (a disc of area DX^2): r_i + r_j = 2.26 mm
    assert "line 8 and line 51 are 1.4e-10 m apart, closer than 0.01 of" in line
    assert "r_i + r_j = 0.00226 m" in line


def test_a_lattice_perturbed_by_049_dx_is_no_near_coincidence(tmp_path):
    """The stated bound (NEAR): the closest particles of a lattice perturbed by 0.49 dx, at
    least (1 - 2 0.49) dx = 0.02 dx apart, are read as they are."""
    lattice = build_body(from_mapping(plate_case(geometry__perturbation=0.49))).lattice
    gap = min(np.linalg.norm(lattice.points - p, axis=1)[np.arange(lattice.n) != i].min()
              for i, p in enumerate(lattice.points))  # fmt: skip
    assert 0.02 * DX < gap < 0.2 * DX  # the seed brings some pair within 0.2 dx
    assert gap > NEAR * 2 * DX / np.sqrt(np.pi)
    body = read_points(_points(tmp_path, lattice.points), 2, T)
    assert body.n == lattice.n


# -- item 7: bond-less bodies -------------------------------------------------------------------


def test_a_point_body_without_bonds_is_refused(tmp_path, capsys):
    # particles 0.1 m apart, horizon 3 dx = 6 mm: no bond (ZeroDivisionError in stable_dt)
    path = _points(tmp_path, _grid(3, 3, 0.1))
    line = _refused(tmp_path, capsys, {"points": path}, "geometry.points")
    assert "the body has no bond: no two of its 9 particles lie within the horizon" in line
    assert "delta = 0.006 m" in line and "closest pair's distance: 0.1 m" in line


def test_a_one_particle_body_is_refused(tmp_path, capsys):
    # a point file of one particle, and a lattice box of one cell: neither has a bond
    line = _refused(tmp_path, capsys, {"points": _points(tmp_path, _grid(1, 1))},
                    "geometry.points")  # fmt: skip
    assert "the body has no bond: it holds one particle" in line
    line = _refused(tmp_path, capsys, {"size": [DX, DX]}, "geometry.size")
    assert "holds one particle at dx = 0.002 m" in line


def test_a_particle_without_bonds_in_a_bonded_body_is_a_warning(tmp_path, capsys):
    path = _points(tmp_path, np.vstack([_grid(), [[0.5, 0.5]]]))  # particle 50, far away
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(_data({"points": path})))
    rc = main(["validate", str(case)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 0
    assert len(err) == 1 and err[0].startswith("perifrac: warning: geometry.points: got "), err
    assert "1 of its 51 particles have no other within the horizon delta = 0.006 m" in err[0]
    assert "particle 50 at [0.5, 0.5]" in err[0]


# -- item 8: implausible volumes ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("volume", "says"),
    [  # the equivalent radius sqrt(V / pi) against the spacing DX
        (1e300, "whose equivalent radius 5.64e+149 m is 2.82e+152 times"),
        (1e-300, "whose equivalent radius 5.64e-151 m is 2.82e-148 times"),
        (DX * DX * 1e5, "whose equivalent radius 0.357 m is 178 times"),  # past 100 (1e4 in area)
    ],
)
def test_implausible_point_volumes_are_refused(tmp_path, capsys, volume, says):
    line = _refused(tmp_path, capsys, {"points": _points(tmp_path, _grid(), volume)},
                    "geometry.points")  # fmt: skip
    assert f"line 1 has volume {volume:.3g} m^3, {says}" in line
    assert "median spacing 0.002 m" in line


def test_a_graded_point_cloud_within_the_factor_is_accepted(tmp_path):
    # volumes from DX^2 / 100 to 100 DX^2: radii within a factor 10 of the spacing
    volumes = DX * DX * np.logspace(-2, 2, 50)
    path = tmp_path / "p.txt"
    path.write_text(
        "".join(
            f"{x!r} {y!r} {v!r}\n"
            for (x, y), v in zip(_grid().tolist(), volumes.tolist(), strict=True)
        )
    )
    np.testing.assert_array_equal(read_points(str(path), 2, T).volumes, volumes)


# -- item 9: the boundary layers of a point-file body -------------------------------------------


@pytest.mark.parametrize(("side", "axis", "end"), [("left", 0, 0), ("right", 0, 1),
                                                   ("bottom", 1, 0), ("top", 1, 1)])  # fmt: skip
@pytest.mark.parametrize("layers", [1, 2])
def test_boundary_layers_of_a_point_body_start_at_its_outermost_column(
    tmp_path, side, axis, end, layers
):
    pts = _grid()  # 10 x 5 at DX: columns at (i + 1/2) DX, the outermost on the box's face
    sets = {"clamp": {"boundary": side, "layers": layers}}
    body = build_body(from_mapping(_data({"points": _points(tmp_path, pts)}, sets=sets)))
    x = pts[:, axis]
    edge = x.max() if end else x.min()
    want = np.abs(x - edge) < (layers - 0.5) * DX  # the layers outermost columns or rows
    np.testing.assert_array_equal(body.sets["clamp"], want)
    assert want.sum() == layers * (5 if axis == 0 else 10)
