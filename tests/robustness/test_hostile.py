"""Hostile and broken case files (property-based): every mutation of a valid case ends in a
valid run or in exit status 2 with one line naming a key; never a traceback, never a hang."""

import contextlib
import copy
import io
import math
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from perifrac.cli import main
from perifrac.errors import MAX_PROBLEMS

BASE = {
    "name": "tiny",
    "geometry": {
        "size": [0.2, 0.04],
        "cracks": [{"points": [[0.1, 0.0], [0.1, 0.02]]}],
        "holes": [{"center": [0.05, 0.02], "radius": 0.01}],
    },
    "discretization": {"dx": 0.01, "horizon_factor": 3},
    "material": {
        "youngs_modulus": 22.0e9,
        "density": 2400.0,
        "fracture_energy": 110.0,
        "critical_stretch": {"source": "energy"},
    },
    "sets": {
        "left": {"boundary": "left"},
        "tip": {"near": {"point": [0.2, 0.02], "radius": 0.02}},
    },
    "boundary_conditions": [
        {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0},
        {"type": "force", "set": "tip", "total": [0.0, -100.0]},
    ],
    "probes": [{"name": "tip", "point": [0.2, 0.02]}],
    "solver": {"type": "explicit", "steps": 5},
    "output": {"vtk": False, "plots": False},
}

# the same body under the static solver's critical-load search, so its keys are mutated too
BASE_SEARCH = copy.deepcopy(BASE)
BASE_SEARCH["material"] = {
    "youngs_modulus": 22.0e9,
    "density": 2400.0,
    "tensile_strength": 1.6e6,
    "critical_stretch": {"source": "strength"},
}
BASE_SEARCH["solver"] = {
    "type": "static",
    "beta": 1e-6,
    "linear_solver": "splu",
    "load_control": {"coarse": 10.0, "fine": 5.0, "max": 60.0},
}
BASES = (BASE, BASE_SEARCH)

#: the values a mutation puts in place of a key's (tests/robustness/test_hostile_surfaces.py
#: adds its own)
NASTY_VALUES = [
    "abc",
    "",
    [],
    {},
    True,
    None,
    -1,
    0,
    0.0,
    -0.0,
    1e300,
    -1e300,
    1e-300,
    math.nan,
    math.inf,
    -math.inf,
    10**30,
    [1.0],
    [1.0, 2.0, 3.0, 4.0],
    {"x": 1},
    "1e3",
    "nan",
    3,
]
NASTY = st.sampled_from(NASTY_VALUES)


def _paths(node, prefix=()):
    """Every path into the case, to mappings, lists and leaves alike."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


ALL_PATHS = [[p for p in _paths(base) if p] for base in BASES]


def _get(node, path):
    for p in path:
        node = node[p]
    return node


@st.composite
def mutated(draw):
    which = draw(st.sampled_from([0, 1]))
    data = copy.deepcopy(BASES[which])
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS[which]))
        try:
            parent = _get(data, path[:-1])
            parent[path[-1]]  # noqa: B018 - the path may have gone in an earlier mutation
        except (KeyError, IndexError, TypeError):
            continue
        op = draw(st.sampled_from(["replace", "delete", "unknown", "scale"]))
        if op == "replace":
            parent[path[-1]] = draw(NASTY)
        elif op == "delete":
            del parent[path[-1]]
        elif op == "unknown" and isinstance(parent, dict):
            parent["bogus_" + draw(st.text("abcxyz", min_size=1, max_size=4))] = 1
        elif op == "scale":
            value = parent[path[-1]]
            factor = draw(st.sampled_from([-1.0, 0.0, 1e-9, 1e9, 0.5, 2.0]))
            if isinstance(value, bool):
                continue
            if isinstance(value, (int, float)):
                parent[path[-1]] = value * factor
            elif isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
                parent[path[-1]] = [v * factor for v in value]
    extra = draw(st.sampled_from(["none", "empty_set", "same_crack", "flat", "one_cell"]))
    if extra == "empty_set" and isinstance(data.get("sets"), dict):
        data["sets"]["void"] = {"box": {"lower": [5.0, 5.0], "upper": [6.0, 6.0]}}
    elif extra == "same_crack" and isinstance(data.get("geometry"), dict):
        cracks = data["geometry"].get("cracks")
        if isinstance(cracks, list) and cracks:
            cracks.append(copy.deepcopy(cracks[0]))  # overlapping pre-cracks
    elif extra == "flat" and isinstance(data.get("geometry"), dict):
        data["geometry"]["size"] = [0.2, 0.0]
    elif extra == "one_cell" and isinstance(data.get("geometry"), dict):
        data["geometry"]["size"] = [0.01, 0.01]
    return data


TRIED = {"n": 0, "valid": 0, "refused": 0}


@settings(
    max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(mutated())
def test_mutated_cases_run_or_fail_cleanly(data):
    TRIED["n"] += 1
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "case.yaml"
        case.write_text(yaml.safe_dump(data))
        out = Path(tmp) / "run"
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["run", str(case), "--out", str(out), "--quiet"])
        lines = err.getvalue().splitlines()
        if rc == 0:
            TRIED["valid"] += 1
            assert (out / "summary.json").exists()
            return
        assert rc == 2, err.getvalue()
        TRIED["refused"] += 1
        # one line per problem (issue 32): a mutation may make several, each names its key
        assert 1 <= len(lines) <= MAX_PROBLEMS + 1, err.getvalue()
        for line in lines:
            assert line.startswith("perifrac: error: "), line
            key = line.removeprefix("perifrac: error: ").split(":")[0]
            assert key and " " not in key.strip(), line  # a key, not prose
        assert not out.exists()


@pytest.fixture(autouse=True, scope="module")
def _report_counts(request):
    # a bound on explicit work keeps any mutated step count from hanging the suite
    mp = pytest.MonkeyPatch()
    mp.setenv("PERIFRAC_MAX_WORK", "1e8")
    yield
    mp.undo()
    print(
        f"\nhostile cases tried: {TRIED['n']} ({TRIED['valid']} valid runs, "
        f"{TRIED['refused']} refused with exit status 2)"
    )


def test_unsafe_yaml_tags_are_refused(tmp_path, capsys):
    case = tmp_path / "evil.yaml"
    case.write_text("name: !!python/object/apply:os.system ['echo pwned']\n")
    rc = main(["run", str(case), "--out", str(tmp_path / "run"), "--quiet"])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("perifrac: error: case")
