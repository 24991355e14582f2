"""What a plain install gets: the example case files, the documentation pages, the licence,
an import that works off Linux and leaves the environment alone, and a static solver without
the optional extras."""

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import types
import zipfile
from pathlib import Path

import numpy as np
import pytest

from perifrac import examples, manual, process
from perifrac.case import from_mapping
from perifrac.run import run_case
from perifrac.solvers import linear
from tests.robustness.conftest import notched_bar

ROOT = Path(__file__).resolve().parents[2]
PACKAGE_EXAMPLES = ROOT / "src" / "perifrac" / "examples"
#: pyproject.toml's build-system: the SPDX licence string needs setuptools 77
SETUPTOOLS_NEEDED = (77, 0)
#: shipped examples that ``perifrac verify`` does not run, and why (each has its own test)
NOT_VERIFIED = {
    # a mesh body with no verify study: tests/physics/test_bar_mesh_3d.py checks it
    "bar_mesh_3d",
    # LAMMPS's PERI deck: benchmarks/bench_lammps_indenter.py runs it beside LAMMPS (needs
    # lmp); tests/physics/test_contact.py runs its first 60 steps
    "peri_indenter",
    # a dynamic three-point bend without a closed form for its whole curve (docs/theory.md
    # section 5); tests/physics/test_three_point_bend.py runs it at dx = 10 mm
    "three_point_bend",
    # specimens as a laboratory tests them, on platens alone (issue 32):
    # tests/verification/test_lab_specimens.py runs both (slow)
    "pmma_disc",
    "senb_platens",
    # the L-panel's static path (issue 30, a first step, 5 min): tests/physics/
    # test_static_softening.py runs it (slow) against the explicit panel's peak
    "l_panel_static",
    # Petersson's beam on the static path against the cohesive reference: tests/physics/
    # test_static_softening.py (slow)
    "petersson_beam",
}
#: the variables `import perifrac` set before (issue 19, item 22)
RUNTIME_VARIABLES = ("OMP_WAIT_POLICY", "MKL_CBWR")


def _setuptools_version() -> tuple[int, int]:
    major, minor = importlib.metadata.version("setuptools").split(".")[:2]
    return int(major), int(minor)


def _run_python(code: str, env: dict, cwd: Path) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.skipif(
    _setuptools_version() < SETUPTOOLS_NEEDED,
    reason="building the wheel needs setuptools>=77 (pip install -e '.[test]' brings it)",
)
def test_wheel_ships_the_examples_and_docs_and_verify_reads_them_from_it(tmp_path):
    """A wheel built from the sources holds every example, every page of docs/ (setup.py's
    step) and the licence; verify's cases load from that installed copy, away from the
    repository, and so do ``perifrac examples --copy`` and ``perifrac docs`` (issue 32)."""
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    junk = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "src", source / "src", ignore=junk)
    shutil.copytree(ROOT / "docs", source / "docs", ignore=shutil.ignore_patterns("figures"))
    dist = tmp_path / "dist"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation"]
        + ["--no-index", "-w", str(dist), str(source)],
        check=True,
        capture_output=True,
    )
    (wheel,) = dist.glob("perifrac-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        yamls = [n for n in names if n.startswith("perifrac/examples/") and n.endswith(".yaml")]
        shipped = sorted(Path(n).stem for n in yamls)
        assert shipped == sorted(p.stem for p in PACKAGE_EXAMPLES.glob("*.yaml"))
        assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
        pages = sorted(n.removeprefix("perifrac/docs/") for n in names if "/docs/" in n)
        assert pages == sorted(p.name for p in (ROOT / "docs").glob("*.md"))
        site = tmp_path / "site"
        zf.extractall(site)  # a pure-Python wheel installs by unpacking

    work = tmp_path / "elsewhere"  # no examples/ folder here
    work.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))
    code = (
        "import json, perifrac\n"
        "from perifrac.verify.context import Context\n"
        "from perifrac.verify.runner import CASES\n"
        "ctx = Context(out=None, fast=True)\n"
        "names = {n: ctx.case(n).name for n in CASES}\n"
        "print(json.dumps({'file': perifrac.__file__, 'names': names}))\n"
    )
    got = json.loads(_run_python(code, env, work))
    assert Path(got["file"]).is_relative_to(site)
    assert sorted(got["names"]) == sorted(set(shipped) - NOT_VERIFIED)

    code = (
        "from perifrac.cli import main\n"
        "assert main(['examples', '--copy', 'ex', 'cantilever_elastic']) == 0\n"
        "assert main(['docs', 'tutorial']) == 0\n"
    )
    out = _run_python(code, env, work)
    assert out.startswith("ex/cantilever_elastic.yaml\n")  # the path as given
    assert out.endswith(manual.text("tutorial"))  # the page as the checkout's docs/ has it
    copied = (work / "ex" / "cantilever_elastic.yaml").read_text()
    assert copied == (PACKAGE_EXAMPLES / "cantilever_elastic.yaml").read_text()


