"""A displacement-driven test reports its force (issue 32): the ``drive_force`` column of
history.csv (N, the drive's force along it, positive where the body resists) and the
summary's ``peak_force``, beside the displacement at the peak; a critical-load search that
never fails says so instead of printing None."""

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.cli import main
from perifrac.run import run_case
from tests.robustness.conftest import DAMPED, SEARCH, notched_bar, pulled_bar


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    """The notched bar's damped search under displacement control (it runs to its max, the
    crack growing stably), with its run directory."""
    out = tmp_path_factory.mktemp("peak") / "bar"
    return run_case(from_mapping(notched_bar(SEARCH)), out), out


def test_the_peak_force_is_the_largest_drive_force_and_the_driven_sets_reaction(searched):
    result, _ = searched
    h, peak = result.history, result.summary["peak_force"]
    k = int(np.nanargmax(h["drive_force"]))
    assert peak["value"] == h["drive_force"][k] > 0.0
    assert (peak["unit"], peak["load_unit"]) == ("N", "m")
    assert peak["load"] == h["load"][k] and peak["step"] == h["step"][k]
    # the bar is pulled in +x by its right end alone: the drive's force is that set's
    # reaction, the same sum
    assert h["drive_force"][k] == pytest.approx(h["reaction_right_end_x"][k], rel=1e-12)


def test_a_body_pushed_back_gives_a_positive_drive_force(tmp_path):
    """The right end pushed in -x (compression): the reaction of the set is negative, the
    drive's force along the drive positive, so a load curve of it is not upside down."""
    result = run_case(from_mapping(notched_bar(DAMPED, ux=-2.0e-5)), None)
    h = result.history
    assert h["drive_force"][-1] > 0.0 > h["reaction_right_end_x"][-1]
    assert h["drive_force"][-1] == pytest.approx(-h["reaction_right_end_x"][-1], rel=1e-12)


def test_a_force_driven_case_has_no_drive_force():
    from tests.robustness.conftest import ADR

    result = run_case(from_mapping(pulled_bar(ADR)), None)
    assert "drive_force" not in result.history
    assert "peak_force" not in result.summary


def test_the_terminal_gives_the_peak_force_and_a_search_that_never_failed(searched, capsys):
    _, out = searched
    rc = main(["run", str(out / "case.yaml"), "--out", str(out.parent / "again")])
    assert rc == 0
    text = capsys.readouterr().out
    assert "critical load: none up to the search's max (last stable 2.4e-05 m" in text
    assert "  peak force " in text and " kN at 24 um (the drive's force along it" in text


def test_a_load_curve_may_plot_a_column_negated(tmp_path):
    """``output.load_curve`` names a column with a leading ``-`` to plot it negated (the
    reaction of a set pushed back is negative); the axes carry the columns and units."""
    from perifrac.output import curves

    data = notched_bar(DAMPED, ux=-2.0e-5)
    data["output"].update(plots=True, load_curve={"x": "load", "y": "-reaction_right_end_x"})
    result = run_case(from_mapping(data), tmp_path / "bar")
    assert "load_curve" not in result.summary  # plotted (a skipped curve names its reason)
    assert (tmp_path / "bar" / "load_curve.png").stat().st_size > 1000
    h = result.history
    rows = [dict(zip(h, values, strict=True)) for values in zip(*h.values(), strict=True)]
    curve = curves.chosen(rows, "load", "reaction_right_end_x", ("x", "y"), (1.0, -1.0))
    assert np.all(curve.load[1:] > 0.0) and np.all(curve.displacement[1:] > 0.0)
    assert curves.signed("-reaction_a_y") == (-1.0, "reaction_a_y")
    assert curves.column_label("drive_force", "m", {}) == "drive force (N)"


def test_a_load_curve_of_an_unknown_column_is_refused(tmp_path, capsys):
    import yaml

    data = notched_bar(DAMPED)
    data["output"]["load_curve"] = {"x": "-lod", "y": "drive_force"}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    rc = main(["run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0].startswith("perifrac: error: output.load_curve.x: got '-lod'")
    assert not (tmp_path / "o").exists()


def test_the_peak_force_may_be_a_column_the_case_names(tmp_path, capsys):
    # a force-driven bar (no drive_force) whose case names its held end's reaction, negated
    # (the left end pulls in -x on the body: its reaction is negative), as the peak force
    from tests.robustness.conftest import ADR

    data = pulled_bar(ADR)
    column = "reaction_left_end_x"
    data.setdefault("output", {})["peak_force"] = "-" + column
    result = run_case(from_mapping(data), None)
    h, peak = result.history, result.summary["peak_force"]
    negated = -np.asarray(h[column])
    k = int(np.nanargmax(negated))
    assert peak["value"] == negated[k] > 0.0
    assert peak["column"] == "-" + column and peak["unit"] == "N"
    # an unknown column is refused before the run, naming the key
    data["output"]["peak_force"] = "reaction_nowhere_x"
    (tmp_path / "c.yaml").write_text(__import__("yaml").safe_dump(data))
    rc = main(["run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "output.peak_force: got 'reaction_nowhere_x'" in err
