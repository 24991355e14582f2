"""The command line, its output paths, signals and the Python API under hostile use (issue 33,
"CLI, output paths, signals and Python API"): verify's and bench's outputs go through the run
directory's rules, --overwrite removes only files still as perifrac wrote them, SIGINT is
handled from the first line, a closed stdout, no cache folder, the API's arguments, a stale
interrupt flag, a launcher's environment without its launcher, and an error under --quiet."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

import perifrac.bench as bench
import perifrac.parallel.comm as comm_module
import perifrac.run as run_module
from perifrac import build_model, run_case
from perifrac.case import from_mapping
from perifrac.cli import EXIT_INTERRUPTED, EXIT_RUN_FAILED, main
from perifrac.errors import CaseError, Interrupted
from perifrac.output.rundir import MANIFEST, fingerprint, write_text
from perifrac.run import prepare
from perifrac.verify import runner
from perifrac.verify.records import Record
from tests.conftest import end_loaded_plate, plate_case
from tests.robustness.test_run_dir import _case, _refused, _run, _tree
from tests.robustness.test_signals import _start, _temporaries

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def in_tmp(tmp_path, monkeypatch):
    """Run in tmp_path; the signal handlers and the interrupt flag are put back afterwards."""
    monkeypatch.chdir(tmp_path)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, h in handlers.items():
        signal.signal(s, h)
    run_module.INTERRUPT.clear()


def _manifest(out: Path) -> dict:
    return json.loads((out / MANIFEST).read_text())


# -- verify's folder (items 1 and 3) ------------------------------------------------------------
def _record(case: str, quantity: str = "q") -> Record:
    """A record of a fake study (no run): ours 1, against a reference 1 (closed form)."""
    return Record(case, quantity, 1.0, None, 1.0, "closed form", 0.01, "explicit", 0.0)


@pytest.fixture
def studies(monkeypatch) -> list[str]:
    """slab_tension and slab_compression, each one fake study (a figure and a record, no run):
    verify's folder handling without a verification run. Returns the studies run, in order."""
    ran: list[str] = []

    def study(name):
        def run(ctx):
            ran.append(name)
            write_text(ctx.figure(f"{name}.png"), "not a png")
            return [_record(name)]

        return run

    for name in ("slab_tension", "slab_compression"):
        monkeypatch.setitem(runner.CASES, name, [study(name)])
    return ran


def _verify(capsys, out: Path, *cases: str) -> tuple[int, list[str]]:
    return _run(capsys, "verify", "--fast", *cases, "--out", out)


def _refingerprint(out: Path, rel: str) -> None:
    """Record ``rel``'s content in the manifest as perifrac's own (a file an older perifrac
    wrote in another layout)."""
    data = _manifest(out)
    data["files"][rel] = fingerprint(out / rel)
    (out / MANIFEST).write_text(json.dumps(data))


def test_an_earlier_record_without_its_fields_is_refused_before_any_study(capsys, studies):
    """Item 1: a record of the earlier verify.json that lacks fields was a TypeError after the
    whole study had run; now one line before any study runs, and REPORT.md is kept."""
    out = Path("v")
    assert _verify(capsys, out, "slab_tension")[0] == 0
    data = json.loads((out / "verify.json").read_text())
    del data["records"][0]["dx"]
    (out / "verify.json").write_text(json.dumps(data))
    _refingerprint(out, "verify.json")
    report = (out / "REPORT.md").read_text()
    rc, err = _verify(capsys, out, "slab_compression")  # keeps slab_tension's records
    line = _refused(rc, err, "--out")
    assert "records[0] lacks dx" in line and "verify.json" in line
    assert studies == ["slab_tension"]  # slab_compression's study never ran
    assert (out / "REPORT.md").read_text() == report
    # a value of the wrong kind, and a file that is not JSON
    data["records"][0]["dx"] = "ten"
    (out / "verify.json").write_text(json.dumps(data))
    _refingerprint(out, "verify.json")
    assert "has dx = 'ten'" in _refused(*_verify(capsys, out, "slab_compression"), "--out")
    (out / "verify.json").write_text("{")
    _refingerprint(out, "verify.json")
    assert "not JSON" in _refused(*_verify(capsys, out, "slab_compression"), "--out")
    assert studies == ["slab_tension"]


def test_the_record_fields_checked_are_the_record_s():
    assert set(runner._FIELDS) == set(Record.__dataclass_fields__)
    assert set(runner._OPTIONAL) <= set(runner._FIELDS)


