"""Bodies with a volume per particle (irregular meshes): Newton's third law in forces V_i f_i,
momentum in free dynamics, a symmetric static stiffness, and the static solver, ADR and
explicit dynamics agreeing on the same elastic state."""

import meshio
import numpy as np
import pytest
import scipy.sparse as sp

from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.run import run_case
from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.state import initial_state
from perifrac.solvers.static import stiffness_matrix
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case

#: the plate of plate_case, m, and its mesh's cell size (a third of dx: about 6 particles
#: per dx^2, so the horizon of 3 dx holds about 170 of them)
SIZE = (0.04, 0.02)
DX = 0.004


def irregular_triangles(path, h: float = DX / 2, jitter: float = 0.25, seed: int = 0):
    """The plate as triangles of a grid of spacing h whose interior nodes are moved by up to
    ``jitter`` h per axis, written by meshio: cells of many areas (a jitter below 1/2 keeps
    every triangle's orientation). Groups: ``left`` and ``right``, the cells in the first
    and last columns."""
    nx, ny = round(SIZE[0] / h), round(SIZE[1] / h)
    ij = np.stack(np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij"), -1)
    ij = ij.reshape(-1, 2)
    nodes = ij * h
    inner = (ij[:, 0] > 0) & (ij[:, 0] < nx) & (ij[:, 1] > 0) & (ij[:, 1] < ny)
    rng = np.random.default_rng(seed)
    nodes[inner] += rng.uniform(-jitter * h, jitter * h, size=(inner.sum(), 2))
    node = lambda i, j: i * (ny + 1) + j  # noqa: E731
    cells, tags = [], []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)
            cells += [[a, b, c], [a, c, d]]
            tags += [1 if i == 0 else 2 if i == nx - 1 else 3] * 2
    tag = np.array(tags)
    meshio.Mesh(
        nodes,
        [("triangle", np.array(cells))],
        cell_data={"gmsh:physical": [tag], "gmsh:geometrical": [tag]},
        field_data={"left": np.array([1, 2]), "right": np.array([2, 2]), "mid": np.array([3, 2])},
    ).write(str(path), file_format="gmsh22", binary=False)
    return str(path)


def mesh_case(path, **overrides) -> dict:
    return plate_case(
        geometry={"mesh": path},
        discretization={"dx": DX, "horizon_factor": 3},
        material__partial_volume="paper-reference",
        **overrides,
    )


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    return irregular_triangles(tmp_path_factory.mktemp("mesh") / "plate.msh")


@pytest.mark.parametrize("model", ["bond", "lps"])
def test_forces_times_volumes_sum_to_zero(mesh_file, model):
    extra = {"material__model": model}
    if model == "lps":
        extra["material__poissons_ratio"] = 0.2
    built = build_model(from_mapping(mesh_case(mesh_file, **extra)))
    vol = built.lattice.volumes
    assert vol.max() > 1.5 * vol.min()  # the cells' areas vary
    rng = np.random.default_rng(1)
    u = 0.05 * DX * rng.standard_normal((built.n, 2))
    f = evaluate_force(built, u, built.bonds.state0) * vol[:, None]
    assert np.all(np.abs(f.sum(axis=0)) <= 1e-12 * np.abs(f).sum(axis=0))  # round-off


def test_momentum_is_conserved_in_free_dynamics(mesh_file):
    model = build_model(from_mapping(mesh_case(mesh_file)))
    vol = model.lattice.volumes[:, None]
    dt = 0.5 * model.stable_dt()
    state = initial_state(model, dt)
    rng = np.random.default_rng(2)
    state.u[:] = 1e-3 * DX * rng.standard_normal((model.n, 2))
    state.u_prev[:] = state.u - 1e-5 * DX * rng.standard_normal((model.n, 2))

    def momentum(s):
        v = (s.u - s.u_prev) / dt
        return (vol * v).sum(axis=0), np.abs(vol * v).sum()

    p0, scale = momentum(state)
    advance(model, state, 400, 0.0, 0.0, 0.0, np.inf)
    p1, _ = momentum(state)
    assert np.all(np.abs(p1 - p0) <= 1e-12 * scale)  # sum V_i f_i = 0 at every step
    assert np.all(np.isfinite(state.u))
    assert np.abs(state.u).max() < 10 * 1e-3 * DX * 5  # stable at half the per-particle dt


