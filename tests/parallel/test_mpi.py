"""The same cases on 2 MPI ranks and in one process give the same results.

Bitwise: displacements, damage and broken bonds of the explicit, damped and ADR solvers,
and the critical load of the searches. Every owned particle's force is the same
floating-point sum as in serial (:mod:`perifrac.parallel.partition`), and ADR's two global
sums are exact (:mod:`perifrac.kernels.sums`), so no summation order enters. The sums that
only reach the history (energies, residual norms) add per-rank partials and may differ in
the last bits; they are not compared here.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import meshio
import numpy as np
import pytest
import yaml

from perifrac.build import build_model
from perifrac.case import from_mapping, load_case
from perifrac.run import run_case
from tests.robustness.conftest import ADR, DAMPED, notched_bar, pulled_bar

# the launcher beside this Python first: the pip wheels' MPICH, which mpi4py was built for
_BESIDE = Path(sys.executable).with_name("mpiexec")
MPIEXEC = str(_BESIDE) if _BESIDE.is_file() else (shutil.which("mpiexec") or str(_BESIDE))
try:
    import mpi4py  # noqa: F401

    HAVE_MPI4PY = True
except ImportError:
    HAVE_MPI4PY = False
pytestmark = pytest.mark.skipif(
    not (HAVE_MPI4PY and Path(MPIEXEC).is_file()),
    reason="needs mpi4py and mpiexec (pip install 'perifrac[mpi]')",
)

RANKS = 2
SRC = str(Path(__file__).resolve().parents[2] / "src")
ROOT = str(Path(__file__).resolve().parents[2])
#: runs several perifrac commands in one launch (tests/parallel/mpi_driver.py)
DRIVER = str(Path(__file__).with_name("mpi_driver.py"))


#: gauges of the notched bar (issue 18): its mouth opening, a section force and the crack tip
GAUGES = [
    {"name": "mouth", "type": "distance", "points": [[0.049, 0.019], [0.051, 0.019]]},
    {"name": "section", "type": "force", "plane": {"point": [0.025, 0.0], "normal": [1.0, 0.0]}},
    {"name": "tip", "type": "crack_tip", "direction": [0.0, -1.0], "from": [0.05, 0.01]},
]


def explicit_2d() -> dict:
    data = notched_bar({"type": "explicit", "steps": 300}, dx=0.002)
    data["name"] = "bar2d"
    data["solver"]["load_factor"] = {"type": "ramp", "rate": 1.0e4}  # breaks within 300 steps
    data["gauges"] = GAUGES
    return data


def explicit_3d() -> dict:
    """A 3D notched block pulled apart, bonds breaking (12 x 8 x 6 cells)."""
    return {
        "name": "block3d",
        "dimension": "3d",
        "geometry": {
            "size": [0.024, 0.016, 0.012],
            "cracks": [
                {"points": [[0.012, 0.016, 0.0], [0.012, 0.008, 0.0], [0.012, 0.008, 0.012]]}
            ],
        },
        "discretization": {"dx": 0.002},
        "material": {
            "youngs_modulus": 22e9,
            "density": 2400.0,
            "critical_stretch": {"source": "value", "value": 1.0e-3},
        },
        "sets": {
            "left_end": {"boundary": "left", "layers": 2},
            "right_end": {"boundary": "right", "layers": 2},
        },
        "boundary_conditions": [
            {"type": "displacement", "set": "left_end", "ux": 0.0, "uy": 0.0, "uz": 0.0},
            {"type": "displacement", "set": "right_end", "ux": 1.0e-4, "uy": 0.0, "uz": 0.0},
        ],
        "solver": {
            "type": "explicit",
            "steps": 200,
            "load_factor": {"type": "ramp", "rate": 1.0e4},
        },
        "output": {"vtk_frames": 2, "plots": False},
    }


def search(kind: str) -> dict:
    solver = {
        "type": kind,
        "beta": 3e-3,  # loose: a short search (the bar fails at 3 MPa either way)
        "check_interval": 50,
        "load_control": {"coarse": 2.0, "fine": 0.5, "max": 40.0},
    }
    if kind == "damped":
        solver["damping"] = 2.0e8
    data = pulled_bar(solver)
    data["name"] = f"search_{kind}"
    return data


def explicit_2d_surface() -> dict:
    """The 2D bar with the surface correction: the ghosts' factors come through the halo."""
    data = explicit_2d()
    data["name"] = "bar2d_surface"
    data["material"]["surface_correction"] = "energy"
    return data


