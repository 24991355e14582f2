"""Checkpoint and resume: an interrupted run, resumed, equals an uninterrupted one bit for bit."""

import json
import os
import signal
import subprocess
import sys
import time

import meshio
import numpy as np
import pytest
import yaml

import perifrac.run as run_module
from perifrac.case import from_mapping
from perifrac.errors import Interrupted
from perifrac.output import checkpoint
from perifrac.run import resume_run, run_case
from tests.conftest import softening_notched_bar
from tests.robustness.conftest import (
    ADR,
    DAMPED,
    EXPLICIT,
    SEARCH,
    SEARCH_FORCE,
    notched_bar,
    pulled_bar,
)

TIMING = ("wall_time_s", "peak_rss_mb")


def _same_outputs(a, b):
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    for key in sa:
        if key not in TIMING:
            assert sa[key] == sb[key], key
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()
    assert (a / "series.pvd").read_bytes() == (b / "series.pvd").read_bytes()
    frames = sorted(p.name for p in (a / "vtk").iterdir())
    assert frames == sorted(p.name for p in (b / "vtk").iterdir())
    for name in frames:
        ma, mb = meshio.read(a / "vtk" / name), meshio.read(b / "vtk" / name)
        for field in ma.point_data:
            assert np.array_equal(ma.point_data[field], mb.point_data[field]), (name, field)


def _patch_safe_points(monkeypatch, interrupt_at=None):
    """Count safe points; interrupt the run at the ``interrupt_at``-th, as SIGINT would, or,
    with a predicate ``interrupt_at(recorder, state)``, at the first where it holds."""
    count = {"n": 0}
    original = run_module.Recorder.safe_point

    def safe_point(self, state):
        count["n"] += 1
        if callable(interrupt_at):
            hit = bool(interrupt_at(self, state))
        else:
            hit = count["n"] == interrupt_at
        if hit:
            run_module.INTERRUPT.set()
        try:
            original(self, state)
        finally:
            if hit:
                run_module.INTERRUPT.clear()

    monkeypatch.setattr(run_module.Recorder, "safe_point", safe_point)
    return count