def test_repository_examples_are_the_package_copy():
    """One copy of each case file: the repository's examples/ is a link to the package's."""
    assert (ROOT / "examples").resolve() == PACKAGE_EXAMPLES.resolve()
    assert examples.path("mode1_plate") == PACKAGE_EXAMPLES / "mode1_plate.yaml"
    assert examples.names() == sorted(p.stem for p in PACKAGE_EXAMPLES.glob("*.yaml"))


def test_import_works_without_resource_and_leaves_the_environment_alone(tmp_path):
    """Windows has no ``resource`` module: import perifrac and run a tiny case without it;
    neither the import nor a PARDISO solve sets a variable, while MKL's own API still gets
    the reproducible mode."""
    env = {k: v for k, v in os.environ.items() if k not in RUNTIME_VARIABLES}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), str(ROOT)])
    code = (
        "import json, os, sys\n"
        "sys.modules['resource'] = None  # as on Windows: importing it fails\n"
        "before = dict(os.environ)\n"
        "import perifrac\n"
        "from perifrac.process import peak_rss_mb\n"
        "from perifrac.solvers import linear\n"
        "after_import = dict(os.environ)\n"
        "mode = None\n"
        "if linear.available('pardiso'):\n"
        "    import scipy.sparse as sp\n"
        "    f = linear.factor('pardiso', sp.diags([2.0, 3.0, 4.0]).tocsr())\n"
        "    mode = f._solver.libmkl.MKL_CBWR_Get(1)  # mkl_cbwr.h: MKL_CBWR_BRANCH\n"
        "print(json.dumps({'import': after_import == before, 'solve': dict(os.environ) == before,"
        " 'rss': peak_rss_mb(), 'mode': mode}))\n"
    )
    got = json.loads(_run_python(code, env, tmp_path))
    assert got["import"] and got["solve"]
    assert got["rss"] is None
    if linear.available("pardiso"):
        assert got["mode"] == linear.MKL_CBWR_AUTO


@pytest.mark.parametrize(
    ("platform", "maxrss", "mib"),
    # getrusage(2): ru_maxrss in KiB on Linux, in bytes on macOS; 3 MiB either way
    [("linux", 3 * 1024, 3.0), ("darwin", 3 * 1024 * 1024, 3.0)],
)
def test_peak_rss_units_per_platform(monkeypatch, platform, maxrss, mib):
    fake = types.SimpleNamespace(
        RUSAGE_SELF=0, getrusage=lambda who: types.SimpleNamespace(ru_maxrss=maxrss)
    )
    monkeypatch.setitem(sys.modules, "resource", fake)
    monkeypatch.setattr(sys, "platform", platform)
    assert process.peak_rss_mb() == mib


def test_cli_sets_its_defaults_only_where_unset():
    env = {"OMP_WAIT_POLICY": "ACTIVE"}
    process.apply_cli_environment(env)
    assert env == {"OMP_WAIT_POLICY": "ACTIVE"}
    env = {}
    process.apply_cli_environment(env)
    assert env == process.CLI_ENVIRONMENT


def _static_bar() -> dict:
    # the notched bar pulled by 2e-5 m, one static load step, with the solver picked by size
    data = notched_bar({"type": "static", "linear_solver": "auto"}, dx=0.004)
    data["output"] = {"vtk": False, "plots": False}
    return data


def test_static_solver_without_pypardiso_or_pyamg(monkeypatch):
    """Neither extra installed: ``auto`` takes scipy's SuperLU at any size, and it solves
    the case as the optional solvers do."""
    with_extras = run_case(from_mapping(_static_bar()))
    for module in ("pypardiso", "pyamg", "sksparse"):
        monkeypatch.setitem(sys.modules, module, None)  # import fails, find_spec finds none
    assert not any(linear.available(n) for n in ("pardiso", "amg-cg", "cholmod"))
    assert linear.choose("auto", linear.SPLU_MAX_DOF + 1) == "splu"
    with pytest.raises(ValueError, match="pardiso"):
        linear.choose("pardiso", 10)

    bare = run_case(from_mapping(_static_bar()))
    s = bare.summary
    assert s["status"] == "completed"
    assert s["solver_info"]["linear_solver"] == "splu"
    assert s["residual"] <= 1e-4  # the case's beta, paper Eq. (19)
    assert np.abs(bare.state.u).max() > 0.0
    # another factorisation of the same matrices: the same displacements to round-off
    scale = np.abs(with_extras.state.u).max()
    np.testing.assert_allclose(bare.state.u, with_extras.state.u, rtol=0, atol=1e-9 * scale)


def test_version_is_pyproject_s():
    import tomllib

    from perifrac.version import __version__

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert __version__ == project["version"]