def lps(data: dict, name: str) -> dict:
    """``data`` with the linear peridynamic solid at nu = 0.2 (concrete's, issue 16): the
    ghosts' dilatation comes through the halo between the two passes."""
    data["name"] = name
    data["material"].update(model="lps", poissons_ratio=0.2)
    return data


def explicit_2d_impactors() -> dict:
    """The 2D bar with two indenters (issue 18): a circle pressed down at 5 m/s across the
    ranks' cut near x = 50 mm (its force sums both ranks' particles), and a free flat punch
    thrown up at the bottom at 10 m/s, which bounces off."""
    data = explicit_2d()
    data["name"] = "bar2d_impactors"
    ball = {"name": "ball", "shape": "circle", "center": [0.049, 0.0232], "radius": 0.004}
    punch = {"name": "punch", "shape": "punch", "center": [0.03, 0.0008], "radius": 0.003}
    data["impactors"] = [
        {**ball, "velocity": [0.0, -5.0]},
        {**punch, "normal": [0.0, 1.0], "velocity": [0.0, 10.0], "mass": 0.02},
    ]
    return data


def explicit_2d_lammps() -> dict:
    """The 2D bar breaking by LAMMPS peri/pmb's rule (``material.breaking: lammps``): a
    bond near the cut compares its stretch with a ghost's limit s0_j, which comes through
    the halo after each step's pass."""
    data = explicit_2d()
    data["name"] = "bar2d_lammps"
    data["material"].update(breaking="lammps", alpha=0.25)
    return data


def explicit_2d_blocks() -> dict:
    """The 2D bar with material blocks: a stiffer, stronger right half (its own s0, so s0 per
    bond entry), the mean interface, and the clamped end a no-fail block: each rank fills its
    own entries' constants."""
    data = explicit_2d()
    data["name"] = "bar2d_blocks"
    data["sets"]["right_half"] = {"box": {"lower": [0.06, 0.0], "upper": [0.1, 0.02]}}
    data["blocks"] = [
        {"name": "stiff", "set": "right_half", "material": {"youngs_modulus": 44e9,
         "critical_stretch": {"source": "value", "value": 2.0e-3}}},
        {"name": "grip", "set": "left_end", "breakable": False},
    ]  # fmt: skip
    data["interface"] = {"rule": "mean"}
    return data


CASES = {"explicit_2d": explicit_2d, "explicit_3d": explicit_3d}
CASES["explicit_2d_impactors"] = explicit_2d_impactors
CASES["explicit_2d_lammps"] = explicit_2d_lammps
CASES["explicit_2d_blocks"] = explicit_2d_blocks
CASES["explicit_2d_surface"] = explicit_2d_surface


def explicit_2d_grown() -> dict:
    """The 2D bar with its notch's last 4 mm grown (perifrac.build.growth): every rank grows
    it on the whole body, and the run starts from the same broken bonds as the serial one."""
    data = explicit_2d()
    data["name"] = "bar2d_grown"
    data["geometry"]["cracks"][0].update(tip="grown", growth=0.004)
    return data


CASES["explicit_2d_grown"] = explicit_2d_grown


def blocks_one_rank(solver: dict) -> dict:
    """The notched bar with a weak block (s0 = 2.5e-4, a quarter of the rest's) in its
    right fifth only, which the bisection gives to rank 1 alone (issue 33: the smallest s0,
    which sets ADR's and the damped solver's increment split, had been rank 1's alone, and
    the ranks split the load differently and hung in different collectives)."""
    data = notched_bar(dict(solver))
    data["name"] = f"blocks_one_rank_{solver['type']}"
    data["sets"]["weak_end"] = {"box": {"lower": [0.08, 0.0], "upper": [0.1, 0.02]}}
    weak = {"critical_stretch": {"source": "value", "value": 2.5e-4}}
    data["blocks"] = [{"name": "weak", "set": "weak_end", "material": weak}]
    return data


