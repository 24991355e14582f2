"""Hostile input on the newer surfaces (issue 33): mesh files, point files, impactors, gauges
and checkpoint metadata, generated and mutated (property-based). Every generated case ends
in a run or a resume that completes, or in exit status 2 with one line naming a key; never a
traceback, never a hang (each case runs under a wall-clock alarm), and a refused run writes
nothing."""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import signal
import tempfile
import warnings
from pathlib import Path

import meshio
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from perifrac.cli import main
from perifrac.errors import MAX_PROBLEMS
from tests.robustness.test_checkpoint import _patch_safe_points
from tests.robustness.test_hostile import NASTY_VALUES

#: a case that takes longer than this is taken for a hang, s (the slowest valid case here,
#: a 3-step explicit run of 200 particles with impactors, takes well under 1 s once compiled;
#: Numba's first compilation of a path took up to 90 s on this 2-core machine)
HANG_S = 240

#: the body of every generated case: a 40 x 20 mm plate of 2 mm particles (200 of them)
SIZE = (0.04, 0.02)
DX = 0.002

MATERIAL = {
    "youngs_modulus": 22.0e9,
    "density": 2400.0,
    "critical_stretch": {"source": "value", "value": 1.0e-3},
}
BOX = {
    "name": "plate",
    "geometry": {"size": list(SIZE)},
    "discretization": {"dx": DX, "horizon_factor": 3},
    "material": MATERIAL,
    "sets": {"left": {"boundary": "left"}, "right": {"boundary": "right"}},
    "boundary_conditions": [
        {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0},
        {"type": "displacement", "set": "right", "ux": 1.0e-5, "uy": 0.0},
    ],
    "solver": {"type": "explicit", "steps": 3},
    "output": {"vtk": False, "plots": False},
}

#: test_hostile.py's values, and a zero vector, a huge velocity, a point inside the plate and
#: gauge names whose columns collide with others'
NASTY = st.sampled_from([*NASTY_VALUES, [0.0, 0.0], [1e9, 0.0], [0.02, 0.01], "f", "f_x"])


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang(f"a generated case ran past {HANG_S} s")


TRIED: dict[str, dict[str, int]] = {}


def _count(surface: str, outcome: str) -> None:
    TRIED.setdefault(surface, {"ran": 0, "refused": 0})[outcome] += 1


