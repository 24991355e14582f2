"""What the static solver's platens and crack-face contact (issue 32, item 5) do not take yet
is refused before the run, on one line naming the key, with nothing written: a free impactor
(a mass), a tangent that is not assembled, the post-failure dynamics, and a platen that starts
inside the body. Softening bonds take both now (their solves add the contact's stiffness)."""

from __future__ import annotations

import contextlib
import io

import pytest
import yaml

from perifrac.cli import main
from tests.physics.test_platens import PUNCH, _bar


def _refused(tmp_path, data: dict) -> str:
    """Run ``data`` by the CLI: exit status 2, one error line on stderr (returned), and no
    run directory."""
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", str(case), "--out", str(out), "--quiet"])
    lines = err.getvalue().splitlines()
    assert rc == 2, lines
    assert len(lines) == 1 and lines[0].startswith("perifrac: error: "), lines
    assert not out.exists() or not any(out.iterdir())
    return lines[0].removeprefix("perifrac: error: ")


def _free(data):
    data["impactors"][0]["mass"] = 1.0  # kg


def _softening(data):
    for brittle in ("critical_stretch", "tensile_strength", "fracture_energy"):
        data["material"].pop(brittle, None)  # the brittle law's keys
    # bilinear from s_y = 5e-4 to s_c = 1e-3, as tests/robustness/test_checkpoint.py's
    data["material"]["damage"] = {"law": "bilinear", "elastic_limit": 5.0e-4}
    data["material"]["damage"]["critical_stretch"] = 1.0e-3


def _crack_faces_softening(data):
    # the short-range force without impactors
    data.pop("impactors")
    data["contact"] = {"short_range": True}
    _softening(data)


def _krylov(data):
    # LPS's default tangent is matrix-free (newton-krylov): no matrix to add K_c to
    data["material"].update(model="lps", poissons_ratio=0.3)


def _inside(data):
    # the punch's face a quarter of the bar's height below its top (as explicit refuses it)
    data["impactors"][0]["center"] = [0.01, data["geometry"]["size"][1] * 0.75]


def _post_failure(data):
    data["solver"] = {
        "type": "static",
        "load_control": {"coarse": 0.5, "fine": 0.1, "max": 1.0},
        "post_failure": {"duration": 1.0e-6},
    }


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (_free, "impactors[0].mass"),
        (_krylov, "solver.lps_tangent"),
        (_post_failure, "solver.post_failure"),
        (_inside, "impactors[0].center"),
    ],
)
def test_what_static_platens_do_not_take_is_refused(tmp_path, change, key):
    data = _bar(PUNCH)
    change(data)
    line = _refused(tmp_path, data)
    assert line.startswith(f"{key}: "), line


def test_a_platen_under_static_is_no_longer_refused(tmp_path):
    # before issue 32's item 5, every impactor under a quasi-static solver was refused
    # ("impactors: ... need solver.type explicit"); the static solver now runs the platen
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(_bar(PUNCH)))
    out = tmp_path / "run"
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", str(case), "--out", str(out), "--quiet"])
    assert rc == 0
    header = (out / "history.csv").read_text().splitlines()[0].split(",")
    assert "drive_force" in header and "impactor:platen:fy" in header


@pytest.mark.parametrize("change", [_softening, _crack_faces_softening])
def test_softening_bonds_take_platens_and_crack_face_contact(change):
    # refused before (the secant iteration had no contact); now the bar with a softening
    # law under a punch (or with the short-range force alone) converges to Eq. (19), the
    # punch's force the support's reaction
    import math

    from perifrac.case import from_mapping
    from perifrac.run import run_case

    data = _bar(PUNCH, increments=2)
    change(data)
    if "impactors" not in data:  # the crack faces alone: a displacement drives the bar
        data["sets"]["cap"] = {"boundary": "top"}
        data["boundary_conditions"].append({"type": "displacement", "set": "cap", "uy": -4.0e-5})
    result = run_case(from_mapping(data), None)
    h, m = result.history, result.model
    assert result.summary["status"] == "completed"
    beta = m.settings.solver.beta
    assert h["residual"][-1] <= beta
    force = h["drive_force"][-1]
    assert force > 0.0
    bound = math.sqrt(m.n * m.dim) * beta * force
    assert abs(force - h["reaction_base_y"][-1]) <= bound
