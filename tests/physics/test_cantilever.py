"""Short simulations against loose analytic bands, on every commit (the verify suite goes to
the paper's resolution)."""

import json

import meshio
import numpy as np
import pytest

from perifrac.reference.closed_forms import timoshenko_tip_deflection


@pytest.fixture
def cantilever(cantilever_damped):
    return cantilever_damped


def test_timoshenko_closed_form_value():
    # paper Eq. (26) with E = 22 GPa, nu = 1/3, L = 1, H = 0.2, t = 1, F = 1 kN: 2.364e-5 m
    assert timoshenko_tip_deflection(1000.0, 1.0, 0.2, 22e9, 1.0 / 3.0) == pytest.approx(
        2.3636e-5, rel=1e-4
    )


def test_tip_deflection_near_timoshenko(cantilever):
    result, _ = cantilever
    s = result.summary
    assert s["status"] == "completed"
    ref = timoshenko_tip_deflection(-1000.0, 1.0, 0.2, 22e9, 1.0 / 3.0)
    tip = s["probes"]["tip"]["uy"]
    # dx = 10 mm (m = 3, so delta = 30 mm against H = 200 mm): measured +2.1 %;
    # a loose band of 3 % here, the verify suite checks dx = 1-4 mm against FEM
    assert tip / ref == pytest.approx(1.0, abs=0.03)
    assert s["residual"] <= 5e-7  # paper Eq. (19), beta = 5e-7


def test_equilibrium_reaction_balances_load(cantilever):
    result, out = cantilever
    rows = (out / "history.csv").read_text().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(","), strict=True))
    # the clamp carries the 1 kN tip load at equilibrium, to the Eq. (19) tolerance
    assert float(last["reaction_clamp_y"]) == pytest.approx(1000.0, rel=1e-4)


def test_run_directory(cantilever):
    result, out = cantilever
    summary = json.loads((out / "summary.json").read_text())
    for key in (
        "perifrac_version",
        "case",
        "dimension",
        "n_particles",
        "n_bonds",
        "dx",
        "horizon",
        "solver",
        "status",
        "wall_time_s",
        "steps",
        "peak_rss_mb",
        "probes",
        "max_abs_displacement",
        "broken_bonds",
        "max_damage",
        "critical_load",
    ):
        assert key in summary
    assert summary["n_bonds"] * 2 == result.model.bonds.n_entries
    header = (out / "history.csv").read_text().splitlines()[0].split(",")
    for col in (
        "step",
        "time",
        "load_factor",
        "applied_load_y",
        "residual",
        "broken_bonds",
        "max_damage",
        "tip_ux",
        "tip_uy",
        "reaction_clamp_x",
        "reaction_clamp_y",
    ):
        assert col in header
    for png in ("damage.png", "displacement.png"):
        assert (out / png).stat().st_size > 1000
    pvd = (out / "series.pvd").read_text()
    frames = [
        line.split('file="')[1].split('"')[0] for line in pvd.splitlines() if "file=" in line
    ]
    mesh = meshio.read(out / frames[-1])
    assert mesh.points.shape == (result.model.n, 3)
    np.testing.assert_allclose(mesh.point_data["displacement"][:, :2], result.state.u)
    for field in ("damage", "strain_xx", "stress_xy", "stress_von_mises"):
        assert field in mesh.point_data


def test_stress_estimate_near_beam_theory(cantilever):
    result, out = cantilever
    pvd = (out / "series.pvd").read_text()
    last = [line.split('file="')[1].split('"')[0] for line in pvd.splitlines() if "file=" in line]
    mesh = meshio.read(out / last[-1])
    x = mesh.points
    sxx = mesh.point_data["stress_xx"]
    # bending stress at mid-span on the top layer: M y / I = F (L - x) (H/2 - dx/2) / I
    sel = (np.abs(x[:, 0] - 0.505) < 1e-9) & (np.abs(x[:, 1] - 0.195) < 1e-9)
    inertia = 0.2**3 / 12.0
    beam = 1000.0 * (1.0 - 0.505) * 0.095 / inertia
    # the top layer lies inside the horizon of the free surface: loose 15 % band
    assert sxx[sel][0] == pytest.approx(beam, rel=0.15)
