"""Checkpoints' metadata, history and inputs, and the work of many increments (issue 33,
"checkpoints, resume and work guards").

- The history rows live in ``history.csv``, which grows by appends; a checkpoint records only
  how much of it it stands for, so its cost does not grow with the run's length.
- Every field of a checkpoint's meta is checked on resume against its type and range, the
  case, and the files on disk (history.csv, series.pvd): one line naming the field, status 2,
  nothing written.
- A checkpoint holds the sha256 of every file the case reads: a changed point file is refused,
  naming it.
- The work guard counts each increment's bookkeeping, whatever the model's size.
"""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest
import yaml

from perifrac.case import from_mapping
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.errors import Interrupted
from perifrac.output import checkpoint, rundir
from perifrac.run import resume_run, run_case
from perifrac.solvers.quasi_static import INCREMENT_OVERHEAD
from tests.conftest import end_loaded_plate, softening_notched_bar
from tests.robustness.conftest import (
    ADR,
    DAMPED,
    EXPLICIT,
    SEARCH,
    SEARCH_FORCE,
    notched_bar,
    pulled_bar,
)
from tests.robustness.test_checkpoint import _patch_safe_points, _refused, _same_outputs

#: a short explicit bar run (as test_checkpoint.py's SHORT): 1136 steps at dt = 0.44 us, a
#: history row every 50 steps (so that last_tick moves), VTK frames at 0, 1/3, 2/3 and the end
SHORT = dict(EXPLICIT, duration=5.0e-4)


def _short_bar() -> dict:
    data = notched_bar(SHORT)
    data["output"]["history_every"] = 50
    return data


def _past(step: int):
    """Interrupt at the first safe point at or past ``step``."""
    return lambda recorder, state: state.step >= step


def _in(loop: str):
    """Interrupt at the first safe point within ``loop``."""
    return lambda recorder, state: loop in recorder.loop


#: the runs the crafted checkpoints come from, and where each is interrupted (a late safe
#: point: frames and history rows behind it, a loop of each kind open)
RUNS = {
    "explicit": (_short_bar, _past(800)),
    "damped": (lambda: notched_bar(DAMPED), _past(2000)),
    "adr": (lambda: notched_bar(ADR), _past(500)),
    "search": (lambda: notched_bar(SEARCH), _past(2000)),
    "post-failure": (lambda: pulled_bar(SEARCH_FORCE), _in("post_failure")),
    "static": (
        lambda: notched_bar({"type": "static", "increments": 4}, ux=2.0e-4),
        _in("equilibrate"),
    ),
    "path": (lambda: softening_notched_bar(vtk=True), _past(10)),
}


def _interrupt_from(monkeypatch, when) -> None:
    """Interrupt the run at its first safe point where ``when(recorder, state)`` (or past
    the step ``when``), as SIGINT would."""
    _patch_safe_points(monkeypatch, _past(when) if isinstance(when, int) else when)


def _interrupted_run(out, data: dict, when):
    with pytest.MonkeyPatch.context() as m:
        _interrupt_from(m, when)
        with pytest.raises(Interrupted):
            run_case(from_mapping(data), out)
    return out


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """Each of RUNS interrupted once (module-wide); a test takes a copy of its directory."""
    made = {}

    def get(name, tmp_path):
        if name not in made:
            data, step = RUNS[name]
            made[name] = _interrupted_run(tmp_path_factory.mktemp(name) / "part", data(), step)
        copy = tmp_path / name
        shutil.copytree(made[name], copy, symlinks=True)
        return copy

    return get


def _meta(change):
    """Craft the checkpoint's meta record with ``change(meta)``."""

    def craft(run_dir):
        ck = checkpoint.load(run_dir)
        change(ck.meta)
        checkpoint.save(run_dir, ck.arrays, ck.meta)

    return craft


def _set(*keys_value):
    """``meta[k1][k2]... = value``."""
    *keys, value = keys_value

    def change(meta):
        node = meta
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value

    return _meta(change)