def test_static_stiffness_is_symmetric(mesh_file):
    """The force density's derivative is not (c V_j in row i, c V_i in row j); the static
    solver's rows times V_i are."""
    model = build_model(from_mapping(mesh_case(mesh_file, solver={"type": "static"})))
    a = stiffness_matrix(model, model.bonds.state0)
    asym = abs(a - a.T).max()
    assert asym <= 1e-12 * abs(a).max()
    rows, cols, vals = model.material.stiffness_coo(
        model.lattice.points, model.bonds.arrays, model.bonds.state0
    )
    density = sp.csr_matrix((vals, (rows, cols)), shape=a.shape)
    assert abs(density - density.T).max() > 1e-3 * abs(density).max()


def _pulled(mesh_file, solver: dict) -> dict:
    """The plate held at the left column's cells and pulled by 100 N on the right one's."""
    data = mesh_case(
        mesh_file,
        solver=solver,
        boundary_conditions=[
            {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
            {"type": "force", "set": "right", "total": [100.0, 0.0]},
        ],
        probes=[{"name": "end", "point": [SIZE[0] - 0.001, 0.01]}],
    )
    return data


def test_static_and_adr_reach_the_same_equilibrium(mesh_file):
    static = run_case(from_mapping(_pulled(mesh_file, {"type": "static"}))).summary
    adr = run_case(from_mapping(_pulled(mesh_file, {"type": "adr"}))).summary
    us, ua = static["probes"]["end"]["ux"], adr["probes"]["end"]["ux"]
    # a bar of E t H = 22e9 * 0.02 N: 100 N stretch it by about 100 / 4.4e8 per m, so the
    # end moves about 9e-9 m over 0.04 m; Eq. (19) at beta = 5e-7 bounds ADR's error far
    # below the 1e-4 asked here (measured: 2e-7 relative)
    assert us == pytest.approx(9.1e-9, rel=0.3)
    assert ua == pytest.approx(us, rel=1e-4)


def test_lps_tangents_agree_on_a_mesh_body(mesh_file):
    """``newton-krylov`` takes the tangent's rows times V_i as the assembled matrix does
    (static.row_volumes): on cells of many areas both reach the same equilibrium."""
    ends = []
    for tangent in ("assembled", "newton-krylov"):
        data = _pulled(mesh_file, {"type": "static", "lps_tangent": tangent})
        data["material"].update(model="lps", poissons_ratio=0.2)
        ends.append(run_case(from_mapping(data)).summary["probes"]["end"]["ux"])
    # both meet Eq. (19) at beta = 5e-7, which bounds their difference far below the 1e-5
    # asked here (measured: 7e-10 relative)
    assert ends[1] == pytest.approx(ends[0], rel=1e-5)


def test_lps_tangent_is_the_derivative_of_the_force_density(mesh_file):
    """With a volume per particle the two entries of a bond carry different cv (V_j each):
    the assembled LPS tangent is still -dL/du, and its rows times V_i are symmetric."""
    data = mesh_case(mesh_file, material__model="lps", material__poissons_ratio=0.2)
    model = build_model(from_mapping(data))
    x, b, state = model.lattice.points, model.bonds.arrays, model.bonds.state0
    rows, cols, vals = model.material.stiffness_coo(x, b, state)
    a = sp.csr_matrix((vals, (rows, cols)), shape=(2 * model.n, 2 * model.n))
    v = np.random.default_rng(4).standard_normal((model.n, 2))
    h = 1e-12  # m: the force's nonlinearity is O(h) relative, far below the check
    fd = -evaluate_force(model, h * v, state).ravel() / h
    assert np.abs(a @ v.ravel() - fd).max() <= 1e-6 * np.abs(fd).max()
    w = stiffness_matrix(model, state)
    assert abs(w - w.T).max() <= 1e-12 * abs(w).max()  # round-off
    product = model.material.tangent_product(x, b, state, v).ravel()
    assert np.abs(product - a @ v.ravel()).max() <= 1e-12 * np.abs(product).max()