def test_verify_updates_its_own_folder_and_keeps_the_other_cases(capsys, studies):
    out = Path("v")
    assert _verify(capsys, out, "slab_tension")[0] == 0
    (out / "notes.txt").write_text("mine")  # not where verify writes: left alone
    rc, err = _verify(capsys, out, "slab_compression")
    assert rc == 0, err
    assert studies == ["slab_tension", "slab_compression"]
    kept = json.loads((out / "verify.json").read_text())["records"]
    assert [r["case"] for r in kept] == ["slab_tension", "slab_compression"]
    files = _manifest(out)["files"]
    ours = {"verify.json", "REPORT.md", "figures/slab_tension.png", "figures/slab_compression.png"}
    assert set(files) == ours
    assert all(files[rel] == fingerprint(out / rel) for rel in ours)  # as written
    report = (out / "REPORT.md").read_text()
    assert "figures/slab_tension.png" in report and "figures/slab_compression.png" in report
    assert (out / "notes.txt").read_text() == "mine"


def test_verify_says_which_study_runs(capsys, studies):
    """Issue 32: verify printed nothing until its end; now a line as each study starts and
    one as it ends, numbered among all the studies asked for."""
    rc = main(["verify", "--fast", "slab_tension", "slab_compression", "--out", "v"])
    assert rc == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("verify [")]
    assert len(lines) == 4
    assert lines[0] == "verify [1/2] slab_tension: test_cli_outputs.run ..."
    assert lines[1].startswith("verify [1/2] slab_tension: test_cli_outputs.run: 1 quantities")
    assert lines[3].startswith("verify [2/2] slab_compression: ")


@pytest.mark.parametrize("mine", ["REPORT.md", "verify.json", "figures/old.png", "states/a.npz"])
def test_verify_never_replaces_a_file_it_did_not_write(capsys, studies, mine):
    """Item 3: the user's own REPORT.md or verify.json (a folder with no manifest), or a file
    of the user's where verify writes beside an earlier verify's: refused, before any study."""
    out = Path("v")
    path = out / mine
    path.parent.mkdir(parents=True)
    path.write_text("mine")
    before = _tree(Path("."))
    line = _refused(*_verify(capsys, out, "slab_tension"), "--out")
    assert mine in line or "remove them by hand" in line, line
    assert _tree(Path(".")) == before and studies == []
    # beside an earlier verify's files (its manifest does not name this one)
    path.unlink()
    assert _verify(capsys, out, "slab_tension")[0] == 0
    if path.exists():
        return  # REPORT.md and verify.json are verify's own now
    path.write_text("mine")
    before = _tree(Path("."))
    assert mine in _refused(*_verify(capsys, out, "slab_tension"), "--out")
    assert _tree(Path(".")) == before and studies == ["slab_tension"]


def test_verify_never_replaces_its_report_once_the_user_edited_it(capsys, studies):
    out = Path("v")
    assert _verify(capsys, out, "slab_tension")[0] == 0
    (out / "REPORT.md").write_text("my notes on the report")
    line = _refused(*_verify(capsys, out, "slab_tension"), "--out")
    assert "REPORT.md" in line and "not as perifrac wrote them" in line
    assert (out / "REPORT.md").read_text() == "my notes on the report"
    assert studies == ["slab_tension"]


def test_verify_runs_into_run_directories_of_its_own(capsys, monkeypatch):
    """A study's runs (``runs/<tag>``, run directories with their manifests) are theirs to
    check; one with a file of the user's and no manifest is refused."""
    ran = []

    def study(ctx):
        result, _ = ctx.run(from_mapping(plate_case()), "plate")
        ran.append(result.summary["status"])
        return [_record("slab_tension")]

    monkeypatch.setitem(runner.CASES, "slab_tension", [study])
    out = Path("v")
    for _ in range(2):
        rc, err = _verify(capsys, out, "slab_tension")
        assert rc == 0, err
    assert ran == ["completed", "completed"]
    assert "states/plate.npz" in _manifest(out)["files"]
    assert "summary.json" in _manifest(out / "runs" / "plate")["files"]
    mine = out / "runs" / "other" / "data.csv"
    mine.parent.mkdir()
    mine.write_text("1,2")
    assert "runs/other/data.csv" in _refused(*_verify(capsys, out, "slab_tension"), "--out")
    assert ran == ["completed", "completed"] and mine.read_text() == "1,2"