CASES["adr_blocks_one_rank"] = lambda: blocks_one_rank(ADR)
CASES["damped_blocks_one_rank"] = lambda: blocks_one_rank(DAMPED)
CASES["damped_search"] = lambda: search("damped")
CASES["adr_search"] = lambda: search("adr")
CASES["explicit_2d_lps"] = lambda: lps(explicit_2d(), "bar2d_lps")
CASES["adr_search_lps"] = lambda: lps(search("adr"), "search_adr_lps")


def explicit_mesh() -> dict:
    """The irregular triangle plate of tests/physics/test_nonuniform.py (a volume per
    particle, the mean-radius partial volumes) pulled apart by its right column, bonds
    breaking; the mesh is written to a fresh temporary folder."""
    from tests.physics.test_nonuniform import irregular_triangles, mesh_case

    path = irregular_triangles(Path(tempfile.mkdtemp(prefix="perifrac-mesh-")) / "plate.msh")
    data = mesh_case(
        path,
        name="mesh2d",
        solver={"type": "explicit", "steps": 300, "load_factor": {"type": "ramp", "rate": 1e4}},
        boundary_conditions=[
            {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0},
            {"type": "displacement", "set": "right", "ux": 1.0e-4, "uy": 0.0},
        ],
        output={"vtk_frames": 2, "plots": False},
    )
    data["material"]["critical_stretch"] = {"source": "value", "value": 1.0e-3}
    return data


CASES["explicit_mesh"] = explicit_mesh


def _fields(run: Path) -> dict[str, np.ndarray]:
    """The last frame's displacement and damage, in global particle order."""
    frame = sorted((run / "vtk").glob("frame_?????.*"))[-1]
    if frame.suffix == ".vtu":
        mesh = meshio.read(frame)
        return {k: mesh.point_data[k] for k in ("displacement", "damage")}
    out = {}
    for piece in sorted((run / "vtk").glob(f"{frame.stem}_*.vtu")):
        mesh = meshio.read(piece)
        ids = mesh.point_data["global_id"].astype(np.int64)
        for k in ("displacement", "damage"):
            arr = mesh.point_data[k]
            out.setdefault(k, {})[tuple(ids)] = arr
    joined = {}
    for k, parts in out.items():
        n = sum(len(ids) for ids in parts)
        full = np.full((n, *next(iter(parts.values())).shape[1:]), np.nan)
        for ids, arr in parts.items():
            full[list(ids)] = arr
        joined[k] = full
    return joined


FLAGSHIP = str(Path(ROOT) / "examples" / "cantilever_elastic.yaml")
FLAGSHIP_SETS = ["discretization.dx=0.01", "solver.type=adr"]


