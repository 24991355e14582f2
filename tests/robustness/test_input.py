"""Hostile and careless case input (issue 19, items 11, 13-15, 19, 20, 25): each refusal is
one line with exit status 2 that writes nothing, and nothing hangs or amplifies."""

from __future__ import annotations

import os
import threading
import time
import tracemalloc
import warnings
from pathlib import Path

import pytest
import yaml

from perifrac.case import MAX_BYTES, from_mapping, load_case, read_yaml
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.errors import MAX_SHOWN, CaseError, CaseWarning
from perifrac.run import prepare
from perifrac.schema import Case
from tests.conftest import plate_case
from tests.robustness.conftest import DAMPED, SEARCH_FORCE, notched_bar, pulled_bar

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CANTILEVER = EXAMPLES / "cantilever_elastic.yaml"
#: the cantilever at a coarse grid (2000 particles), so that validate builds it in a blink
COARSE = "discretization.dx=0.01"


def _cli(capsys, *args):
    rc = main([str(a) for a in args])
    return rc, capsys.readouterr().err.strip().splitlines()


def _write(tmp_path, text: str, name: str = "case.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _refused(capsys, *args, key: str) -> str:
    """Run the CLI, assert one error line naming ``key`` and exit status 2; the line."""
    rc, err = _cli(capsys, *args)
    assert rc == EXIT_BAD_INPUT, err
    assert len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {key}"), err[0]
    return err[0]


# -- item 11: duplicate keys and strict types -----------------------------------------------


def test_duplicate_key_is_refused_naming_key_and_both_lines(tmp_path, capsys):
    text = CANTILEVER.read_text().replace("  dx: 0.001", "  dx: 0.001\n  dx: 0.01", 1)
    lines = text.splitlines()
    first = next(i for i, s in enumerate(lines) if s.startswith("  dx:")) + 1
    line = _refused(capsys, "validate", _write(tmp_path, text), key="discretization.dx")
    assert f"lines {first} and {first + 1}" in line


@pytest.mark.parametrize(
    ("assignment", "key"),
    [
        ("discretization.dx=true", "discretization.dx"),
        ("solver.increments='2'", "solver.increments"),
    ],
)
def test_strict_types_refuse_bools_and_strings(capsys, assignment, key):
    line = _refused(capsys, "validate", CANTILEVER, "--set", COARSE, "--set", assignment, key=key)
    assert "valid" in line  # "input should be a valid number / integer"


def test_strict_types_keep_ints_for_floats_and_set_values():
    data = plate_case(discretization={"dx": 1, "horizon_factor": 3}, geometry={"size": [40, 20]})
    assert from_mapping(data).discretization.dx == 1.0
    case = load_case(CANTILEVER, [COARSE, "solver.increments=2", "output.vtk=false"])
    assert case.solver.increments == 2 and case.output.vtk is False


# -- item 13: tracebacks that become one line ------------------------------------------------


@pytest.mark.parametrize("depth", [100, 5000])  # Python's recursion limit is 1000 frames
def test_deep_nesting_is_one_line(tmp_path, capsys, depth):
    path = _write(tmp_path, "name: " + "[" * depth + "]" * depth + "\n")
    line = _refused(capsys, "validate", path, key="case")
    # libyaml refuses 1000 levels itself, as a parse error; fewer meet perifrac's bound
    assert "nests deeper than" in line if depth < 1000 else "YAML" in line


def test_huge_integer_is_one_line(tmp_path, capsys):
    digits = "9" * 5000  # above Python's 4300-digit limit of int()
    path = _write(tmp_path, CANTILEVER.read_text() + f"run:\n  checkpoint_every: {digits}\n")
    line = _refused(capsys, "validate", path, key="run.checkpoint_every")
    assert "at most" in line and len(line) < 300


@pytest.mark.parametrize(
    "assignment", ["geometry.size=[1e300, 1e300]", "discretization.dx=1e-300"]
)
def test_overflowing_size_is_refused_by_the_size_guard(capsys, assignment):
    line = _refused(capsys, "validate", CANTILEVER, "--set", assignment, key="discretization.dx")
    assert "bond entries" in line


@pytest.mark.parametrize("solver", ["damped", "adr", "static"])
def test_tiny_dt_is_refused_before_anything_is_written(tmp_path, capsys, solver):
    out = tmp_path / "run"
    args = ["run", CANTILEVER, "--set", COARSE, "--set", f"solver.type={solver}"]
    line = _refused(capsys, *args, "--set", "solver.dt=1e-300", "--out", out, key="solver.dt")
    assert "stable time step" in line
    assert not out.exists()


@pytest.mark.parametrize("value", ["abc", "nan", "-1", "inf"])
def test_bad_max_work_is_one_line(tmp_path, capsys, monkeypatch, value):
    monkeypatch.setenv("PERIFRAC_MAX_WORK", value)
    out = tmp_path / "run"
    args = ["run", CANTILEVER, "--set", COARSE, "--out", out, "--quiet"]
    _refused(capsys, *args, key="PERIFRAC_MAX_WORK")
    assert not out.exists()


# -- item 14: hangs and amplification --------------------------------------------------------


def _returns_within(seconds: float, fn, *args):
    """What ``fn(*args)`` returned or raised, failing if it takes over ``seconds``."""
    box: dict = {}

    def call():
        try:
            box["value"] = fn(*args)
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            box["error"] = exc

    worker = threading.Thread(target=call, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), f"{fn.__name__}{args} still running after {seconds} s"
    return box


@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
def test_only_regular_files_are_read(tmp_path, kind):
    path = {"device": Path("/dev/urandom"), "directory": tmp_path}.get(kind, tmp_path / "p")
    if kind == "fifo":
        os.mkfifo(path)  # nobody writes: a blocking open or read would wait for ever
    box = _returns_within(5.0, read_yaml, path)
    assert isinstance(box.get("error"), CaseError), box
    assert "regular file" in str(box["error"])


def test_oversized_file_is_refused_unread(tmp_path):
    path = tmp_path / "big.yaml"
    with open(path, "wb") as f:
        f.truncate(MAX_BYTES + 1)  # sparse: no time spent writing it
    with pytest.raises(CaseError, match="at most 10 MB"):
        read_yaml(path)


def test_alias_bomb_is_refused_fast_and_small(tmp_path, capsys):
    # each level lists the one before three times: 3**40 points once expanded, ~1 kB of YAML
    levels = ["&a0 [0.05, 0.02]"] + [
        f"&a{k} [*a{k - 1}, *a{k - 1}, *a{k - 1}]" for k in range(1, 41)
    ]
    text = CANTILEVER.read_text().replace(
        "geometry:\n", "geometry:\n  cracks:\n    - points: [" + ", ".join(levels) + "]\n", 1
    )
    path = _write(tmp_path, text + "#" * 300_000 + "\n")  # padded to the reported 300 kB
    tracemalloc.start()
    t0 = time.perf_counter()
    line = _refused(capsys, "validate", path, key="geometry.cracks[0].points")
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert "aliases counted" in line
    assert elapsed < 1.0, elapsed  # the issue measured 36 s
    assert peak < 50 * 2**20, peak  # and 2.4 GB
    assert len(line) < 300


def test_long_values_are_cut_in_messages():
    err = CaseError("geometry.size", ["x" * 10_000] * 1000, "is not allowed")
    shown = str(err).split(": got ", 1)[1].split("; ")[0]
    assert len(shown) <= MAX_SHOWN and shown.endswith("...")


# -- item 15: the work guard covers every solver ---------------------------------------------


def test_split_damped_increments_are_guarded(tmp_path, capsys):
    # the Eq. (17) bound for a prescribed displacement is s0 dx / |u| = 1e-3 * 2e-3 / 100 m:
    # 5e7 increments of at least 50 steps over 11712 bond entries, about 2.9e13 updates
    # (validate, not run: the same prepare(), and no 5e7-increment run should this fail)
    data = notched_bar(DAMPED, ux=100.0)
    line = _refused(
        capsys, "validate", _write(tmp_path, yaml.safe_dump(data)), key="solver.increments"
    )
    assert "50000001 increments of at least 50 steps" in line and "--force" in line
    assert prepare(from_mapping(data), force=True)[1] > 0.0  # --force lifts it


@pytest.mark.parametrize(
    ("bound", "post_failure", "key"),
    [
        # (40 / 2 + 40 / 0.5) = 100 search increments of at least 50 steps over ~1e4 entries
        ("1e6", 2.0e-5, "solver.load_control.fine"),
        # 1 s of dynamics at dt ~ 0.4 us: ~2.5e6 steps over ~1e4 entries, 3e10 updates
        ("1e10", 1.0, "solver.post_failure.duration"),
    ],
)
def test_search_and_post_failure_are_guarded(monkeypatch, bound, post_failure, key):
    monkeypatch.setenv("PERIFRAC_MAX_WORK", bound)
    data = pulled_bar(SEARCH_FORCE)
    data["solver"] = dict(data["solver"], post_failure={"duration": post_failure})
    with pytest.raises(CaseError) as info:
        prepare(from_mapping(data))
    assert info.value.key == key
    assert "bond-entry updates, over the bound" in str(info.value)


# -- item 19: round trips ---------------------------------------------------------------------


@pytest.mark.parametrize("example", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.stem)
@pytest.mark.parametrize("solver", [None, "{type: explicit, steps: 10}"])
def test_case_round_trips_through_dict_and_json(example, solver):
    case = load_case(example, [f"solver={solver}"] if solver else [])
    assert Case(**case.model_dump()) == case
    assert Case.model_validate_json(case.model_dump_json()) == case


# -- item 20: overrides as one string ----------------------------------------------------------


def test_load_case_takes_one_string_as_one_override():
    assert load_case(CANTILEVER, COARSE).discretization.dx == 0.01
    with pytest.raises(TypeError, match="list of 'key=value' strings"):
        load_case(CANTILEVER, 0.01)


# -- item 25: plausibility warnings and "did you mean" ----------------------------------------


#: the cantilever's clamp alone: no tip force (and so no closed form to compare)
UNLOADED = ["boundary_conditions=[{type: displacement, set: clamp, ux: 0.0}]", "compare=[]"]


@pytest.mark.parametrize(
    ("assignments", "key"),
    [
        (["material.youngs_modulus=22000"], "material.youngs_modulus"),  # 22 GPa in MPa
        (["material.density=2.4"], "material.density"),  # 2400 kg/m^3 in g/cm^3
        (["discretization.dx=0.1"], "geometry.size[1]"),  # 0.2 m high: 2 particles across
        (UNLOADED, "boundary_conditions"),
    ],
)
def test_plausibility_warns_and_cli_prints_one_line(capsys, assignments, key):
    with pytest.warns(CaseWarning, match=key.replace("[", r"\[")):
        load_case(CANTILEVER, [COARSE, *assignments])
    sets = [a for assignment in assignments for a in ("--set", assignment)]
    rc, err = _cli(capsys, "validate", CANTILEVER, "--set", COARSE, *sets)
    assert rc == 0, err
    assert len(err) == 1 and err[0].startswith(f"perifrac: warning: {key}: got"), err


def test_plausible_example_gives_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", CaseWarning)
        load_case(CANTILEVER, COARSE)


@pytest.mark.parametrize(
    ("assignment", "suggestion"),
    [
        ("solver={type: damped, dampng: 1.0e6}", "damping"),
        ("boundary_conditions[1].totl=[0.0, 1.0]", "total"),
        ("sets.clamp.layer=2", "layers"),
        ("discretization.horizon=3", "horizon_factor"),
    ],
)
def test_unknown_key_suggests_the_closest(assignment, suggestion):
    with pytest.raises(CaseError, match=f"did you mean '{suggestion}'"):
        load_case(CANTILEVER, [COARSE, assignment])
