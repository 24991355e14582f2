"""Every material meets the material contract (issue 28): the bond-based model, LPS, material
blocks (s0 per bond entry) and the tests' own linearised spring (tests/unit/material/
spring.py, which supplies no tangent: the static solver takes its finite-difference one).

Each runs the notched bar of the robustness tests (tests/robustness/conftest.py: clamped on
the left, pulled on the right, a bond breaking at s = 1e-3) under every solver, a
checkpoint's round trip (an explicit run interrupted at a safe point and resumed gives the
uninterrupted run's outputs bit for bit) and two MPI ranks (the serial run's bits). The
quasi-static solvers reach one equilibrium."""

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.damage.interface import DamageModel
from perifrac.errors import Interrupted
from perifrac.material.interface import AssembledTangent, Material, MatrixFreeTangent
from perifrac.output import checkpoint
from perifrac.run import prepare, run_case
from perifrac.solvers.forcing import evaluate_force
from tests.parallel.test_mpi import HAVE_MPI4PY, MPIEXEC, ROOT, SRC, _fields
from tests.robustness.conftest import ADR, DAMPED, notched_bar
from tests.robustness.test_checkpoint import _patch_safe_points, _same_outputs
from tests.unit.material import spring  # noqa: F401  (registers material.model: spring)

#: the bar's spacing, m: 25 x 5 particles, twice the robustness tests' 2 mm (a fast test)
DX = 0.004
#: the quasi-static pull, m: strain 5e-5 over the bar, 1/20 of s0, so that the notch's tip
#: (a stretch a few times the mean) stays intact and the equilibria compare elastic ones
UX = 5.0e-6
#: the static solver at the quasi-static solvers' load steps (tests/robustness/conftest.py)
STATIC = {"type": "static", "beta": 1e-8, "increments": 4}
#: the relaxation solvers to a tighter Eq. (19) than the robustness tests', so that the
#: equilibria they reach can be compared with the static solver's
RELAXED = {"beta": 1e-7, "max_steps_per_increment": 200_000}
#: explicit dynamics: half of the robustness tests' ramp (EXPLICIT), ux = 1.5e-4 m, a strain
#: of 1.5 s0 (the notch breaks)
SHORT = {
    "type": "explicit",
    "duration": 1.0e-3,
    "load_factor": {"type": "ramp", "duration": 2.0e-3},
}
SOLVERS = {
    "explicit": SHORT,
    "damped": DAMPED | RELAXED,
    "adr": ADR | RELAXED,
    "static": STATIC,
}
#: the blocks' case: the right half a block of twice the critical stretch, so that s0 is one
#: per bond entry (the interface's the mean of the two)
BLOCK = {"name": "right", "set": "right_half", "material": {
    "critical_stretch": {"source": "value", "value": 2.0e-3}}}  # fmt: skip


def _data(material: str, solver: dict) -> dict:
    data = notched_bar(solver, dx=DX, ux=None if solver["type"] == "explicit" else UX)
    if material == "lps":
        data["material"] |= {"model": "lps", "poissons_ratio": 0.25}
    if material == "spring":  # registered by tests/unit/material/spring.py
        data["material"] |= {"model": "spring"}
    if material in SOFTENING:  # bilinear softening, s_y half of notched_bar's s0 (= s_c)
        data["material"].pop("critical_stretch")
        data["material"]["damage"] = {"law": "bilinear", "elastic_limit": 5.0e-4,
                                      "critical_stretch": 1.0e-3}  # fmt: skip
        if material == "lps_softening":
            data["material"] |= {"model": "lps", "poissons_ratio": 0.25}
    if material == "blocks":
        data["sets"]["right_half"] = {"box": {"lower": [0.05, 0.0], "upper": [0.1, 0.02]}}
        data["blocks"] = [BLOCK]
        data["interface"] = {"rule": "mean"}
    return data


def _prepared(material: str, solver: dict):
    case = from_mapping(_data(material, solver))
    model, dt = prepare(case)
    return case, model, dt


#: the softening law (issue 29) on the bond-based model and on LPS: the static solver does not
#: take it yet (it refuses), so these run the other solvers
SOFTENING = ("softening", "lps_softening")
MATERIALS = ["bond", "lps", "blocks", "spring", *SOFTENING]


def _solvers(material: str) -> list[str]:
    """The solvers a material runs here: all, but the softening ones explicit dynamics and ADR
    (the static solver refuses them; damped relaxes the same elastic pull as ADR does, and
    the suite's time is kept)."""
    if material in SOFTENING:
        return ["explicit", "adr"]
    return list(SOLVERS)


@pytest.mark.parametrize("material", MATERIALS)
def test_meets_the_protocol(material):
    _, model, _ = _prepared(material, ADR if material in SOFTENING else STATIC)
    mat = model.material
    assert isinstance(mat, Material)
    assert isinstance(mat.damage, DamageModel)
    # LPS assembles its tangent (solver.lps_tangent: assembled) and applies it without a
    # matrix (newton-krylov); the spring does neither
    assert isinstance(mat, AssembledTangent) == (material != "spring")
    assert isinstance(mat, MatrixFreeTangent) == (material in ("lps", "lps_softening"))
    if material == "blocks":
        assert isinstance(mat.damage, CriticalStretch) and mat.damage.per_entry
    assert mat.summary()["model"] == mat.model
    assert mat.critical_stretch == pytest.approx(1.0e-3)  # notched_bar's s0, the smallest