@pytest.mark.parametrize("dx", ["0", "-0.01", "nan", "inf"])
def test_verify_refuses_a_bad_dx_before_making_its_folder(capsys, studies, dx):
    rc, err = _run(capsys, "verify", "--fast", "slab_tension", "--out", "made/v", "--dx", dx)
    assert "positive grid spacing" in _refused(rc, err, "--dx")
    assert not Path("made").exists() and studies == []


# -- bench --json (item 2) ---------------------------------------------------------------------
@pytest.fixture
def benchmark(monkeypatch) -> list[bool]:
    """bench's run replaced by one record (no benchmark runs here); returns its calls."""
    calls: list[bool] = []

    def run_all(quick=False):
        calls.append(quick)
        return [{"case": "fake", "bond_entries_per_s": 1.0}]

    monkeypatch.setattr(bench, "run_all", run_all)
    return calls


def test_bench_json_that_cannot_be_written_is_refused_before_the_benchmark(
    tmp_path, capsys, benchmark
):
    outside = tmp_path / "outside.json"
    outside.write_text("precious")
    Path("adir").mkdir()
    Path("link.json").symlink_to(outside)
    Path("dangling.json").symlink_to(tmp_path / "nowhere" / "x.json")
    for path in ("nodir/x.json", "adir", "link.json", "dangling.json", "/dev/null"):
        before = _tree(tmp_path)
        rc, err = _run(capsys, "bench", "--quick", "--json", path)
        _refused(rc, err, "--json")
        assert _tree(tmp_path) == before and benchmark == []
    assert outside.read_text() == "precious"


def test_bench_json_is_written_atomically(capsys, benchmark):
    Path("b.json").write_text("earlier")
    rc, err = _run(capsys, "bench", "--quick", "--json", "b.json")
    assert rc == 0, err
    assert json.loads(Path("b.json").read_text()) == [{"case": "fake", "bond_entries_per_s": 1.0}]
    assert benchmark == [True] and not list(Path(".").glob(".b.json.*"))


# -- --overwrite and the manifest's fingerprints (item 4) ---------------------------------------
def test_overwrite_keeps_a_case_yaml_the_user_edited(tmp_path, capsys):
    case = _case(tmp_path)
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    (out / "case.yaml").write_text((out / "case.yaml").read_text() + "# my edit\n")
    before = _tree(tmp_path)
    line = _refused(*_run(capsys, "run", case, "--out", out, "--quiet", "--overwrite"), "--out")
    assert "case.yaml" in line and "not as perifrac wrote them" in line
    assert _tree(tmp_path) == before
    assert (out / "case.yaml").read_text().endswith("# my edit\n")


@pytest.mark.parametrize("name", ["notes.txt", "mine.png"])
@pytest.mark.parametrize("recorded", ["none", "made up"])
def test_overwrite_keeps_a_user_file_an_edited_manifest_names(tmp_path, capsys, name, recorded):
    """The user's file, named in the manifest by hand: with no fingerprint (even under an
    output's name, ``*.png``) or a made-up one, it is not removed."""
    case = _case(tmp_path)
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    (out / name).write_text("mine")
    data = _manifest(out)
    data["files"][name] = None if recorded == "none" else {"size": 4, "sha256": "0" * 64}
    (out / MANIFEST).write_text(json.dumps(data))
    before = _tree(tmp_path)
    line = _refused(*_run(capsys, "run", case, "--out", out, "--quiet", "--overwrite"), "--out")
    assert name in line
    assert _tree(tmp_path) == before and (out / name).read_text() == "mine"


def test_overwrite_removes_the_files_still_as_perifrac_wrote_them(tmp_path, capsys):
    """Fingerprints for what rank 0 writes; none for the checkpoint (np.savez's own writer);
    an older manifest (format 1, names alone) is still replaced."""
    case = _case(tmp_path, run={"checkpoint_every": 5})
    out = tmp_path / "run"
    assert _run(capsys, "run", case, "--out", out, "--quiet")[0] == 0
    files = _manifest(out)["files"]
    assert files["checkpoint.npz"] is None and (out / "checkpoint.npz").is_file()
    for rel in ("case.yaml", "summary.json", "history.csv", "vtk/frame_00000.vtu"):
        assert files[rel] == fingerprint(out / rel), rel
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite")
    assert rc == 0, err
    data = _manifest(out)
    data.update(format=1, files=sorted(data["files"]))
    (out / MANIFEST).write_text(json.dumps(data))
    rc, err = _run(capsys, "run", case, "--out", out, "--quiet", "--overwrite")
    assert rc == 0, err
    assert _manifest(out)["format"] == 2