def _history_file(change):
    def craft(run_dir):
        path = run_dir / "history.csv"
        path.write_bytes(change(path.read_bytes()))

    return craft


def _foreign_row(data: bytes) -> bytes:
    """A digit of the second row changed, the file's length kept: a foreign row in it."""
    lines = data.split(b"\r\n")
    at = lines[2].index(b"1")
    lines[2] = lines[2][:at] + b"2" + lines[2][at + 1 :]
    return b"\r\n".join(lines)


def _drop_pvd_frame(path):
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(line for line in lines if "frame_00001" not in line))


CRAFTED = {
    # loop positions: out of range, of the wrong type, empty, or of another loop
    "explicit step 1e15": (
        "explicit",
        _set("loop", "explicit", "step", 10**15),
        "checkpoint.meta.loop.explicit.step: got 1000000000000000; must be from 0 to",
    ),
    "explicit step text": (
        "explicit",
        _set("loop", "explicit", "step", "12"),
        "checkpoint.meta.loop.explicit.step: got '12'; must be an integer >= 0",
    ),
    "explicit step null": (
        "explicit",
        _set("loop", "explicit", "step", None),
        "checkpoint.meta.loop.explicit.step: got None",
    ),
    "explicit step negative": (
        "explicit",
        _set("loop", "explicit", "step", -5),
        "checkpoint.meta.loop.explicit.step: got -5",
    ),
    "explicit loop empty": (
        "explicit",
        _set("loop", "explicit", {}),
        "checkpoint.meta.loop.explicit: got {}; must give ['step']",
    ),
    "no loop": ("explicit", _set("loop", {}), "checkpoint.meta.loop: got []"),
    "a foreign loop": (
        "explicit",
        _set("loop", "loading", {"m": 1}),
        "checkpoint.meta.loop: got ['explicit', 'loading']",
    ),
    "damped increment 1e15": (
        "damped",
        _set("loop", "loading", "m", 10**15),
        "checkpoint.meta.loop.loading.m: got 1000000000000000; must be from 1 to ",
    ),
    "damped increment float 1e15": (
        "damped",
        _set("loop", "loading", "m", 1e15),
        "checkpoint.meta.loop.loading.m: got 1000000000000000.0; must be an integer >= 0",
    ),
    "damped part 0": ("damped", _set("loop", "apply", "k", 0), "checkpoint.meta.loop.apply.k"),
    "damped load start text": (
        "damped",
        _set("loop", "equilibrate", "start", "0"),
        "checkpoint.meta.loop.equilibrate.start: got '0'",
    ),
    "damped load start 1e15": (
        "damped",
        _set("loop", "equilibrate", "start", 10**15),
        "checkpoint.meta.loop.equilibrate.start: got 1000000000000000",
    ),
    "damped equilibrate without apply": (
        "damped",
        _meta(lambda meta: meta["loop"].pop("apply")),
        "checkpoint.meta.loop: got ['equilibrate', 'loading']",
    ),
    "adr first text": (
        "adr",
        _set("loop", "equilibrate", "first", "no"),
        "checkpoint.meta.loop.equilibrate.first: got 'no'; must be true or false",
    ),
    "search units 1e6": (
        "search",
        _set("loop", "search", "units", 10**6),
        "checkpoint.meta.loop.search.units: got 1000000",
    ),
    "search last stable": (
        "search",
        _set("loop", "search", "last_stable", 0.7),
        "checkpoint.meta.loop.search.last_stable: got 0.7",
    ),
    "search saved in the future": (
        "search",
        _set("loop", "search", "saved", "step", 10**6),
        "checkpoint.meta.loop.search.saved",
    ),
    "post-failure start 1e15": (
        "post-failure",
        _set("loop", "post_failure", "start_step", 10**15),
        "checkpoint.meta.loop.post_failure.start_step: got 1000000000000000",
    ),
    "static rounds past max_breaking_solves": (
        "static",
        _set("loop", "equilibrate", "rounds", 10**6),
        "checkpoint.meta.loop.equilibrate.rounds: got 1000000",
    ),
    "static solves past the step": (
        "static",
        _meta(lambda meta: meta["loop"]["equilibrate"].update(solves=meta["step"] + 1)),
        "checkpoint.meta.loop.equilibrate.solves",
    ),
    "path steps 1e15": (
        "path",
        _set("loop", "path", "steps", 10**15),
        "checkpoint.meta.loop.path.steps: got 1000000000000000",
    ),
    "path halvings -1": (
        "path",
        _set("loop", "path", "halvings", -1),
        "checkpoint.meta.loop.path.halvings: got -1",
    ),
    "path step 0": ("path", _set("loop", "path", "step", 0.0), "checkpoint.meta.loop.path.step"),
    "path rate text": (
        "path",
        _set("loop", "path", "rate", "fast"),
        "checkpoint.meta.loop.path: got",
    ),
    "path unknown key": (
        "path",
        _set("loop", "path", "rates", 1.0),
        "checkpoint.meta.loop.path: got",
    ),
    "path steps past the rows": (
        "path",
        _meta(lambda meta: meta["loop"]["path"].update(steps=meta["history"]["rows"] + 5)),
        "checkpoint.meta.loop.path.steps",
    ),
    # the step against the history rows on disk: u from a later step
    "explicit step 0": ("explicit", _set("step", 0), "checkpoint.meta.step: got 0; must be at"),
    "damped step 0": ("damped", _set("step", 0), "checkpoint.meta.step: got 0; must be at"),
    "future last tick": (
        "explicit",
        _meta(lambda meta: meta.update(last_tick=meta["step"] + 100)),
        "checkpoint.meta.last_tick",
    ),
    # the history: its record, and history.csv against it
    "no history": (
        "explicit",
        _meta(lambda meta: meta.pop("history")),
        "checkpoint.meta.history: got nothing",
    ),
    "history of no rows": (
        "explicit",
        _set("history", "rows", 0),
        "checkpoint.meta.history.rows: got 0",
    ),
    "history of fewer rows": (
        "explicit",
        _meta(lambda meta: meta["history"].update(rows=meta["history"]["rows"] - 1)),
        "checkpoint.meta.history.rows",
    ),
    "history text rows": (
        "explicit",
        _set("history", "rows", "3"),
        "checkpoint.meta.history: got {",
    ),
    "a foreign row in history.csv": (
        "explicit",
        _history_file(_foreign_row),
        "checkpoint.meta.history.sha256",
    ),
    "history.csv cut": (
        "explicit",
        _history_file(lambda data: data[: len(data) // 2]),
        "checkpoint.meta.history.bytes",
    ),
    "history.csv gone": (
        "explicit",
        lambda run_dir: (run_dir / "history.csv").unlink(),
        "checkpoint.meta.history.bytes",
    ),
    # the frames against series.pvd and vtk/
    "no frames": ("explicit", _set("frames", []), "checkpoint.meta.frames: got []"),
    "the last frame dropped": (
        "explicit",
        _meta(lambda meta: meta.update(frames=meta["frames"][:-1])),
        "checkpoint.meta.frames: got 2; must list the 3 frames of",
    ),
    "a frame file gone": (
        "explicit",
        lambda run_dir: (run_dir / "vtk" / "frame_00001.vtu").unlink(),
        "checkpoint.meta.frames: got 'vtk/frame_00001.vtu'",
    ),
    "series.pvd gone": (
        "explicit",
        lambda run_dir: (run_dir / "series.pvd").unlink(),
        "checkpoint.meta.frames: got 3; ",
    ),
    "series.pvd a FIFO": (
        "explicit",
        lambda run_dir: (run_dir / "series.pvd").unlink() or os.mkfifo(run_dir / "series.pvd"),
        "checkpoint.meta.frames: got 3; ",
    ),
    "series.pvd short of a frame": (
        "explicit",
        lambda run_dir: _drop_pvd_frame(run_dir / "series.pvd"),
        "checkpoint.meta.frames: got 3; must be the first frames of",
    ),
    "no inputs": (
        "explicit",
        _meta(lambda meta: meta.pop("inputs")),
        "checkpoint.meta.inputs: got nothing",
    ),
}


@pytest.mark.parametrize("name", list(CRAFTED))
def test_crafted_meta_is_refused_naming_the_field(tmp_path, capsys, interrupted, name):
    """Each crafted field is refused in one line naming it, status 2, nothing written (on the
    code before issue 33 most of them resumed: a loop position of 1e15 ended a damped run
    `completed` at a quarter of its load, a text one raised TypeError, step 0 ran the loading
    again from u at its end, rows and frames were lost)."""
    solver, craft, expected = CRAFTED[name]
    part = interrupted(solver, tmp_path)
    craft(part)
    rc, err = _refused(capsys, part)
    assert rc == EXIT_BAD_INPUT and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {expected}"), err[0]


@pytest.mark.parametrize("solver", list(RUNS))
def test_the_interrupted_runs_resume(tmp_path, interrupted, solver):
    """The checks refuse none of the checkpoints the crafted ones come from; each resumed
    run ends as its uninterrupted one (the static bar's breaking does not settle within
    max_breaking_solves either way: measured)."""
    part = interrupted(solver, tmp_path)
    ends = "not_converged" if solver == "static" else "completed"
    assert resume_run(part).summary["status"] == ends


def test_a_path_checkpoint_from_before_the_dissipation_rate_resumes(tmp_path, interrupted):
    """A path's position without its dissipation rate (checkpoints written before the
    dissipation steps, 2026-12-25) is accepted, and the path goes on to its end."""
    part = interrupted("path", tmp_path)
    _meta(lambda meta: meta["loop"]["path"].pop("rate"))(part)
    assert "rate" not in checkpoint.load(part).meta["loop"]["path"]
    assert resume_run(part).summary["status"] == "completed"


def test_the_history_is_appended_and_the_meta_does_not_grow(tmp_path, monkeypatch):
    """A row every step of 1136 and a checkpoint every 50 steps: the checkpoints' meta
    records (but for their few frames) stay the same size while history.csv grows (the code
    before issue 33 wrote every row into every checkpoint: 96000 rows made `perifrac resume`
    run past 100 s), and the bytes appended to history.csv while the run goes on are each
    written once: no rewrite of the file."""
    data = notched_bar(SHORT)
    data["output"]["history_every"] = 1
    data["run"] = {"checkpoint_every": 50}
    sizes = []
    save = checkpoint.save

    def measured(run_dir, arrays, meta, *args, **kw):
        # the frames are bounded apart (output.vtk_frames + 2, and the snapshots)
        assert len(meta["frames"]) <= data["output"]["vtk_frames"] + 2
        rest = {k: v for k, v in meta.items() if k != "frames"}
        sizes.append((len(json.dumps(rest)), meta["history"]["rows"]))
        return save(run_dir, arrays, meta, *args, **kw)

    appended = []
    write_at = rundir.write_at

    def counted(path, data, offset, print_):
        appended.append(len(data))
        return write_at(path, data, offset, print_)

    monkeypatch.setattr(checkpoint, "save", measured)
    monkeypatch.setattr("perifrac.run.history.write_at", counted)
    out = tmp_path / "run"
    result = run_case(from_mapping(data), out)
    assert result.summary["steps"] == 1136  # SHORT's steps
    (first, rows0), (last, rows1) = sizes[0], sizes[-1]
    assert rows1 - rows0 > 1000  # a row per step, 20 checkpoints apart
    # the same fields; only a few numbers' digits (steps, bytes, times) differ
    assert abs(last - first) < 100, (first, last)
    # what a checkpoint stood for was appended once; the end's rows came with the final write
    assert sum(appended) <= (out / "history.csv").stat().st_size
    assert sum(appended) >= checkpoint.load(out).meta["history"]["bytes"]
    assert len(appended) >= len(sizes)  # one append (at least) per checkpoint


def test_rows_a_killed_run_wrote_past_its_checkpoint_are_cut(tmp_path, monkeypatch):
    """A run killed after its checkpoint may have streamed more rows and frames: the resumed
    run cuts history.csv back to the checkpoint's rows and ends as the uninterrupted run."""
    whole = tmp_path / "whole"
    run_case(from_mapping(_short_bar()), whole)
    part = _interrupted_run(tmp_path / "part", _short_bar(), 600)
    ck = checkpoint.load(part)
    history = (whole / "history.csv").read_bytes()
    size = ck.meta["history"]["bytes"]
    assert (part / "history.csv").read_bytes() == history[:size]
    # as a killed run streaming on would leave it: the later rows, one cut short
    (part / "history.csv").write_bytes(history[: size + (len(history) - size) // 2])
    resume_run(part)
    _same_outputs(whole, part)


def _grid_points(path, order):
    """The notched bar's left half as a point file, 25 x 10 particles of 2 mm, in ``order``."""
    dx = 0.002  # notched_bar's spacing, m
    x, y = np.meshgrid((np.arange(25) + 0.5) * dx, (np.arange(10) + 0.5) * dx)
    pts = np.stack([x.ravel(), y.ravel()], axis=1)[order]
    path.write_text("".join(f"{a!r} {b!r} {dx * dx!r}\n" for a, b in pts.tolist()))


def _point_file_bar(tmp_path):
    data = notched_bar(dict(EXPLICIT, duration=5.0e-4))
    points = tmp_path / "p.txt"
    _grid_points(points, np.arange(250))
    data["geometry"] = {"points": str(points)}
    data["material"]["partial_volume"] = "paper-reference"
    data["sets"] = {"left_end": {"region": {"box": {"lower": [0, 0], "upper": [0.006, 0.02]}}}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left_end", "ux": 0.0, "uy": 0.0},
        {"type": "force", "set": "all", "total": [100.0, 0.0]},
    ]
    return data, points


def test_a_changed_point_file_is_refused_naming_it(tmp_path, capsys):
    """The same particles in another order: the saved u would move other particles (on the
    code before issue 33 it resumed, the case's hash covering only the file's path). Unchanged,
    the file resumes."""
    data, points = _point_file_bar(tmp_path)
    part = _interrupted_run(tmp_path / "part", data, 400)
    keep = tmp_path / "kept"
    shutil.copytree(part, keep, symlinks=True)
    _grid_points(points, np.arange(250)[::-1])
    rc, err = _refused(capsys, part)
    assert rc == EXIT_BAD_INPUT and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: geometry.points: got '{points}'; changed since")
    _grid_points(points, np.arange(250))
    assert resume_run(keep).summary["status"] == "completed"


def test_a_changed_mesh_is_refused_naming_it(tmp_path, capsys):
    """As a point file: a mesh whose cells are given in another order is refused."""
    import meshio

    dx = 0.002  # notched_bar's spacing, m
    x, y = np.meshgrid(np.arange(26) * dx, np.arange(11) * dx)
    nodes = np.stack([x.ravel(), y.ravel(), 0.0 * x.ravel()], axis=1)
    quads = np.array([[j * 26 + i, j * 26 + i + 1, (j + 1) * 26 + i + 1, (j + 1) * 26 + i]
                      for j in range(10) for i in range(25)])  # fmt: skip
    mesh = tmp_path / "m.vtu"
    meshio.Mesh(nodes, [("quad", quads)]).write(mesh)
    data, _ = _point_file_bar(tmp_path)
    data["geometry"] = {"mesh": str(mesh)}
    part = _interrupted_run(tmp_path / "part", data, 400)
    meshio.Mesh(nodes, [("quad", quads[::-1])]).write(mesh)
    rc, err = _refused(capsys, part)
    assert rc == EXIT_BAD_INPUT and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: geometry.mesh: got '{mesh}'; changed since")


def test_a_relative_point_file_path_resumes(tmp_path, monkeypatch):
    """`perifrac run cases/bar.yaml` naming `points: p.txt`: the run directory's case.yaml
    names the file by its absolute path, so `perifrac resume runs/bar` finds it (before, the
    path was kept relative to the working directory and read again relative to the run
    directory: runs/bar/cases/p.txt, no such file)."""
    from perifrac.case import load_case

    (tmp_path / "cases").mkdir()
    data, points = _point_file_bar(tmp_path / "cases")
    data["geometry"]["points"] = points.name
    (tmp_path / "cases" / "bar.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)
    case = load_case("cases/bar.yaml")
    assert case.geometry.points == str(points)
    with monkeypatch.context() as m:
        _interrupt_from(m, 400)
        with pytest.raises(Interrupted):
            run_case(case, "runs/bar")
    assert resume_run("runs/bar").summary["status"] == "completed"


def test_a_changed_reference_curve_is_refused_naming_it(tmp_path, capsys):
    data = _short_bar()
    curve = tmp_path / "curve.csv"
    curve.write_text("0,0\n1e-4,100\n")
    data["output"]["reference_curve"] = {"file": str(curve)}
    part = _interrupted_run(tmp_path / "part", data, 400)
    curve.write_text("0,0\n1e-4,200\n")
    rc, err = _refused(capsys, part)
    assert rc == EXIT_BAD_INPUT and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: output.reference_curve.file: got '{curve}'")


# -- the work of many increments --------------------------------------------------------------

#: the end-loaded plate (230 particles, 5288 bond entries, measured): 1e5 increments (the
#: schema's most) of a solve each are 5.3e8 bond-entry updates, their bookkeeping
#: 1e5 x INCREMENT_OVERHEAD = 1.3e10; a bound between the two tells whether it is counted
INCREMENTS = 100_000
BOUND = 0.5 * INCREMENTS * INCREMENT_OVERHEAD

GUARDED = {
    "static": ({"type": "static", "increments": INCREMENTS}, "solver.increments"),
    "damped": (
        {"type": "damped", "increments": INCREMENTS, "check_interval": 1},
        "solver.increments",
    ),
    "adr": ({"type": "adr", "increments": INCREMENTS, "check_interval": 1}, "solver.increments"),
    "search": (
        {"type": "static", "load_control": {"coarse": 1.0, "fine": 1.0e-5, "max": 1.0}},
        "solver.load_control.fine",
    ),
}


@pytest.mark.parametrize("name", list(GUARDED))
def test_the_work_guard_counts_each_increment(tmp_path, capsys, monkeypatch, name):
    """1e5 increments of a tiny case: `validate` and `run` refuse them past the work bound
    in one line naming the key (the code before issue 33 counted only their bonds' few
    updates: the run went on for minutes with no word), and `--force` lets them through
    (`info --force`, which builds the model without running it)."""
    solver, key = GUARDED[name]
    assert INCREMENTS * 5288 < BOUND  # the bonds' updates alone pass the bound
    monkeypatch.setenv("PERIFRAC_MAX_WORK", f"{BOUND:g}")
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(end_loaded_plate(solver)))
    out = tmp_path / "run"
    for command in (["validate", str(case)], ["run", str(case), "--out", str(out), "--quiet"]):
        rc = main(command)
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == EXIT_BAD_INPUT and len(err) == 1, err
        assert err[0].startswith(f"perifrac: error: {key}: got "), err[0]
        assert "use --force" in err[0]
    assert not out.exists()
    assert main(["info", str(case), "--force"]) == 0
