"""The run directory (issue 19, items 1, 2, 3, 5 and 13): perifrac writes only inside its own run
directory, never through a symlink, deletes only the files it wrote, holds a lock for the run's
life, and every refusal is one line that writes nothing."""

from __future__ import annotations

import errno
import fcntl
import io
import json
import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import perifrac.cli as cli
import perifrac.run as run_module
from perifrac.cli import EXIT_BAD_INPUT, EXIT_BROKEN_PIPE, EXIT_RUN_FAILED, main
from perifrac.errors import OutputError
from perifrac.output import writers
from perifrac.output.rundir import LOCK, MANIFEST
from tests.conftest import plate_case
from tests.robustness.conftest import EXPLICIT, notched_bar

PREFIX = "perifrac: error: "


def _case(tmp_path: Path, **overrides) -> Path:
    """The 10-step plate of tests/conftest.py with two VTK frames, as a case file."""
    overrides.setdefault("output", {"vtk": True, "vtk_frames": 2, "plots": False})
    data = plate_case(**overrides)
    path = tmp_path / "plate.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _run(capsys, *args) -> tuple[int, list[str]]:
    rc = main([str(a) for a in args])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return rc, captured.err.splitlines()


def _refused(rc: int, err: list[str], key: str) -> str:
    assert rc == EXIT_BAD_INPUT, err
    assert len(err) == 1, err
    assert err[0].startswith(f"{PREFIX}{key}: got "), err
    return err[0]


def _tree(root: Path) -> dict[str, tuple]:
    """Every entry under ``root`` (no links followed): its kind, size and mtime, or link target."""
    out = {}
    for p in sorted(root.rglob("*")):
        st = p.lstat()
        seen = (st.st_mode, st.st_size, st.st_mtime_ns)
        out[str(p.relative_to(root))] = ("link", os.readlink(p)) if p.is_symlink() else seen
    return out


def _manifest(out: Path) -> set[str]:
    return set(json.loads((out / MANIFEST).read_text())["files"])


@pytest.fixture(autouse=True)
def in_tmp(tmp_path, monkeypatch):
    """Run in tmp_path, so that the default runs/<name> lands there; the signal handlers that
    `perifrac run` installs are put back afterwards."""
    monkeypatch.chdir(tmp_path)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, h in handlers.items():
        signal.signal(s, h)


# -- item 1 -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name", ["../../escaped", "/tmp/perifrac-abs", "..", ".", "a/b", "", ".hidden", "x" * 101]
)
def test_name_is_a_plain_file_name(tmp_path, capsys, name):
    case = _case(tmp_path, name=name)
    before = _tree(tmp_path)
    rc, err = _run(capsys, "run", case, "--quiet")
    line = _refused(rc, err, "name")
    assert "plain file name" in line
    assert _tree(tmp_path) == before  # nothing written: no runs/, nothing beside
    assert not Path("/tmp/perifrac-abs").exists()
    assert not (tmp_path.parent.parent / "escaped").exists()


# -- item 2 -----------------------------------------------------------------------------------
def test_overwrite_removes_only_the_files_of_the_manifest(tmp_path, capsys):
    case = _case(tmp_path)
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    wrote = _manifest(out)
    frames = {"vtk/frame_00000.vtu", "vtk/frame_00001.vtu", "vtk/frame_00002.vtu"}
    assert frames | {"case.yaml", "summary.json", "history.csv", "series.pvd"} <= wrote
    on_disk = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()}
    assert on_disk - {LOCK, MANIFEST} <= wrote  # the manifest names every file on disk
    # the user's files beside the run: refused without --force, left alone with it
    (out / "vtk" / "state.pvsm").write_text("<ParaView/>")
    (out / "notes.png").write_bytes(b"mine")
    before = _tree(tmp_path)
    line = _refused(*_run(capsys, "run", case, "--out", out, "--quiet", "--overwrite"), "--out")
    assert "notes.png" in line and "vtk/state.pvsm" in line and "--force" in line
    assert _tree(tmp_path) == before
    # a temporary file of perifrac's own, left by a killed run (mkstemp's 8 random characters)
    leftover = out / "vtk" / ".frame_00001.vtu.k3j_x9q2.tmp"
    leftover.write_bytes(b"<?xml")
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite", "--force")
    assert rc == 0, err
    assert not leftover.exists()
    assert (out / "vtk" / "state.pvsm").read_text() == "<ParaView/>"
    assert (out / "notes.png").read_bytes() == b"mine"
    assert "notes.png" not in _manifest(out) and frames <= _manifest(out)
    # a smaller rerun removes the earlier run's frames that it does not write again
    small = _case(tmp_path, output={"vtk": False, "plots": False})
    rc, err = _run(capsys, "run", small, "--out", out, "--quiet", "--overwrite", "--force")
    assert rc == 0, err
    assert sorted(p.name for p in (out / "vtk").iterdir()) == ["state.pvsm"]
    # outputs of an older perifrac (no manifest): which are perifrac's cannot be told
    old = tmp_path / "old"
    old.mkdir()
    (old / "summary.json").write_text("{}")
    (old / "damage.png").write_bytes(b"")
    before = _tree(tmp_path)
    rc, err = _run(capsys, "run", case, "--out", old, "--quiet", "--overwrite", "--force")
    assert "remove them by hand" in _refused(rc, err, "--out")
    assert _tree(tmp_path) == before


