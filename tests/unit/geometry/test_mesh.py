"""geometry.mesh: particles at cell centroids with their areas (times t) or volumes, cell
blocks and physical groups as sets, one-line errors for files that cannot make a body."""

import meshio
import numpy as np
import pytest

from perifrac.build import build_model
from perifrac.case import from_mapping, load_case
from perifrac.errors import CaseError
from perifrac.geometry.imported import equivalent_radius, spacing
from perifrac.geometry.mesh import read_mesh
from tests.conftest import plate_case

#: a unit square as two quads and a triangle on top (the roof x in [0, 2], y in [1, 2])
NODES = np.array([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1], [1, 2]], dtype=float)
QUADS = np.array([[0, 1, 4, 3], [1, 2, 5, 4]])
ROOF = np.array([[3, 5, 6]])


def _write(path, mesh, fmt=None):
    mesh.write(path, file_format=fmt, **({"binary": False} if fmt == "gmsh22" else {}))
    return str(path)


def test_2d_cells_become_particles_at_centroids_with_area_times_thickness(tmp_path):
    path = _write(tmp_path / "m.vtu", meshio.Mesh(NODES, [("quad", QUADS), ("triangle", ROOF)]))
    body = read_mesh(path, 2, thickness=0.1)
    # the roof: base 2, height 1, area 1 (1/2 b h), centroid the vertex mean (1, 4/3)
    np.testing.assert_allclose(body.points, [[0.5, 0.5], [1.5, 0.5], [1.0, 4.0 / 3.0]])
    np.testing.assert_allclose(body.volumes, [0.1, 0.1, 0.1])
    assert sorted(body.sets) == ["block_0", "block_1"]
    assert body.sets["block_1"].tolist() == [False, False, True]


def test_a_quad_centroid_is_its_area_centroid_not_its_node_mean(tmp_path):
    # the trapezoid (0,0) (3,0) (2,1) (0,1): area 2.5, centroid x = (sum over its triangles)
    nodes = np.array([[0, 0], [3, 0], [2, 1], [0, 1]], dtype=float)
    body = read_mesh(
        _write(tmp_path / "t.vtu", meshio.Mesh(nodes, [("quad", np.array([[0, 1, 2, 3]]))])),
        2,
        1.0,
    )
    # triangles (0,0)(3,0)(2,1): area 1.5, centroid (5/3, 1/3); (0,0)(2,1)(0,1): area 1,
    # centroid (2/3, 2/3): together (1.5 * 5/3 + 2/3) / 2.5, (1.5 / 3 + 2/3) / 2.5
    np.testing.assert_allclose(body.volumes, [2.5])
    np.testing.assert_allclose(body.points, [[(2.5 + 2.0 / 3.0) / 2.5, (0.5 + 2.0 / 3.0) / 2.5]])


def _cube_grid(n: int, h: float):
    """Nodes and the hexahedra of an n^3 grid of cubes of edge h (VTK node order)."""
    r = np.arange(n + 1)
    idx = lambda i, j, k: (i * (n + 1) + j) * (n + 1) + k  # noqa: E731
    nodes = np.stack(np.meshgrid(r, r, r, indexing="ij"), -1).reshape(-1, 3) * h
    hexes = [
        [idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
         idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1), idx(i, j + 1, k + 1)]
        for i in range(n) for j in range(n) for k in range(n)
    ]  # fmt: skip
    return nodes, np.array(hexes)


def test_3d_hexahedra_tetrahedra_wedges_and_pyramids_have_their_volumes(tmp_path):
    nodes, hexes = _cube_grid(2, 0.5)
    h = hexes[0]
    # each of the other cells on its own copy of the first cube's nodes, 2, 4 and 6 m along x
    # (cells sharing the cube's nodes would overlap it, which the reader refuses)
    copies = [nodes[h] + [2.0 * (k + 1), 0.0, 0.0] for k in range(3)]
    t, w, p = (len(nodes) + np.arange(8) + 8 * k for k in range(3))  # the copies' nodes
    nodes = np.concatenate([nodes, *copies])
    tet = [[t[0], t[1], t[3], t[4]]]  # a corner of the cube: volume h^3 / 6
    wedge = [[w[0], w[1], w[3], w[4], w[5], w[7]]]  # half the cube: h^3 / 2
    pyramid = [[p[0], p[1], p[2], p[3], p[4]]]  # square base, apex above a corner: h^3 / 3
    mesh = meshio.Mesh(
        nodes,
        [("hexahedron", hexes), ("tetra", np.array(tet)), ("wedge", np.array(wedge)),
         ("pyramid", np.array(pyramid))],
    )  # fmt: skip
    body = read_mesh(_write(tmp_path / "c.vtu", mesh), 3, 1.0)
    v = 0.5**3
    np.testing.assert_allclose(body.volumes, [v] * 8 + [v / 6, v / 2, v / 3], rtol=1e-12)
    np.testing.assert_allclose(body.points[0], [0.25, 0.25, 0.25], atol=1e-15)
    np.testing.assert_allclose(body.points[8], [2.125, 0.125, 0.125])  # the tet's vertex mean