def _cli(argv: list[str]) -> tuple[int, list[str]]:
    """``perifrac ARGV`` in this process under the hang alarm: (exit status, stderr lines)."""
    err = io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        with (
            warnings.catch_warnings(record=True) as caught,
            contextlib.redirect_stderr(err),
            contextlib.redirect_stdout(io.StringIO()),
        ):
            warnings.simplefilter("always")
            rc = main(argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    # numpy's RuntimeWarnings (overflow, invalid value) would print a block of text before
    # the one-line error: an input that reaches them was not checked
    numeric = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert not numeric, (argv, numeric)
    return rc, err.getvalue().splitlines()


def _clean(rc: int, lines: list[str], surface: str, out: Path | None = None) -> None:
    """A completed command, or exit status 2 and one line per problem, each naming a key
    (a mutation may make several problems: issue 32), last on stderr; nothing written."""
    text = "\n".join(lines)
    if rc == 0:
        _count(surface, "ran")
        return
    assert rc == 2, text
    _count(surface, "refused")
    errors = [ln for ln in lines if ln.startswith("perifrac: error: ")]
    assert 1 <= len(errors) <= MAX_PROBLEMS + 1 and lines[-len(errors) :] == errors, text
    for line in errors:
        key = line.removeprefix("perifrac: error: ").split(":")[0]
        assert key and " " not in key.strip(), line  # a key, not prose
    if out is not None:
        assert not out.exists() or not any(out.iterdir()), text


def _run(data: dict, tmp: Path, surface: str) -> None:
    case = tmp / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp / "run"
    rc, lines = _cli(["run", str(case), "--out", str(out), "--quiet"])
    _clean(rc, lines, surface, out)
    if rc == 0:
        assert (out / "summary.json").is_file()


# --- meshes -------------------------------------------------------------------------------


def _grid_mesh() -> tuple[np.ndarray, np.ndarray]:
    """The plate as triangles of a 4 mm grid: nodes (n, 3) and cells (m, 3)."""
    h = 2 * DX
    nx, ny = round(SIZE[0] / h), round(SIZE[1] / h)
    ij = np.stack(np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij"), -1)
    nodes = np.zeros(((nx + 1) * (ny + 1), 3))
    nodes[:, :2] = ij.reshape(-1, 2) * h
    cells = []
    for i in range(nx):
        for j in range(ny):
            a, b = i * (ny + 1) + j, (i + 1) * (ny + 1) + j
            cells += [[a, b, b + 1], [a, b + 1, a + 1]]
    return nodes, np.array(cells, dtype=np.int64)


MESH_OPS = [
    "none",
    "node_value",
    "cell_index",
    "duplicate_cell",
    "overlap",
    "tilt",
    "collinear",
    "no_cells",
    "far_node",
    "truncate",
    "garbage",
]


@st.composite
def mesh_cases(draw):
    nodes, cells = _grid_mesh()
    ops = draw(st.lists(st.sampled_from(MESH_OPS), min_size=1, max_size=3))
    raw = None
    for op in ops:
        if not cells.size and op in ("cell_index", "duplicate_cell", "overlap", "collinear"):
            continue
        if op == "node_value":
            i = draw(st.integers(0, nodes.shape[0] - 1))
            a = draw(st.integers(0, 2))
            nodes[i, a] = draw(st.sampled_from([math.nan, math.inf, 1e200, -1e200, 1e-300, 0.5]))
        elif op == "cell_index":
            k = draw(st.integers(0, cells.shape[0] - 1))
            a = draw(st.integers(0, 2))
            n = nodes.shape[0]
            cells[k, a] = draw(st.sampled_from([-1, -n, n, n + 100, cells[k, (a + 1) % 3]]))
        elif op == "duplicate_cell":
            cells = np.concatenate([cells, cells[: draw(st.integers(1, 4))]])
        elif op == "overlap":  # the first squares' other diagonal: a second cover of them
            extra = [[c[0], c[1], c[2]] for c in cells[: draw(st.integers(1, 4))]]
            cells = np.concatenate([cells, np.array(extra)[:, [0, 2, 1]]])
        elif op == "tilt":
            nodes[:, 2] = draw(st.sampled_from([0.1, 1e-3, 1e-9])) * nodes[:, 0]
        elif op == "collinear":
            k = draw(st.integers(0, cells.shape[0] - 1))
            cells[k, 2] = cells[k, 1]
        elif op == "no_cells":
            cells = cells[:0]
        elif op == "far_node":
            nodes = np.concatenate([nodes, [[1e3, 1e3, 0.0]]])
        elif op in ("truncate", "garbage"):
            raw = op
    data = copy.deepcopy(BOX)
    data["geometry"] = {"mesh": "plate.vtu"}
    data["discretization"] = {"dx": DX, "horizon_factor": 3}
    data["material"] = dict(MATERIAL, partial_volume="paper-reference")
    fmt = draw(st.sampled_from(["vtu", "msh"]))
    return data, nodes, cells, raw, fmt


def _write_mesh(tmp: Path, nodes, cells, raw, fmt: str) -> str:
    name = f"plate.{fmt}"
    path = tmp / name
    blocks = [("triangle", cells)] if cells.size else [("triangle", cells.reshape(0, 3))]
    mesh = meshio.Mesh(nodes, blocks)
    if fmt == "vtu":
        mesh.write(str(path), file_format="vtu", binary=False)
    else:
        mesh.write(str(path), file_format="gmsh22", binary=False)
    if raw == "truncate":
        text = path.read_bytes()
        path.write_bytes(text[: len(text) // 2])
    elif raw == "garbage":
        path.write_bytes(b"\x00\xffnot a mesh\n" * 10)
    return name


@settings(
    max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(mesh_cases())
def test_mesh_files_run_or_fail_cleanly(case):
    data, nodes, cells, raw, fmt = case
    with tempfile.TemporaryDirectory() as tmp:
        data["geometry"]["mesh"] = _write_mesh(Path(tmp), nodes, cells, raw, fmt)
        _run(data, Path(tmp), "meshes")


# --- point files --------------------------------------------------------------------------


def _grid_points() -> list[list[str]]:
    """The plate's particles as rows of text: x, y, volume."""
    xs = (np.arange(round(SIZE[0] / DX)) + 0.5) * DX
    ys = (np.arange(round(SIZE[1] / DX)) + 0.5) * DX
    return [[repr(float(x)), repr(float(y)), repr(DX * DX)] for x in xs for y in ys]


POINT_OPS = [
    "none",
    "value",
    "empty_field",
    "extra_column",
    "header",
    "duplicate_row",
    "near_row",
    "far_row",
    "drop_all",
    "one_row",
    "text",
    "bom",
    "block",
]


@st.composite
def point_cases(draw):
    rows = _grid_points()
    header: list[str] | None = None
    ops = draw(st.lists(st.sampled_from(POINT_OPS), min_size=1, max_size=3))
    prefix = ""
    for op in ops:
        if not rows and op not in ("header", "bom", "drop_all"):
            continue
        k = draw(st.integers(0, max(len(rows) - 1, 0)))
        if op == "value":
            a = draw(st.integers(0, 2))
            rows[k][a] = draw(
                st.sampled_from(["nan", "inf", "-inf", "1e300", "1e-300", "0", "-4e-6", "1e200"])
            )
        elif op == "empty_field":
            rows[k][draw(st.integers(0, 2))] = ""
        elif op == "extra_column":
            rows[k].append("7")
        elif op == "header":
            header = draw(
                st.sampled_from(
                    [["x", "y", "volume"], ["x", "x", "y", "volume"], ["y", "x", "volume"],
                     ["x", "y"], ["x", "y", "volume", "block"], ["a", "b", "c"]]
                )
            )  # fmt: skip
        elif op == "duplicate_row":
            rows.append(list(rows[k]))
        elif op == "near_row":
            x, y, v = rows[k][:3]
            with contextlib.suppress(ValueError):
                rows.append([repr(float(x) + 1.4e-10), y, v])
        elif op == "far_row":
            rows.append(["10.0", "10.0", repr(DX * DX)])
        elif op == "drop_all":
            rows = []
        elif op == "one_row":
            rows = rows[:1]
        elif op == "text":
            rows[k][draw(st.integers(0, 2))] = "abc"
        elif op == "bom":
            prefix = "\ufeff"
        elif op == "block":
            for r in rows:
                r[3:] = [draw(st.sampled_from(["1", "2", "1.5", "-1", "x"]))]
    sep = draw(st.sampled_from([",", " ", "\t"]))
    lines = ([sep.join(header)] if header else []) + [sep.join(r) for r in rows]
    data = copy.deepcopy(BOX)
    data["geometry"] = {"points": "plate.txt"}
    data["material"] = dict(MATERIAL, partial_volume="paper-reference")
    return data, prefix + "\n".join(lines) + "\n"


@settings(
    max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(point_cases())
def test_point_files_run_or_fail_cleanly(case):
    data, text = case
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "plate.txt").write_text(text)
        _run(data, Path(tmp), "point files")


# --- impactors and gauges -----------------------------------------------------------------

IMPACTORS = [
    {"name": "ball", "shape": "circle", "center": [0.02, 0.025], "radius": 0.004,
     "velocity": [0.0, -5.0]},
    {"name": "punch", "shape": "punch", "center": [0.01, -0.001], "radius": 0.003,
     "normal": [0.0, 1.0], "velocity": [0.0, 10.0], "mass": 0.02},
]  # fmt: skip
GAUGES = [
    {"name": "mouth", "type": "distance", "points": [[0.019, 0.019], [0.021, 0.019]]},
    {"name": "f", "type": "force", "set": "left"},
    {"name": "cut", "type": "force", "plane": {"point": [0.02, 0.0], "normal": [1.0, 0.0]}},
    {"name": "tip", "type": "crack_tip", "direction": [0.0, -1.0], "from": [0.02, 0.02]},
]
PLAUSIBLE_BAD = st.sampled_from(
    [
        [0.0, -1e9],  # a velocity that tunnels
        [0.02, 0.01],  # a centre inside the plate
        1e-300,  # a mass
        1e300,
        [0.0, 0.0],  # a zero normal or direction
        "f_x",  # a gauge name whose column collides
        "left",
        "void",
        [[0.0, 0.0], [0.0, 0.0]],
        [[5.0, 5.0], [6.0, 6.0]],
    ]
)


def _leaves(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, (*prefix, k))
    elif isinstance(node, list) and node and isinstance(node[0], (dict, list)):
        for i, v in enumerate(node):
            yield from _leaves(v, (*prefix, i))
    yield prefix


@st.composite
def device_cases(draw):
    data = copy.deepcopy(BOX)
    data["solver"] = {"type": "explicit", "steps": 3}
    key = draw(st.sampled_from(["impactors", "gauges"]))
    data[key] = copy.deepcopy(IMPACTORS if key == "impactors" else GAUGES)
    paths = [p for p in _leaves(data[key]) if p]
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(paths))
        parent = data[key]
        try:
            for p in path[:-1]:
                parent = parent[p]
            parent[path[-1]]  # noqa: B018 - an earlier mutation may have removed it
        except (KeyError, IndexError, TypeError):
            continue
        op = draw(st.sampled_from(["nasty", "plausible", "delete", "copy"]))
        if op == "nasty":
            parent[path[-1]] = draw(NASTY)
        elif op == "plausible":
            parent[path[-1]] = draw(PLAUSIBLE_BAD)
        elif op == "delete":
            del parent[path[-1]]
        elif op == "copy" and isinstance(data[key], list) and data[key]:
            data[key].append(copy.deepcopy(data[key][0]))
    return data


@settings(
    max_examples=160, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(device_cases())
def test_impactors_and_gauges_run_or_fail_cleanly(data):
    with tempfile.TemporaryDirectory() as tmp:
        _run(data, Path(tmp), "impactors and gauges")


# --- checkpoint metadata ------------------------------------------------------------------


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """An explicit run of the plate interrupted at its 10th safe point, as SIGINT leaves it:
    its run directory with the checkpoint."""
    import perifrac.run as run_module
    from perifrac.case import from_mapping
    from perifrac.errors import Interrupted

    root = tmp_path_factory.mktemp("ckpt")
    data = copy.deepcopy(BOX)
    data["solver"] = {"type": "explicit", "steps": 40}
    data["output"] = {"vtk_frames": 3, "plots": False}
    with pytest.MonkeyPatch.context() as mp:
        _patch_safe_points(mp, 10)
        with pytest.raises(Interrupted):
            run_module.run_case(from_mapping(data), root / "run")
    return root / "run"


def _read_meta(path: Path) -> tuple[dict, dict]:
    """A checkpoint's arrays and its meta record (perifrac.output.checkpoint's format)."""
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files if k != "meta"}
        meta = json.loads(str(z["meta"][()]))
    return arrays, meta


def _write_meta(path: Path, arrays: dict, meta: dict) -> None:
    with open(path, "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta)), **arrays)


@st.composite
def meta_mutations(draw):
    return [
        (draw(st.integers(0, 10**6)), draw(st.sampled_from(["nasty", "delete", "scale"])),
         draw(NASTY), draw(st.sampled_from([-1, 0, 1e15, 0.5, 2])))
        for _ in range(draw(st.integers(1, 3)))
    ]  # fmt: skip


def _meta_leaves(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _meta_leaves(v, (*prefix, k))
    elif isinstance(node, list) and len(node) <= 8:
        for i, v in enumerate(node):
            yield from _meta_leaves(v, (*prefix, i))


@settings(
    max_examples=100, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(meta_mutations())
def test_tampered_checkpoint_meta_resumes_or_fails_cleanly(checkpointed, mutations):
    import shutil

    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        shutil.copytree(checkpointed, run)
        path = run / "checkpoint.npz"
        arrays, meta = _read_meta(path)
        paths = [p for p in _meta_leaves(meta) if p]
        for pick, op, value, factor in mutations:
            where = paths[pick % len(paths)]
            parent = meta
            try:
                for p in where[:-1]:
                    parent = parent[p]
                old = parent[where[-1]]
            except (KeyError, IndexError, TypeError):
                continue
            if op == "nasty":
                parent[where[-1]] = value
            elif op == "delete":
                del parent[where[-1]]
            elif isinstance(old, (int, float)) and not isinstance(old, bool):
                parent[where[-1]] = old * factor
        _write_meta(path, arrays, meta)
        rc, lines = _cli(["resume", str(run), "--quiet"])
        _clean(rc, lines, "checkpoint meta")


@pytest.fixture(autouse=True, scope="module")
def _report_counts():
    mp = pytest.MonkeyPatch()
    mp.setenv("PERIFRAC_MAX_WORK", "1e8")  # no mutated count hangs the suite
    yield
    mp.undo()
    total = sum(sum(v.values()) for v in TRIED.values())
    parts = ", ".join(f"{k}: {v['ran']} ran, {v['refused']} refused" for k, v in TRIED.items())
    print(f"\nhostile surfaces: {total} cases ({parts})")