# -- item 3 -----------------------------------------------------------------------------------
def test_writes_never_follow_a_symlink(tmp_path, capsys):
    outside = tmp_path / "outside.txt"
    outside.write_text("precious")
    case = _case(tmp_path)
    # planted temporary names: perifrac's temporary files are made with O_EXCL beside them
    out = tmp_path / "run"
    out.mkdir()
    for name in ("case.yaml.tmp", "summary.json.tmp", "history.csv.tmp"):
        (out / name).symlink_to(outside)
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--force")
    assert rc == 0, err
    assert outside.read_text() == "precious"
    assert all((out / n).is_symlink() for n in ("case.yaml.tmp", "summary.json.tmp"))
    assert not list(out.rglob(".*.tmp"))  # no temporary file left
    # a symlink where perifrac writes: refused before anything is written
    for planted in ("vtk/frame_00000.vtu", "summary.json", "vtk"):
        fresh = tmp_path / f"fresh_{planted.replace('/', '_')}"
        (fresh / planted).parent.mkdir(parents=True, exist_ok=True)
        (fresh / planted).symlink_to(tmp_path if planted == "vtk" else outside)
        before = _tree(tmp_path)
        rc, err = _run(capsys, "run", case, "--out", fresh, "--quiet", "--force")
        assert "symlink" in _refused(rc, err, "--out")
        assert _tree(tmp_path) == before and outside.read_text() == "precious"
    # the writers themselves refuse a symlink target, and leave its file as it was
    link = out / "vtk" / "planted.vtu"
    link.symlink_to(outside)
    with pytest.raises(OutputError, match="symlink"):
        writers.write_vtu(link, np.zeros((2, 2)), {})
    assert outside.read_text() == "precious"


def test_resume_never_follows_a_planted_frame_symlink(tmp_path, monkeypatch, capsys):
    outside = tmp_path / "outside.vtu"
    outside.write_text("precious")
    data = notched_bar(EXPLICIT)
    case = tmp_path / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    # as SIGINT once the handlers are in: the first safe point checkpoints and stops
    monkeypatch.setattr(cli, "_install_handlers", run_module.INTERRUPT.set)
    try:
        rc, err = _run(capsys, "run", case, "--out", out, "--quiet")
    finally:
        monkeypatch.undo()
        run_module.INTERRUPT.clear()
    assert rc == 130 and (out / "checkpoint.npz").exists(), err
    written = sorted((out / "vtk").iterdir())
    nxt = out / "vtk" / f"frame_{len(written):05d}.vtu"  # the frame the resumed run writes next
    nxt.symlink_to(outside)
    before = _tree(tmp_path)
    rc, err = _run(capsys, "resume", out, "--quiet")
    assert "symlink" in _refused(rc, err, "RUN_DIR")
    assert _tree(tmp_path) == before and outside.read_text() == "precious"
    nxt.unlink()
    rc, err = _run(capsys, "resume", out, "--quiet")
    assert rc == 0, err
    assert json.loads((out / "summary.json").read_text())["status"] == "completed"
    assert {f"vtk/{p.name}" for p in (out / "vtk").iterdir()} <= _manifest(out)


# -- item 5 -----------------------------------------------------------------------------------
def test_a_second_run_into_a_locked_directory_is_refused(tmp_path, capsys):
    case = _case(tmp_path)
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    # another run holds the lock (flock conflicts between two open files, even in one process)
    with open(out / LOCK, "rb") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        before = _tree(tmp_path)
        rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite")
        assert "in use by another perifrac run" in _refused(rc, err, "--out")
        assert _tree(tmp_path) == before
        fcntl.flock(held, fcntl.LOCK_UN)
    # the lock is held for the run's life and released at its end
    seen = []

    def probe(self, state, *args, _original=run_module.Recorder.sample, **kw):
        with open(out / LOCK, "rb") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                seen.append("free")
            except BlockingIOError:
                seen.append("held")
        return _original(self, state, *args, **kw)

    with pytest.MonkeyPatch.context() as m:
        m.setattr(run_module.Recorder, "sample", probe)
        assert _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite")[0] == 0
    assert seen and set(seen) == {"held"}
    with open(out / LOCK, "rb") as f:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)  # free again


