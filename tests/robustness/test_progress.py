"""A running job can be watched: history.csv and series.pvd on disk as it goes, and a line
per load of a critical-load search."""

import perifrac.run.history as history_module
from perifrac.case import from_mapping
from perifrac.run import Recorder, run_case
from tests.robustness.conftest import EXPLICIT, SEARCH, notched_bar


def test_history_and_series_are_on_disk_while_the_run_goes(tmp_path, monkeypatch):
    monkeypatch.setattr(history_module, "STREAM_EVERY", 0.0)  # every sample, not every 2 s
    seen = []
    real = Recorder.safe_point

    def watch(self, state):
        history = self.out_dir / "history.csv"
        lines = history.read_text().count("\n") - 1 if history.exists() else 0
        seen.append((lines, len(self.rows), (self.out_dir / "series.pvd").is_file()))
        return real(self, state)

    monkeypatch.setattr(Recorder, "safe_point", watch)
    run_case(from_mapping(notched_bar(SEARCH)), tmp_path / "bar")
    assert len(seen) >= 3  # a safe point after every load that held
    assert all(lines == rows > 0 for lines, rows, _ in seen)  # every row so far is on disk
    assert all(series for *_, series in seen)  # the first frame is in series.pvd at once


def test_a_search_prints_a_line_per_load(tmp_path, capsys):
    result = run_case(from_mapping(notched_bar(SEARCH)), tmp_path / "bar", quiet=False)
    err = capsys.readouterr().err
    loads = [line for line in err.splitlines() if line.strip().startswith("load ")]
    held = [line for line in loads if ": held," in line]
    # the bar is displacement-driven (2e-5 m per unit load factor): loads in m
    assert held and all(" m: " in line for line in loads)
    # one line per load that held, as many as the history's rows after the initial one, the
    # last at the last stable load
    assert len(held) == len(result.history["step"]) - 1
    last = result.summary["critical_load"]["last_stable"]
    assert held[-1].strip().startswith(f"load {last:.6g} m: held")


def test_off_a_terminal_progress_is_lines_without_carriage_returns(tmp_path, capsys):
    """stderr to a file or a pipe (capsys is neither a terminal): no bar redrawn with
    carriage returns, a line at each tenth of the run's steps (issue 32)."""
    data = notched_bar(EXPLICIT)
    data["solver"]["duration"] = 2.0e-4  # a few hundred steps
    data["solver"]["load_factor"] = {"type": "ramp", "duration": 1.0e-4}
    run_case(from_mapping(data), tmp_path / "bar", quiet=False)
    err = capsys.readouterr().err
    assert "\r" not in err
    tenths = [line for line in err.splitlines() if line.strip().endswith("%)")]
    assert [line.split("(")[-1] for line in tenths] == [f"{p} %)" for p in range(10, 101, 10)]


def test_a_search_bar_shows_its_bound_and_no_time_left(tmp_path, monkeypatch):
    """On a terminal a critical-load search's bar has no total (it stops at the failing
    load, long before its max): no time left to show, the bound named instead."""
    import tqdm

    import perifrac.run.progress as progress

    made = []

    class Bar(tqdm.tqdm):
        def __init__(self, *args, **kwargs):
            made.append(kwargs)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(progress, "_terminal", lambda: True)
    monkeypatch.setattr(tqdm, "tqdm", Bar)
    run_case(from_mapping(notched_bar(SEARCH)), tmp_path / "bar", quiet=False)
    assert made and made[0]["total"] is None
    assert made[0]["desc"] == "(at most 12)"  # SEARCH: max 1.2 in fine steps of 0.1


def test_the_first_run_says_that_the_kernels_compile(tmp_path, capsys, monkeypatch):
    import perifrac.run.progress as progress

    monkeypatch.setattr(progress, "compiled", lambda stem: False)  # as on a fresh machine
    monkeypatch.setattr(progress, "_COMPILE_NOTED", False)
    run_case(from_mapping(notched_bar(SEARCH)), tmp_path / "a", quiet=False)
    run_case(from_mapping(notched_bar(SEARCH)), tmp_path / "b", quiet=False)
    err = capsys.readouterr().err
    assert err.count("compiling kernels (first run only, about a minute)") == 1