def test_a_non_material_is_refused_by_name():
    model = build_model(from_mapping(_data("bond", STATIC)))
    with pytest.raises(TypeError, match="is not a perifrac Material: it lacks"):
        dataclasses.replace(model, material=object())


@pytest.mark.parametrize("material", MATERIALS)
def test_forces_balance(material):
    """Newton's third law: the internal forces of a random displacement sum to zero."""
    _, model, _ = _prepared(material, ADR if material in SOFTENING else STATIC)
    rng = np.random.default_rng(7)
    u = 1e-6 * rng.standard_normal((model.n, model.dim))  # m, about 1e-3 dx
    f = evaluate_force(model, u, model.bonds.state0) * model.volume
    assert np.abs(f.sum(axis=0)).max() <= 1e-10 * np.abs(f).sum()


@pytest.fixture(scope="module")
def runs():
    """Every material under every solver, no outputs."""
    out = {}
    for material in MATERIALS:
        for name in _solvers(material):
            case, model, dt = _prepared(material, SOLVERS[name])
            out[material, name] = run_case(case, None, prepared=(model, dt))
    return out


@pytest.mark.parametrize("material", MATERIALS)
@pytest.mark.parametrize("solver", list(SOLVERS))
def test_runs_under_every_solver(runs, material, solver):
    if solver not in _solvers(material):
        pytest.skip("softening bonds run explicit and adr here (the static solver refuses them)")
    result = runs[material, solver]
    assert result.summary["status"] == "completed"
    assert np.isfinite(result.state.u).all()
    moved = result.summary["max_abs_displacement"]["ux"]
    if solver == "explicit":  # pulled to 1.5e-4 m, strain 1.5 s0: it breaks
        assert moved >= 1.5e-4 and result.summary["broken_bonds"] > 0
    else:  # pulled to UX, elastic, the right end the farthest
        assert moved == pytest.approx(UX, rel=1e-12)
        assert result.summary["broken_bonds"] == 0


@pytest.mark.parametrize("material", MATERIALS)
def test_quasi_static_solvers_reach_one_equilibrium(runs, material):
    """The relaxation solvers end within Eq. (19)'s beta of the static solver's equilibrium:
    their displacement agrees with it to 1e-5 of its largest (beta 1e-7 on the forces, times
    the bar's condition, ~(L / dx)^2 = 625 for a 25-particle bar, bounds it by 6e-5;
    measured: 9e-7 at most, ADR on the bond-based bar)."""
    if material in SOFTENING:
        pytest.skip("one quasi-static solver (adr) for softening bonds here")
    ref = runs[material, "static"].state.u
    scale = np.abs(ref).max()
    for solver in ("damped", "adr"):
        u = runs[material, solver].state.u
        assert np.abs(u - ref).max() <= 1e-5 * scale, solver


def test_the_static_solver_takes_the_springs_tangent_by_differences(runs):
    """The spring supplies no tangent: the static solver applies A v by differences of the
    force, preconditioned by the same differences on the bonds' pattern, which for a pairwise
    law is A itself: CG converges in one iteration per solve."""
    info = runs["spring", "static"].summary["solver_info"]
    assert info["tangent"] == "finite-difference"
    solves = runs["spring", "static"].summary["steps"]
    assert info["krylov_iterations"] <= solves


@pytest.mark.parametrize("material", MATERIALS)
def test_checkpoint_round_trip(tmp_path, monkeypatch, material):
    """An explicit run interrupted at a safe point and resumed from its checkpoint equals the
    uninterrupted one, bit for bit (the state's kept fields and the damage history)."""
    case, model, dt = _prepared(material, SHORT)
    whole = tmp_path / "whole"
    with monkeypatch.context() as m:
        count = _patch_safe_points(m)
        run_case(case, whole, prepared=(model, dt))
    part = tmp_path / "part"
    case, model, dt = _prepared(material, SHORT)
    with monkeypatch.context() as m:
        _patch_safe_points(m, max(1, count["n"] // 2))
        with pytest.raises(Interrupted):
            run_case(case, part, prepared=(model, dt))
    case, model, dt = _prepared(material, SHORT)
    ck = checkpoint.load(part)
    run_case(case, part, prepared=(model, dt), resume=ck)
    _same_outputs(whole, part)


@pytest.mark.skipif(
    not (HAVE_MPI4PY and Path(MPIEXEC).is_file()),
    reason="needs mpi4py and mpiexec (pip install 'perifrac[mpi]')",
)
def test_two_ranks_give_the_serial_bits(tmp_path):
    """Every material's explicit run on 2 ranks (one launch of tests/parallel/mpi_driver.py)
    gives the serial run's displacement and damage bit for bit."""
    cmds = []
    for material in MATERIALS:
        data = _data(material, SHORT)
        path = tmp_path / f"{material}.yaml"
        path.write_text(yaml.safe_dump(data))
        run_case(from_mapping(data), tmp_path / material / "serial")
        cmds += ["run", str(path), "--out", str(tmp_path / material / "mpi"), "--quiet", "--"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, ROOT]))
    driver = str(Path(ROOT) / "tests" / "parallel" / "mpi_driver.py")
    out = subprocess.run(
        [MPIEXEC, "-n", "2", sys.executable, driver, *cmds],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1])["codes"] == [0] * len(MATERIALS)
    for material in MATERIALS:
        serial, mpi = _fields(tmp_path / material / "serial"), _fields(tmp_path / material / "mpi")
        for key in ("displacement", "damage"):
            assert np.array_equal(serial[key], mpi[key]), (material, key)
        assert serial["damage"].max() > 0.0, material  # bonds broke