def test_physical_groups_of_cells_and_of_boundary_lines_become_sets(tmp_path):
    """A Gmsh file: the group of the roof's cell, and a group of the bottom line elements,
    which holds the particles of the cells containing one of its lines."""
    lines = np.array([[0, 1], [1, 2]])
    cells = [("quad", QUADS), ("triangle", ROOF), ("line", lines)]
    tags = [np.array([1, 1]), np.array([2]), np.array([3, 3])]
    mesh = meshio.Mesh(
        NODES,
        cells,
        cell_data={"gmsh:physical": tags, "gmsh:geometrical": tags},
        field_data={"walls": np.array([1, 2]), "roof": np.array([2, 2]),
                    "floor": np.array([3, 1])},
    )  # fmt: skip
    body = read_mesh(_write(tmp_path / "g.msh", mesh, "gmsh22"), 2, 1.0)
    assert body.sets["roof"].tolist() == [False, False, True]
    assert body.sets["walls"].tolist() == [True, True, False]
    assert body.sets["floor"].tolist() == [True, True, False]
    # the roof touches the quads' top edge only at nodes 3, 4, 5: not a line of "floor"


def test_abaqus_element_sets_become_sets_usable_in_conditions(tmp_path):
    mesh = meshio.Mesh(
        NODES * 0.01,
        [("quad", QUADS), ("triangle", ROOF)],
        cell_sets={"grip": [np.array([0]), np.array([], dtype=int)]},
    )
    path = _write(tmp_path / "a.inp", mesh)
    data = plate_case(
        geometry={"mesh": path},
        discretization={"dx": 0.01, "horizon_factor": 3},
        material__partial_volume="paper-reference",
        sets={"pulled": {"union": [{"group": "block_1"}, {"group": "grip"}]}},
        boundary_conditions=[{"type": "force", "set": "pulled", "total": [0.0, 2.0]}],
    )
    model = build_model(from_mapping(data))
    assert model.sets["grip"].tolist() == [True, False, False]
    assert model.sets["pulled"].tolist() == [True, False, True]
    # the force is spread as a density b with sum b V_i = the total over the set
    b = model.conditions.b_load
    np.testing.assert_allclose((b * model.lattice.volumes[:, None]).sum(axis=0), [0.0, 2.0])


def test_a_relative_mesh_path_is_read_from_the_case_files_folder(tmp_path, monkeypatch):
    folder = tmp_path / "case"
    folder.mkdir()
    _write(folder / "m.vtu", meshio.Mesh(NODES * 0.01, [("quad", QUADS), ("triangle", ROOF)]))
    import yaml

    data = plate_case(geometry={"mesh": "m.vtu"}, material__partial_volume="paper-reference")
    data["discretization"]["dx"] = 0.01  # the mesh's cell size: at 2 mm it would have no bond
    data["boundary_conditions"] = [{"type": "force", "set": "all", "total": [1.0, 0.0]}]
    (folder / "c.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)
    case = load_case(folder / "c.yaml")
    assert case.geometry.mesh == str(folder / "m.vtu")
    assert build_model(case).n == 3


def test_equivalent_radius_and_spacing():
    # a disc of area V / t (2D), a ball of volume V (3D)
    np.testing.assert_allclose(equivalent_radius(np.array([np.pi * 0.1]), 2, 0.1), [1.0])
    np.testing.assert_allclose(equivalent_radius(np.array([4.0 / 3.0 * np.pi * 8]), 3, 1.0), [2])
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    assert spacing(pts) == (1.0, 1.0, 2.0)


@pytest.mark.parametrize(
    ("content", "allowed"),
    [
        (None, "no such file"),
        ("not a mesh\n", "meshio cannot read it"),
        ("zero", "have zero area"),
        ("lines", "holds no 2D cells (found ['line'])"),
    ],
)
def test_bad_meshes_give_one_line_naming_the_key(tmp_path, content, allowed):
    path = tmp_path / "bad.vtu"
    if content == "zero":  # the second quad collapsed onto a line
        quads = np.array([[0, 1, 4, 3], [1, 2, 2, 1]])
        _write(path, meshio.Mesh(NODES, [("quad", quads)]))
    elif content == "lines":
        _write(path, meshio.Mesh(NODES, [("line", np.array([[0, 1]]))]))
    elif content is not None:
        path.write_text(content)
    data = plate_case(geometry={"mesh": str(path)}, material__partial_volume="paper-reference")
    err = pytest.raises(CaseError, build_model, from_mapping(data)).value
    assert err.key == "geometry.mesh"
    assert allowed in err.allowed
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ({"material__partial_volume": "paper-current"}, "material.partial_volume"),
        ({"material__calibration": "lattice"}, "material.calibration"),
        ({"geometry__fictitious_layers": ["left"]}, "geometry.fictitious_layers"),
        ({"geometry__perturbation": 0.1}, "geometry.perturbation"),
        ({"sets": {"block_0": {"boundary": "left"}}}, "sets.block_0"),
        ({"sets": {"s": {"group": "nope"}}}, "sets.s.group"),
    ],
)
def test_lattice_only_keys_and_bad_sets_are_refused_on_a_mesh(tmp_path, override, key):
    path = _write(tmp_path / "m.vtu", meshio.Mesh(NODES * 0.01, [("quad", QUADS)]))
    data = plate_case(geometry={"mesh": path}, material__partial_volume="paper-reference")
    for k, v in override.items():
        node = data
        *parents, last = k.split("__")
        for p in parents:
            node = node[p]
        node[last] = v
    err = pytest.raises(CaseError, build_model, from_mapping(data)).value
    assert err.key == key