def static_case() -> dict:
    data = notched_bar({"type": "static"})
    data["name"] = "static"
    return data


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Every case once serially (in this process) and once on 2 ranks, all in one launch;
    then the explicit 2D case again with a checkpoint at step 200, resumed from it, and the
    static solver without PETSc, refused."""
    root = tmp_path_factory.mktemp("mpi")
    cmds = []
    for name, make in CASES.items():
        data = make()
        path = root / f"{name}.yaml"
        path.write_text(yaml.safe_dump(data))
        run_case(from_mapping(data), root / name / "serial")
        cmds.append(["run", str(path), "--out", str(root / name / "mpi"), "--quiet"])
    data = explicit_2d()
    data["run"] = {"checkpoint_every": 200}  # at step 200 of 300
    path = root / "checkpointed.yaml"
    path.write_text(yaml.safe_dump(data))
    cmds.append(["run", str(path), "--out", str(root / "checkpointed"), "--quiet"])
    cmds.append(["resume", str(root / "checkpointed"), "--quiet"])
    # the flagship example with ADR: its tip force sits on one rank only
    run_case(load_case(FLAGSHIP, FLAGSHIP_SETS), root / "flagship" / "serial")
    sets = [a for s in FLAGSHIP_SETS for a in ("--set", s)]
    cmds.append(["run", FLAGSHIP, *sets, "--out", str(root / "flagship" / "mpi"), "--quiet"])
    path = root / "explicit_2d_lps.yaml"  # written above
    cmds.append(["weighted-volume", str(path), str(root / "weighted_volume")])
    path = root / "static.yaml"
    path.write_text(yaml.safe_dump(static_case()))
    cmds.append(["run", str(path), "--out", str(root / "static"), "--quiet"])
    args = [a for cmd in cmds for a in [*cmd, "--"]]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    out = subprocess.run(
        [MPIEXEC, "-n", str(RANKS), sys.executable, DRIVER, *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    codes = json.loads(out.stdout.strip().splitlines()[-1])["codes"]
    return root, codes, out.stderr


def _summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


@pytest.mark.parametrize("name", list(CASES))
def test_fields_are_bitwise_those_of_the_serial_run(runs, name):
    runs, codes, _ = runs
    assert codes[: len(CASES)] == [0] * len(CASES)
    serial, mpi = _fields(runs / name / "serial"), _fields(runs / name / "mpi")
    for key in ("displacement", "damage"):
        assert np.array_equal(serial[key], mpi[key]), key
    s, p = _summary(runs / name / "serial"), _summary(runs / name / "mpi")
    assert s["broken_bonds"] == p["broken_bonds"] > 0
    assert p["parallel"]["ranks"] == RANKS
    assert s["steps"] == p["steps"]


def _history(run: Path) -> dict[str, np.ndarray]:
    lines = (run / "history.csv").read_text().splitlines()
    head = lines[0].split(",")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return {k: rows[:, a] for a, k in enumerate(head)}


def test_gauges_read_the_whole_body_on_two_ranks(runs):
    # a distance gauge's two particles and the crack tip's maximum: the serial bits; a force
    # gauge adds per-rank partial sums, as the reactions do: round-off of the sum's order
    runs, codes, _ = runs
    serial, mpi = _history(runs / "explicit_2d" / "serial"), _history(runs / "explicit_2d" / "mpi")
    for key in ("gauge:mouth", "gauge:tip"):
        assert np.array_equal(serial[key], mpi[key]), key
    assert serial["gauge:tip"][-1] > 0.0 and serial["gauge:mouth"][-1] > 0.0  # it cracked
    assert np.allclose(serial["gauge:section_x"], mpi["gauge:section_x"], rtol=1e-12, atol=0.0)


def test_impactors_and_gauges_on_two_ranks_have_the_serial_bits(runs):
    # the indenters' forces are exact sums (perifrac.kernels.sums), so their motion, the
    # work and every field are the serial bits
    runs, codes, _ = runs
    run = runs / "explicit_2d_impactors"
    serial, mpi = _history(run / "serial"), _history(run / "mpi")
    cols = [k for k in serial if k.startswith("impactor:")]
    assert len(cols) == 2 * (3 * 2 + 1)
    for key in [*cols, "gauge:mouth", "gauge:tip"]:
        assert np.array_equal(serial[key], mpi[key]), key
    assert serial["impactor:ball:fy"].max() > 0.0 and serial["impactor:punch:fy"].min() < 0.0


@pytest.mark.parametrize("name", ["damped_search", "adr_search", "adr_search_lps"])
def test_critical_load_is_identical(runs, name):
    runs = runs[0]
    s = _summary(runs / name / "serial")["critical_load"]
    p = _summary(runs / name / "mpi")["critical_load"]
    assert s["value"] is not None
    for key in ("value", "last_stable", "first_damage", "max_new_broken", "failure_rule"):
        assert s[key] == p[key], key


def test_lps_weighted_volume_on_two_ranks_is_the_serial_one(runs):
    # every row of a piece, owned and ghost (whose m comes through the halo): the serial bits
    root, codes, _ = runs
    assert codes[len(CASES) + 3] == 0
    serial = build_model(from_mapping(CASES["explicit_2d_lps"]())).material.m_inv
    for rank in range(RANKS):
        piece = np.load(root / f"weighted_volume_rank{rank}.npz")
        assert np.array_equal(piece["m_inv"], serial[piece["ids"]])


def test_checkpoints_per_rank_resume_on_the_same_ranks(runs):
    root, codes, _ = runs
    assert codes[len(CASES) : len(CASES) + 2] == [0, 0]
    held = sorted(p.name for p in (root / "checkpointed").glob("checkpoint*.npz"))
    assert held == [f"checkpoint_rank{r:04d}_of_{RANKS:04d}.npz" for r in range(RANKS)]
    serial, resumed = _fields(root / "explicit_2d" / "serial"), _fields(root / "checkpointed")
    for key in ("displacement", "damage"):
        assert np.array_equal(serial[key], resumed[key]), key
    assert _summary(root / "checkpointed")["steps"] == 300


def test_the_flagship_example_runs_on_two_ranks_as_in_one(runs):
    root, codes, _ = runs
    assert codes[len(CASES) + 2] == 0
    serial, mpi = _fields(root / "flagship" / "serial"), _fields(root / "flagship" / "mpi")
    assert np.array_equal(serial["displacement"], mpi["displacement"])
    s, p = _summary(root / "flagship" / "serial"), _summary(root / "flagship" / "mpi")
    assert s["compare"][0]["ours"] == p["compare"][0]["ours"]
    assert s["compare"][0]["reference"] == p["compare"][0]["reference"]


def test_static_without_petsc_is_refused_on_several_ranks(runs):
    # on several ranks the static solver solves through PETSc (tests/parallel/
    # test_mpi_static.py): a case that names another linear solver (auto) is refused
    root, codes, stderr = runs
    assert codes[-1] == 2  # bad input
    lines = [ln for ln in stderr.splitlines() if "solver.linear_solver" in ln]
    assert len(lines) == 1, stderr  # one line, from rank 0
    assert "petsc" in lines[0] and "MPI" in lines[0]
    assert not (root / "static").exists()


def test_info_prints_the_whole_bodys_s0_on_two_ranks(tmp_path):
    """The weak block lies on rank 1 alone: rank 0, which prints, reports the smallest s0 of
    the whole body as the serial run does (issue 33: it had printed its own, 0.001)."""
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(blocks_one_rank(ADR)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    lines = {}
    for n in (1, RANKS):
        out = subprocess.run(
            [MPIEXEC, "-n", str(n), sys.executable, DRIVER, "info", str(path)],
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
        )
        assert out.returncode == 0, out.stderr
        lines[n] = [ln for ln in out.stdout.splitlines() if ln.startswith("s0 ")]
    assert lines[1] == lines[RANKS] and len(lines[1]) == 1
    assert "0.00025" in lines[1][0]  # the weak block's s0, as the case gives it


def test_a_serial_run_never_imports_mpi4py(tmp_path):
    argv = ["run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o"), "--quiet"]
    code = (
        f"import sys; from perifrac.cli import main; main({argv!r}); "
        "assert 'mpi4py' not in sys.modules, 'mpi4py imported'"
    )
    data = explicit_2d()
    data["solver"]["steps"] = 5
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    env = {k: v for k, v in os.environ.items() if k not in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE")}
    env["PYTHONPATH"] = os.pathsep.join([SRC, ROOT])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize(
    "error", ["RuntimeError('boom on one rank')", "CaseError('k', 1, 'boom')"]
)
def test_a_failure_on_one_rank_stops_every_rank_and_is_printed_once(tmp_path, error):
    """Rank 1 alone raises inside the solve while rank 0 waits in a collective: the run must
    end on every rank (no hang), with the message printed once, by the rank that failed."""
    data = explicit_2d()
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    argv = ["run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o"), "--quiet"]
    code = (
        "import perifrac.run.driver as run; from perifrac.cli import main\n"
        "from perifrac.errors import CaseError\n"
        "from perifrac.parallel.comm import world\n"
        "real = run.solve\n"
        "def solve(model, state, recorder):\n"
        f"    if world().rank == 1: raise {error}\n"
        "    return real(model, state, recorder)\n"
        "run.solve = solve\n"
        f"raise SystemExit(main({argv!r}))\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    out = subprocess.run(
        [MPIEXEC, "-n", str(RANKS), sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,  # a hang would run until this
    )
    assert out.returncode != 0
    assert out.stderr.count("boom") == 1, out.stderr
    assert "rank 1 of 2" in out.stderr