# -- SIGINT (item 5) -----------------------------------------------------------------------------
#: the command as the ``perifrac`` script runs it (pyproject's [project.scripts])
ENTRY = [sys.executable, "-c", "import sys, perifrac_entry; sys.exit(perifrac_entry.main())"]


def _mapped(pid: int, library: str) -> bool:
    """Whether the process has loaded a shared library whose path holds ``library``."""
    try:
        return library in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads /proc/PID/maps")
@pytest.mark.parametrize("library", ["numpy", "llvmlite"])
def test_sigint_during_the_imports_is_one_line(tmp_path, library):
    """SIGINT while ``import perifrac`` loads numpy, then Numba's llvmlite (seen in the
    process's memory map: certainly inside the imports): one line and status 130, no
    traceback. About 2 s: a fresh interpreter's imports."""
    case = _case(tmp_path)
    proc = subprocess.Popen(
        [*ENTRY, "validate", str(case)], stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 60
    while not _mapped(proc.pid, library) and proc.poll() is None:
        assert time.monotonic() < deadline, f"{library} never loaded"
        time.sleep(0.002)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert err.strip() == "perifrac: stopped by a signal" and out == ""


def test_a_third_signal_is_ignored_while_the_second_stops_the_run():
    """The second signal stops at once; further ones are ignored until the one line is out
    (a third one used to take the default action: the process ended by the signal, rc -2,
    with no word)."""
    import perifrac.cli as cli

    cli._install_handlers()
    cli._on_signal(signal.SIGINT, None)  # the first: checkpoint at the next safe point
    assert run_module.INTERRUPT.is_set()
    with pytest.raises(KeyboardInterrupt):
        cli._on_signal(signal.SIGINT, None)  # the second: stop now
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN


def test_three_quick_sigints_end_in_one_line(tmp_path):
    """Three signals 20 ms apart during a run: status 130 and one line, whichever of them
    the run saw apart (Python runs a handler once for signals that came during one Numba
    call). About 4 to 8 s on the 2 shared cores (measured): the long run's start, to its
    first checkpoint (tests/robustness/test_signals.py)."""
    proc, out = _start(tmp_path)
    for _ in range(3):
        proc.send_signal(signal.SIGINT)
        time.sleep(0.02)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_INTERRUPTED, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert _temporaries(out) == []


def test_main_puts_the_callers_handlers_back(tmp_path, capsys):
    def mine(signum, frame):
        pass

    signal.signal(signal.SIGINT, mine)
    assert _run(capsys, "validate", _case(tmp_path))[0] == 0
    assert signal.getsignal(signal.SIGINT) is mine


def test_sigint_before_the_run_is_one_line(tmp_path, capsys, monkeypatch):
    """A KeyboardInterrupt where main has not yet reached its handling (the parser, here)."""
    import perifrac.cli as cli

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_parser", interrupted)
    rc, err = _run(capsys, "validate", _case(tmp_path))
    assert rc == EXIT_INTERRUPTED and err == ["perifrac: stopped by a signal"]


# -- a closed stdout (item 6) --------------------------------------------------------------------
@pytest.mark.parametrize("command", ["info", "validate"])
def test_closed_stdout_works(tmp_path, capsys, monkeypatch, command):
    """`perifrac info CASE >&-`: Python's sys.stdout is None; the report is dropped."""
    case = _case(tmp_path)
    monkeypatch.setattr(sys, "stdout", None)
    rc = main([command, str(case)])
    err = capsys.readouterr().err
    assert rc == 0 and "Traceback" not in err, err


# -- no folder for Numba's cache (item 7) --------------------------------------------------------
def test_no_writable_cache_folder_still_validates(tmp_path):
    """HOME, XDG_CACHE_HOME and the temporary folder all unwritable (under a regular file, so
    even for root): the kernels compile without a cache, with one warning, instead of
    "cannot cache function". About 5 to 8 s on the 2 shared cores (measured): the build's
    kernels compile anew, without a cache."""
    blocked = tmp_path / "a file"
    blocked.write_text("")
    case = _case(tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env.update(HOME=str(blocked / "home"), XDG_CACHE_HOME=str(blocked / "cache"))
    env.update(TMPDIR=str(blocked / "tmp"), PYTHONPATH=str(ROOT / "src"))
    code = (
        "import sys, tempfile\n"
        f"tempfile.tempdir = {str(blocked / 'tmp')!r}  # else /tmp, which root can write\n"
        "import perifrac\n"
        "from perifrac.cli import main\n"
        "print(perifrac.numba_cache.CACHE.how)\n"
        "sys.exit(main(['validate', sys.argv[1]]))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(case)], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[0] == "off" and "valid" in done.stdout
    assert "cannot cache" not in done.stderr and done.stderr.count("NUMBA_CACHE_DIR") == 1


# -- the Python API (item 8) ---------------------------------------------------------------------
@pytest.mark.parametrize("value", [None, 3, [], b"case.yaml"])
def test_api_refuses_what_is_not_a_case(value):
    for entry in (run_case, build_model, prepare):
        with pytest.raises(TypeError, match="case must be a perifrac.Case, a mapping"):
            entry(value)


@pytest.mark.filterwarnings("ignore::perifrac.errors.CaseWarning")  # the plate has no load
def test_api_takes_a_case_file_or_a_mapping(tmp_path):
    path = _case(tmp_path)
    assert run_case(str(path)).summary["status"] == "completed"
    assert run_case(path).summary["status"] == "completed"
    assert run_case(plate_case()).summary["status"] == "completed"
    assert build_model(path).n_global == 200  # 20 x 10 at dx = 2 mm (plate_case)
    with pytest.raises(CaseError, match="case: got 'e2d.yaml'; must be a readable file"):
        run_case("e2d.yaml")
    with pytest.raises(CaseError, match="geometry"):
        run_case({"name": "x"})


def test_api_checks_a_model_copy_again():
    """``model_copy(update=...)`` skips pydantic's checks: the entry points check again."""
    case = from_mapping(plate_case())
    bad = case.model_copy(update={"discretization": 5})
    for entry in (run_case, build_model, prepare):
        with pytest.raises(CaseError, match="discretization: got 5"):
            entry(bad)
    raw = case.model_copy(update={"discretization": {"dx": 0.004, "horizon_factor": 3}})
    assert build_model(raw).n_global == 50  # 10 x 5 at dx = 4 mm: validated, not a raw dict


def test_a_stale_interrupt_flag_is_no_signal():
    run_module.INTERRUPT.set()  # left by an earlier run in this process
    case = from_mapping(plate_case(solver={"type": "explicit", "steps": 10}))
    assert run_case(case).summary["status"] == "completed"
    # a caller's own preparation: the flag stands, and the message says nothing was written
    prepared = prepare(case)
    run_module.INTERRUPT.set()
    with pytest.raises(Interrupted, match="no checkpoint written"):
        run_case(case, prepared=prepared)


# -- a launcher's environment without its launcher (item 9) --------------------------------------
class _OneRank:
    """mpi4py's COMM_WORLD of a process started without a launcher: one rank."""

    def Get_rank(self):
        return 0

    def Get_size(self):
        return 1

    def Dup(self):
        return self


def test_pmi_size_without_a_launcher_warns(tmp_path, capsys, monkeypatch):
    import types

    fake = types.ModuleType("mpi4py")
    fake.MPI = types.SimpleNamespace(COMM_WORLD=_OneRank())
    monkeypatch.setitem(sys.modules, "mpi4py", fake)
    monkeypatch.setattr(comm_module, "_WORLD", None)
    monkeypatch.setenv("PMI_SIZE", "2")
    rc, err = _run(capsys, "validate", _case(tmp_path, output={"vtk": False, "plots": False}))
    assert rc == 0
    launch = [line for line in err if "PMI_SIZE" in line]
    assert launch == [line for line in err if "MPI" in line] and len(launch) == 1, err
    assert launch[0].startswith("perifrac: warning: PMI_SIZE=2 announces an MPI job of 2")
    assert "the run is serial" in launch[0]


# -- an error under --quiet (item 10) ------------------------------------------------------------
def test_a_static_solve_that_fails_says_so_under_quiet(tmp_path, capsys):
    """LPS at nu = 0.4999, nearly incompressible: CG does not converge (measured: rtol 5e-8 not
    reached in 200 iterations at dx = 2 mm). --quiet drops progress, never the error."""
    data = end_loaded_plate({"type": "static"})
    data["dimension"] = "plane_strain"
    data["material"].update(model="lps", poissons_ratio=0.4999)
    case = tmp_path / "lps.yaml"
    case.write_text(yaml.safe_dump(data))
    rc, err = _run(capsys, "run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == EXIT_RUN_FAILED and len(err) == 1, err
    assert err[0].startswith("perifrac: error: plate: not_converged: the linear solve failed")
