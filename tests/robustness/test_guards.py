"""Resource guards: memory, disk, work and overwrite, all refused before work starts."""

import shutil
from collections import namedtuple

import pytest
import yaml

from perifrac import resources
from perifrac.case import from_mapping
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.resources import estimate
from tests.conftest import plate_case

Usage = namedtuple("Usage", "total used free")


def _case_file(tmp_path, data=None):
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(data or plate_case()))
    return path


def _run(capsys, *args):
    rc = main([str(a) for a in args])
    return rc, capsys.readouterr().err.strip().splitlines()


def test_estimate_bounds_the_real_model(build):
    data = plate_case()
    est = estimate(from_mapping(data))
    model = build(data)
    assert est.n_particles >= model.n
    assert est.bond_entries >= model.bonds.n_entries


def test_assembled_lps_tangent_counts_its_two_delta_pattern():
    """The 2 mm mode I plate under LPS: the assembled tangent's measured peak, 2319 MB
    (benchmarks/README.md, "The static solver's LPS tangent"), against newton-krylov's 837."""
    from perifrac.case import load_case
    from perifrac.examples import path

    over = ["discretization.dx=0.002", "material.model=lps", "material.poissons_ratio=0.25"]
    mb = {}
    for tangent in ("assembled", "newton-krylov"):
        case = load_case(path("mode1_plate"), [*over, f"solver.lps_tangent={tangent}"])
        mb[tangent] = estimate(case).memory_bytes / 2**20
    # the search's own state (about 100 MB under either tangent) is not in the estimate
    assert mb["assembled"] >= 2319 - 150
    assert mb["newton-krylov"] >= 837 - 150
    assert mb["assembled"] > 2.5 * mb["newton-krylov"]
    bond = load_case(path("mode1_plate"), ["discretization.dx=0.002"])
    assert estimate(bond).memory_bytes / 2**20 == pytest.approx(mb["newton-krylov"])


def test_memory_guard_refuses_and_force_lifts_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(resources, "available_memory", lambda: 2**20)  # 1 MiB free
    case = _case_file(tmp_path)
    out = tmp_path / "run"
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet")
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert "of memory" in err[0] and "available" in err[0] and "GiB" in err[0]
    assert not out.exists()
    rc, err = _run(capsys, "info", case)
    assert rc == EXIT_BAD_INPUT
    assert _run(capsys, "run", case, "--out", out, "--quiet", "--force")[0] == 0


def test_disk_guard(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(shutil, "disk_usage", lambda p: Usage(10, 10, 0))
    out = tmp_path / "run"
    rc, err = _run(capsys, "run", _case_file(tmp_path), "--out", out, "--quiet")
    assert (
        rc == EXIT_BAD_INPUT and "free" in err[0] and err[0].startswith("perifrac: error: output")
    )
    assert not out.exists()


def test_work_bound(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PERIFRAC_MAX_WORK", "1000")
    out = tmp_path / "run"
    rc, err = _run(capsys, "run", _case_file(tmp_path), "--out", out, "--quiet")
    assert rc == EXIT_BAD_INPUT and err[0].startswith("perifrac: error: solver.steps")
    assert not out.exists()


def test_huge_case_refused_before_building(tmp_path, capsys):
    data = plate_case(discretization={"dx": 1e-7, "horizon_factor": 3})
    rc, err = _run(capsys, "validate", _case_file(tmp_path, data))
    assert rc == EXIT_BAD_INPUT and err[0].startswith("perifrac: error: discretization.dx")


def test_overwrite_guard(tmp_path, capsys):
    case = _case_file(tmp_path)
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    keep = out / "notes.txt"
    keep.write_text("mine")
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet")
    assert rc == EXIT_BAD_INPUT and err[0].startswith("perifrac: error: --out")
    # a file perifrac did not write: --overwrite alone refuses, --force writes beside it
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite")
    assert rc == EXIT_BAD_INPUT and "notes.txt" in err[0] and "--force" in err[0]
    assert _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite", "--force")[0] == 0
    assert keep.read_text() == "mine"  # only perifrac's own outputs are replaced
    assert (out / "summary.json").exists()


@pytest.mark.parametrize("arg", ["missing_dir", "empty_dir"])
def test_resume_needs_a_run(tmp_path, capsys, arg):
    target = tmp_path / arg
    if arg == "empty_dir":
        target.mkdir()
    rc, err = _run(capsys, "resume", target)
    assert rc == EXIT_BAD_INPUT and err[0].startswith("perifrac: error: RUN_DIR")


def test_work_bound_on_a_duration(tmp_path, capsys):
    # 1e4 s of dynamics at dt ~ 0.44 us: ~2e10 steps of a ~5000-entry plate, ~1e14 updates
    data = plate_case(solver={"type": "explicit", "duration": 1.0e4})
    out = tmp_path / "run"
    rc, err = _run(capsys, "run", _case_file(tmp_path, data), "--out", out, "--quiet")
    assert rc == EXIT_BAD_INPUT and err[0].startswith("perifrac: error: solver.duration")
    assert not out.exists()


def test_search_increment_bound():
    data = plate_case(
        solver={"type": "static", "load_control": {"coarse": 1.0, "fine": 1e-9, "max": 10.0}}
    )
    with pytest.raises(Exception, match="load_control.max / load_control.fine"):
        from_mapping(data)