CASES = {
    "explicit": lambda: notched_bar(EXPLICIT),
    "damped": lambda: notched_bar(DAMPED),
    "adr": lambda: notched_bar(ADR),
    "damped-search": lambda: notched_bar(SEARCH),
    "adr-search-post-failure": lambda: pulled_bar(SEARCH_FORCE),
    "static-gauge-path": lambda: softening_notched_bar(vtk=True),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("where", ["early", "late"])
def test_interrupt_and_resume_equals_uninterrupted(tmp_path, monkeypatch, name, where):
    case = from_mapping(CASES[name]())
    whole = tmp_path / "whole"
    with monkeypatch.context() as m:
        count = _patch_safe_points(m)
        run_case(case, whole)
    total = count["n"]
    assert total >= 2
    at = max(1, total // 3) if where == "early" else total - 1
    part = tmp_path / "part"
    with monkeypatch.context() as m:
        _patch_safe_points(m, at)
        with pytest.raises(Interrupted):
            run_case(case, part)
    assert (part / checkpoint.NAME).exists()
    assert json.loads((part / "summary.json").read_text())["status"] == "interrupted"
    resume_run(part)
    _same_outputs(whole, part)


def test_periodic_checkpoints_change_nothing(tmp_path):
    data = notched_bar(EXPLICIT)
    plain = tmp_path / "plain"
    run_case(from_mapping(data), plain)
    data["run"] = {"checkpoint_every": 200}
    checked = tmp_path / "checked"
    run_case(from_mapping(data), checked)
    assert (checked / checkpoint.NAME).exists()
    _same_outputs(plain, checked)


def test_failed_write_keeps_previous_checkpoint(tmp_path, monkeypatch):
    arrays = {"u": np.arange(4.0)}
    checkpoint.save(tmp_path, arrays, {"step": 1})

    def broken_savez(f, **kw):
        f.write(b"PK\x03\x04 half a zip")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken_savez)
    with pytest.raises(OSError):
        checkpoint.save(tmp_path, {"u": np.zeros(4)}, {"step": 2})
    ck = checkpoint.load(tmp_path)
    assert ck.meta == {"step": 1}
    np.testing.assert_array_equal(ck.arrays["u"], np.arange(4.0))


def _cli(*args):
    return [sys.executable, "-m", "perifrac.cli", *args]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The case of the signal tests and its uninterrupted `perifrac run`, once for both signals
    (a real process each: the same run and outputs either way)."""
    root = tmp_path_factory.mktemp("signalled")
    data = notched_bar(dict(EXPLICIT, duration=1.0e-2))
    data["run"] = {"checkpoint_every": 100}
    data["output"]["history_every"] = 100
    case = root / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    whole = root / "whole"
    subprocess.run(_cli("run", str(case), "--out", str(whole), "--quiet"), check=True)
    return case, whole


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_signal_then_resume(tmp_path, uninterrupted, sig):
    """A real process: SIGINT checkpoints and exits 130; SIGKILL leaves the last periodic
    checkpoint. Either way `perifrac resume` finishes the run with the same outputs."""
    case, whole = uninterrupted
    part = tmp_path / "part"
    proc, err = _signalled(case, part, sig)
    assert proc.returncode == (130 if sig == signal.SIGINT else -signal.SIGKILL)
    if sig == signal.SIGINT:
        assert "perifrac resume" in err
    subprocess.run(_cli("resume", str(part), "--quiet"), check=True, env=dict(os.environ))
    _same_outputs(whole, part)


def _signalled(case, part, sig):
    """`perifrac run case --out part` sent ``sig`` once its first checkpoint exists; returns
    the process and its stderr (skips the test where the run finished first)."""
    proc = subprocess.Popen(
        _cli("run", str(case), "--out", str(part), "--quiet"), stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 60
    while not (part / checkpoint.NAME).exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before the signal arrived")
    return proc, err


def test_kill_then_resume_with_softening_bonds(tmp_path):
    """SIGKILL of a run with softening bonds (issue 29): the last periodic checkpoint holds
    each bond's largest stretch, and `perifrac resume` gives the uninterrupted run's outputs
    bit for bit."""
    data = notched_bar(dict(EXPLICIT, duration=1.0e-2))
    data["material"].pop("critical_stretch")  # the brittle law's key: softening takes its own
    # bilinear softening from half of notched_bar's s0 (1e-3) to it
    data["material"]["damage"] = {"law": "bilinear", "elastic_limit": 5.0e-4,
                                  "critical_stretch": 1.0e-3}  # fmt: skip
    data["run"] = {"checkpoint_every": 100}
    data["output"]["history_every"] = 100
    case = tmp_path / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    whole = tmp_path / "whole"
    subprocess.run(_cli("run", str(case), "--out", str(whole), "--quiet"), check=True)
    part = tmp_path / "part"
    proc, _ = _signalled(case, part, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    assert "max_stretch" in checkpoint.load(part).arrays  # the history, kept
    subprocess.run(_cli("resume", str(part), "--quiet"), check=True, env=dict(os.environ))
    _same_outputs(whole, part)


# -- checkpoints tied to their case (issue 19 items 4 and 13) ----------------------------------

#: a short explicit bar run: 1136 steps at dt = 0.44 us, a few safe points
SHORT = dict(EXPLICIT, duration=5.0e-4)


def _interrupted(tmp_path, monkeypatch, data=None, name="part"):
    """A run of the short bar stopped at its first safe point; returns its directory."""
    out = tmp_path / name
    with monkeypatch.context() as m:
        _patch_safe_points(m, 1)
        with pytest.raises(Interrupted):
            run_case(from_mapping(data or notched_bar(SHORT)), out)
    return out


def _listing(directory):
    """Every file under ``directory`` with its bytes: what a refusal must leave as it was."""
    return {
        str(p.relative_to(directory)): p.read_bytes()
        for p in sorted(directory.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


def _refused(capsys, run_dir):
    """`perifrac resume run_dir`: its status and its one line of stderr."""
    from perifrac.cli import main

    before = _listing(run_dir)
    rc = main(["resume", str(run_dir), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert _listing(run_dir) == before  # a refusal writes nothing
    return rc, err


def test_checkpoint_of_another_case_is_refused(tmp_path, monkeypatch, capsys):
    """Another case with the same particles and bonds (the right end pulled 1 % further):
    its case.yaml beside this checkpoint is refused by the case hash, in one line."""
    part = _interrupted(tmp_path, monkeypatch)
    other = from_mapping(notched_bar(SHORT, ux=3.03e-4))
    (part / "case.yaml").write_text(yaml.safe_dump(other.model_dump(exclude_defaults=True)))
    rc, err = _refused(capsys, part)
    assert rc == 2 and len(err) == 1
    assert err[0].startswith("perifrac: error: checkpoint.meta.case_hash: got '")
    assert "another case's" in err[0]


def _craft_meta(key, value):
    def craft(arrays, meta):
        meta[key] = value

    return craft


def _craft_array(key, change):
    def craft(arrays, meta):
        arrays[key] = change(arrays[key].copy())

    return craft


def _set_first(value):
    def change(a):
        a[0] = value
        return a

    return change


CRAFTED = {
    "step 1e9": (_craft_meta("step", 10**9), "checkpoint.meta.step: got 1000000000"),
    "step -1": (_craft_meta("step", -1), "checkpoint.meta.step: got -1"),
    "step 1.5": (_craft_meta("step", 1.5), "checkpoint.meta.step: got 1.5"),
    "version 99": (_craft_meta("perifrac_version", "99"), "checkpoint.meta.perifrac_version"),
    "ranks 2": (_craft_meta("ranks", 2), "checkpoint.meta.ranks: got 2"),
    "load factor nan": (_craft_meta("load_factor", float("nan")), "checkpoint.meta.load_factor"),
    "broken -3": (_craft_meta("broken_entries", -3), "checkpoint.meta.broken_entries: got -3"),
    "frame path": (
        _craft_meta("frames", [[0.0, "../../elsewhere.vtu"]]),
        "checkpoint.meta.frames",
    ),
    "loop unknown": (_craft_meta("loop", {"rm -rf": {}}), "checkpoint.meta.loop"),
    "bond state 7": (_craft_array("bond_state", _set_first(7)), "checkpoint.bond_state: got 7"),
    "u nan": (_craft_array("u", _set_first(np.nan)), "checkpoint.u: got 'non-finite values'"),
    "u short": (_craft_array("u", lambda a: a[1:]), "checkpoint.u: got 'shape"),
    "u float32": (
        _craft_array("u", lambda a: a.astype(np.float32)),
        "checkpoint.u: got 'dtype float32'",
    ),
    "u_prev missing": (
        lambda arrays, meta: arrays.pop("u_prev"),
        "checkpoint.u_prev: got nothing",
    ),
}


@pytest.mark.parametrize("name", list(CRAFTED))
def test_crafted_checkpoint_is_refused(tmp_path, monkeypatch, capsys, name):
    craft, expected = CRAFTED[name]
    part = _interrupted(tmp_path, monkeypatch)
    ck = checkpoint.load(part)
    craft(ck.arrays, ck.meta)
    checkpoint.save(part, ck.arrays, ck.meta)
    rc, err = _refused(capsys, part)
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {expected}"), err[0]


def test_adr_checkpoint_without_its_arrays_is_refused(tmp_path, monkeypatch, capsys):
    """ADR resumes from its velocities: a checkpoint without them would restart it from rest,
    a silently different run."""
    part = _interrupted(tmp_path, monkeypatch, notched_bar(ADR))
    ck = checkpoint.load(part)
    del ck.arrays["adr_v"]
    checkpoint.save(part, ck.arrays, ck.meta)
    rc, err = _refused(capsys, part)
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith("perifrac: error: checkpoint.adr_v: got nothing"), err[0]


def _truncated(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _random(path):
    # seed 0: the same bytes every time
    path.write_bytes(np.random.default_rng(0).bytes(path.stat().st_size))


def _empty(path):
    path.write_bytes(b"")


def _fifo(path):
    path.unlink()
    os.mkfifo(path)


def _symlink(path):
    target = path.with_name("elsewhere.npz")
    path.rename(target)
    path.symlink_to(target)


@pytest.mark.parametrize("spoil", [_truncated, _random, _empty, _fifo, _symlink])
def test_unreadable_checkpoint_is_refused_in_one_line(tmp_path, monkeypatch, capsys, spoil):
    part = _interrupted(tmp_path, monkeypatch)
    spoil(part / checkpoint.NAME)
    rc, err = _refused(capsys, part)
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: checkpoint: got '{part / checkpoint.NAME}'")
    assert "must be a checkpoint written by perifrac" in err[0]


def test_resume_accepts_its_own_checkpoint(tmp_path, monkeypatch):
    """The checks refuse nothing that perifrac wrote: the interrupted run resumes."""
    part = _interrupted(tmp_path, monkeypatch)
    summary = resume_run(part).summary
    assert summary["status"] == "completed" and summary["steps"] == 1136


def _temporaries(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


def test_checkpoint_never_writes_through_a_planted_symlink(tmp_path, monkeypatch):
    """A ``checkpoint.npz.tmp`` symlink planted in the run directory, pointing outside, is
    neither written through nor removed; the temporary files are fresh ones, and none stays."""
    data = notched_bar(SHORT)
    data["run"] = {"checkpoint_every": 100}
    part = _interrupted(tmp_path, monkeypatch, data)
    victim = tmp_path / "victim.txt"
    victim.write_text("the user's file")
    planted = part / (checkpoint.NAME + ".tmp")
    planted.symlink_to(victim)
    before = checkpoint.load(part).meta["step"]
    resume_run(part)
    assert checkpoint.load(part).meta["step"] > before  # checkpoints were written
    assert victim.read_text() == "the user's file"
    assert planted.is_symlink() and _temporaries(part) == [planted.name]


def test_full_disk_while_checkpointing_is_one_line(tmp_path, monkeypatch, capsys):
    """ENOSPC in the second checkpoint: one line, status 1, the first checkpoint kept, no
    temporary file left."""
    import errno

    from perifrac.cli import main

    data = notched_bar(SHORT)
    data["run"] = {"checkpoint_every": 300}
    case = tmp_path / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    calls = {"n": 0}
    savez = np.savez

    def full_disk(f, **arrays):
        calls["n"] += 1
        if calls["n"] == 1:
            return savez(f, **arrays)
        f.write(b"PK\x03\x04 half a zip")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez", full_disk)
    rc = main(["run", str(case), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1, err
    assert "No space left on device" in err[0] and "the previous checkpoint is kept" in err[0]
    assert calls["n"] == 2
    monkeypatch.undo()
    ck = checkpoint.load(out)
    assert 300 <= ck.meta["step"] < 600  # the first one, at the first safe point past 300
    assert _temporaries(out) == []


def test_the_lammps_rules_limits_resume_with_the_run(tmp_path, monkeypatch):
    # material.breaking: lammps keeps per-particle limits s0_i in the state: a run resumed
    # from a checkpoint taken while bonds break goes on with them, bit for bit
    ramp = {"type": "ramp", "rate": 1.0e4}  # bonds break from about step 150 (test_mpi.py)
    data = notched_bar({"type": "explicit", "steps": 300, "load_factor": ramp})
    data["material"].update(breaking="lammps", alpha=0.25)
    data["output"]["history_every"] = 20
    case = from_mapping(data)
    whole = tmp_path / "whole"
    with monkeypatch.context() as m:
        count = _patch_safe_points(m)
        run_case(case, whole)
    summary = json.loads((whole / "summary.json").read_text())
    assert summary["broken_bonds"] > 0
    part = tmp_path / "part"
    with monkeypatch.context() as m:
        _patch_safe_points(m, count["n"] // 2)
        with pytest.raises(Interrupted):
            run_case(case, part)
    resume_run(part)
    _same_outputs(whole, part)
