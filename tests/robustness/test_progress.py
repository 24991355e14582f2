"""A running job can be watched: history.csv and series.pvd on disk as it goes, and a line
per load of a critical-load search."""

import perifrac.run.history as history_module
from perifrac.case import from_mapping
from perifrac.run import Recorder, run_case
from tests.robustness.conftest import SEARCH, notched_bar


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
