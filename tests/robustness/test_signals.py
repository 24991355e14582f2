"""Signals: SIGINT is honoured within about a second even inside long Numba stretches, a
second one stops at once in one line, and a signal after the last step leaves the run
completed (issue 19 items 13 and 16)."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

import perifrac.run as run_module
import perifrac.solvers.pace as pace_module
from perifrac.case import from_mapping
from perifrac.output import checkpoint
from perifrac.run import run_case
from tests.robustness.conftest import DAMPED, EXPLICIT, notched_bar
from tests.robustness.test_checkpoint import _same_outputs

#: explicit steps of the long run: about 5 min at the ~6000 steps/s of the 500-particle bar on
#: the 2 shared cores of the test machine (measured), far longer than any test waits
LONG_STEPS = 2_000_000
#: the most seconds from SIGINT to exit: a stepping call of about pace.CALL_SECONDS, the
#: checkpoint and the outputs of a 500-particle run, and slack for a loaded machine
PROMPT_S = 3.0


def _long_case(tmp_path):
    """The notched bar for LONG_STEPS steps, one history row and one frame at the end (one
    stretch of steps: uncut, a single Numba call), a checkpoint every second of wall time."""
    data = notched_bar(dict(EXPLICIT, duration=None, steps=LONG_STEPS))
    del data["solver"]["duration"]
    data["output"].update(history_every=LONG_STEPS, vtk_frames=1)
    data["run"] = {"checkpoint_every": "1s"}
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _start(tmp_path):
    """A `perifrac run` of the long case, once it has written its first checkpoint (so it is
    stepping, past its imports and compilation)."""
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "perifrac.cli", "run", str(_long_case(tmp_path)), "--quiet"]
        + ["--out", str(out)],
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120  # imports and Numba's cache on a loaded machine
    while not (out / checkpoint.NAME).exists() and time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"the run ended early: {proc.stderr.read()}")
        time.sleep(0.05)
    if not (out / checkpoint.NAME).exists():
        proc.kill()
        proc.wait()
        pytest.fail("no checkpoint within 120 s: the run never reached a safe point")
    return proc, out


def _temporaries(directory):
    return sorted(str(p) for p in directory.rglob("*.tmp"))


def test_sigint_inside_a_long_stretch_stops_promptly(tmp_path):
    proc, out = _start(tmp_path)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail("SIGINT ignored for 60 s")
    waited = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert waited < PROMPT_S, f"{waited:.2f} s from SIGINT to exit"
    assert err.strip().splitlines() == [err.strip()] and "perifrac resume" in err
    ck = checkpoint.load(out)
    assert 0 < ck.meta["step"] < LONG_STEPS
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert _temporaries(out) == []


def test_second_sigint_stops_at_once_in_one_line(tmp_path):
    """Two signals 50 ms apart: exit 130 with one line, no temporary file, and the checkpoint
    on disk complete (it loads and passes resume's checks)."""
    proc, out = _start(tmp_path)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert time.monotonic() - t0 < PROMPT_S
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert _temporaries(out) == []
    from perifrac.case import load_case
    from perifrac.run import check_checkpoint, prepare

    model, dt = prepare(load_case(out / "case.yaml"))
    check_checkpoint(checkpoint.load(out), model, dt, out / "case.yaml")


@pytest.fixture
def handlers():
    """Restore the test process's signal handlers and the interrupt flag after a test that
    runs the CLI in process (it installs its own)."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, h in saved.items():
        signal.signal(s, h)
    run_module.INTERRUPT.clear()


def test_second_sigint_while_writing_a_checkpoint(tmp_path, monkeypatch, capsys, handlers):
    """The two signals arrive while the interrupted run writes its checkpoint (delivered from
    inside np.savez, half a file written): the temporary file goes, the periodic checkpoint
    before it stays, one line, status 130."""
    from perifrac.cli import main

    data = notched_bar(dict(EXPLICIT, duration=5.0e-4))  # 1136 steps
    data["run"] = {"checkpoint_every": 300}
    case = tmp_path / "bar.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    calls = {"n": 0}
    savez = np.savez

    def signalled(f, **arrays):
        calls["n"] += 1
        if calls["n"] == 1:
            return savez(f, **arrays)
        f.write(b"PK\x03\x04 half a zip")
        os.kill(os.getpid(), signal.SIGINT)  # the first: checkpoint and stop
        os.kill(os.getpid(), signal.SIGINT)  # the second: stop now
        pytest.fail("the second signal did not stop the write")

    monkeypatch.setattr(np, "savez", signalled)
    rc = main(["run", str(case), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    monkeypatch.undo()
    assert rc == 130 and len(err) == 1, err
    assert "second signal" in err[0] and "last complete checkpoint" in err[0]
    assert calls["n"] == 2
    assert _temporaries(out) == []
    assert 300 <= checkpoint.load(out).meta["step"] < 600  # the periodic one


def _interrupt_after_last(monkeypatch, module, name, is_last):
    """Wrap ``module.name`` so that INTERRUPT is set, as SIGINT would, once ``is_last(result,
    args)`` says the solver's last step or increment is done."""
    original = getattr(module, name)

    def wrapped(*args, **kw):
        result = original(*args, **kw)
        if is_last(args):
            run_module.INTERRUPT.set()
        return result

    monkeypatch.setattr(module, name, wrapped)


@pytest.mark.parametrize("solver", ["explicit", "damped"])
def test_signal_after_the_last_step_leaves_the_run_completed(tmp_path, monkeypatch, solver):
    import perifrac.loading as loading

    if solver == "explicit":
        data = notched_bar(dict(EXPLICIT, duration=5.0e-4))
        total = 1136  # 5e-4 s at dt = 0.44 us

        def last(args):
            return args[1].step == total  # advance(model, state, ...)

        _interrupt_after_last(monkeypatch, pace_module, "advance", last)
    else:
        data = notched_bar(DAMPED, dx=0.004)  # coarse: the increments, not the physics

        def last(args):
            return args[3] == 1.0  # _apply(relaxer, state, lam_from, lam_to, ...)

        _interrupt_after_last(monkeypatch, loading, "_apply", last)
    try:
        result = run_case(from_mapping(data), tmp_path / "run")
    finally:
        was_set = run_module.INTERRUPT.is_set()
        run_module.INTERRUPT.clear()
    assert was_set  # the signal came, after the last step
    assert result.summary["status"] == "completed"
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "completed"


def test_cutting_stretches_changes_no_bit(tmp_path, monkeypatch):
    """One-step calls (a safe point after every step) give the outputs of the usual calls."""
    data = notched_bar(dict(EXPLICIT, duration=5.0e-4))
    run_case(from_mapping(data), tmp_path / "usual")
    calls = {"n": 0}
    advance = pace_module.advance

    def counted(*args, **kw):
        calls["n"] += 1
        return advance(*args, **kw)

    monkeypatch.setattr(pace_module, "CALL_SECONDS", 0.0)  # every call: one step
    monkeypatch.setattr(pace_module, "advance", counted)
    run_case(from_mapping(data), tmp_path / "cut")
    assert calls["n"] == 1136
    _same_outputs(tmp_path / "usual", tmp_path / "cut")
