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


def test_the_stress_carries_the_bending_moment_and_the_shear(cantilever):
    """The frames' stress is the bonds' (issue 32): over the mid-span column x = 0.505 m its
    first moment is the section's bending moment F (x_F - x) and its sum the shear force F
    (statics of the cantilever under the 1 kN tip load), to the Eq. (19) tolerance and the
    column's discreteness. The Hooke stress of the fitted strain it replaces read the top
    layer 15 % off beam theory (its surface layer sits inside the free surface's horizon)."""
    result, out = cantilever
    pvd = (out / "series.pvd").read_text()
    last = [line.split('file="')[1].split('"')[0] for line in pvd.splitlines() if "file=" in line]
    mesh = meshio.read(out / last[-1])
    x, vol = mesh.points, mesh.point_data["volume"]
    col = np.abs(x[:, 0] - 0.505) < 1e-9
    dx = 0.01  # the fixture's lattice spacing, m
    sxx, sxy = mesh.point_data["stress_xx"][col], mesh.point_data["stress_xy"][col]
    moment = float(np.sum(sxx * (x[col, 1] - 0.1) * vol[col])) / dx  # about mid-depth
    shear = float(np.sum(sxy * vol[col])) / dx
    load_x = float(x[:, 0].max())  # the tip force sits on the last column, x = L - dx / 2
    assert moment == pytest.approx(1000.0 * (load_x - 0.505), rel=1e-3)  # measured 1.3e-7
    assert abs(shear) == pytest.approx(1000.0, rel=1e-3)