# -- item 13: --out's filesystem failures -----------------------------------------------------
def _fail_mkdir(code: int):
    def mkdir(path, mode=0o777, *, dir_fd=None):
        raise OSError(code, os.strerror(code), str(path))

    return mkdir


OUT_FAILURES = {
    "existing-file": (lambda t: t / "plate.yaml", None),
    "under-a-file": (lambda t: t / "plate.yaml" / "sub", None),
    "dangling-symlink": (lambda t: t / "dangling", None),
    "dev-null": (lambda t: Path(os.devnull), None),
    # NAME_MAX is 255 bytes on Linux and macOS file systems
    "name-too-long": (lambda t: t / ("x" * 300), None),
    # root passes every permission check: the kernel's answers, given by a patched os.mkdir
    "permission-denied": (lambda t: t / "run", errno.EACCES),
    "read-only": (lambda t: t / "run", errno.EROFS),
}


@pytest.mark.parametrize("what", list(OUT_FAILURES))
def test_out_that_cannot_be_a_run_directory(tmp_path, capsys, monkeypatch, what):
    case = _case(tmp_path)
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    where, code = OUT_FAILURES[what]
    out = where(tmp_path)
    if code is not None:
        monkeypatch.setattr(os, "mkdir", _fail_mkdir(code))
    before = _tree(tmp_path)
    line = _refused(*_run(capsys, "run", case, "--out", out, "--quiet"), "--out")
    if code is not None:
        assert os.strerror(code) in line
    assert _tree(tmp_path) == before
    assert not (tmp_path / "runs").exists()


def test_out_with_missing_parents_is_made(tmp_path, capsys):
    # `make run` passes --out runs/cantilever_elastic on a fresh clone, with no runs/ yet
    case = _case(tmp_path)
    out = tmp_path / "runs" / "deeper" / "run"
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet")
    assert rc == 0, err
    assert (out / "summary.json").is_file()


def test_disk_full_mid_run_is_one_line_and_keeps_what_was_written(tmp_path, capsys, monkeypatch):
    import meshio

    case = _case(tmp_path)
    out = tmp_path / "run"
    calls = {"n": 0}
    real = meshio.write

    def full_disk(path, mesh, **kw):
        calls["n"] += 1
        if calls["n"] == 2:  # the second frame: half written, then the disk is full
            Path(path).write_bytes(b"<?xml")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(path, mesh, **kw)

    monkeypatch.setattr(meshio, "write", full_disk)
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet")
    # the plate has no load: its plausibility warning comes first, once the run has started
    err = [line for line in err if not line.startswith("perifrac: warning: ")]
    assert rc == EXIT_RUN_FAILED and len(err) == 1, err
    assert err[0].startswith(PREFIX) and "No space left on device" in err[0]
    assert "vtk/frame_00001.vtu" in err[0]
    assert not (out / "vtk" / "frame_00001.vtu").exists()
    assert not list(out.rglob("*.tmp"))
    assert meshio.read(out / "vtk" / "frame_00000.vtu").points.shape[0] > 0
    assert (out / "case.yaml").exists() and "vtk/frame_00000.vtu" in _manifest(out)
    with open(out / LOCK, "rb") as f:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)  # released


# -- item 13: a closed pipe --------------------------------------------------------------------
def test_info_into_a_closed_pipe_is_quiet(tmp_path, capsys, monkeypatch):
    """`perifrac info CASE | head -1`: the reader has gone; no traceback, no error line."""
    case = _case(tmp_path)
    read, write = os.pipe()
    os.close(read)
    pipe = io.TextIOWrapper(io.FileIO(write, "w"), line_buffering=True)
    monkeypatch.setattr(sys, "stdout", pipe)
    rc = main(["info", str(case)])
    assert rc == EXIT_BROKEN_PIPE
    # no traceback and no error line; the plate's plausibility warning (no load) may stand
    err = capsys.readouterr().err.splitlines()
    assert all(line.startswith("perifrac: warning: ") for line in err), err
    pipe.close()


def test_verify_out_that_cannot_be_a_directory_is_one_line(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("mine")
    for out in (afile, afile / "sub"):
        rc = main(["verify", "--fast", "slab_tension", "--out", str(out)])
        err = capsys.readouterr().err.strip()
        assert rc == EXIT_BAD_INPUT and err.count("\n") == 0 and "--out" in err
    assert afile.read_text() == "mine" and sorted(tmp_path.iterdir()) == [afile]
