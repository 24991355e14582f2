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
    """Count safe points; interrupt the run at the ``interrupt_at``-th, as SIGINT would."""
    count = {"n": 0}
    original = run_module.Recorder.safe_point

    def safe_point(self, state):
        count["n"] += 1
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


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_signal_then_resume(tmp_path, sig):
    """A real process: SIGINT checkpoints and exits 130; SIGKILL leaves the last periodic
    checkpoint. Either way `perifrac resume` finishes the run with the same outputs."""
    data = notched_bar(dict(EXPLICIT, duration=1.0e-2))
    data["run"] = {"checkpoint_every": 100}
    data["output"]["history_every"] = 100
    case = tmp_path / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    whole, part = tmp_path / "whole", tmp_path / "part"
    subprocess.run(_cli("run", str(case), "--out", str(whole), "--quiet"), check=True)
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
    assert proc.returncode == (130 if sig == signal.SIGINT else -signal.SIGKILL)
    if sig == signal.SIGINT:
        assert "perifrac resume" in err
    subprocess.run(_cli("resume", str(part), "--quiet"), check=True, env=dict(os.environ))
    _same_outputs(whole, part)
