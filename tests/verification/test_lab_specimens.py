"""Specimens as a laboratory tests them (issue 32's must-show; slow, `make verify`): the PMMA
Brazilian disc with an inclined crack between two platens (examples/pmma_disc.yaml) and the
concrete SENB on three bearing strips (examples/senb_platens.yaml), each run from its case
file alone, with no unbreakable pads and no displacement condition: the platens hold the body
(the static solver's soft pins). Each reports its peak force, plots its load curve, and
``perifrac crack`` reads the disc's kink angle with its sensitivity."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from perifrac.case import load_case
from perifrac.cli import main
from perifrac.examples import path
from perifrac.run import run_case

#: the disc (examples/pmma_disc.yaml): R, t (m), the crack's half-length a (m) and K_Ic =
#: sqrt(E G0) (Pa m^0.5) with E = 3 GPa, G0 = 333 J/m^2
RADIUS, THICKNESS, HALF_CRACK = 0.05, 0.01, 0.015
K_IC = math.sqrt(3.0e9 * 333.0)
#: the pre-crack's direction out of its upper tip (deg from +x): 30 deg from the y axis
CRACK_DIRECTION = 60.0


def mts_mode_ii_load() -> float:
    """LEFM's initiation load of the disc, N: at beta = 30 deg K_I = 0 and K_II = 2 sigma0
    sqrt(pi a) sin 60 deg, sigma0 = P / (pi R t) (Atkinson, Smelser and Sanchez 1982, Int. J.
    Fract. 18, first order in a / R), and the maximum tangential stress criterion (Erdogan and
    Sih 1963) starts a pure mode II crack at K_II = (sqrt(3) / 2) K_Ic: 3.62 kN."""
    sigma0 = (math.sqrt(3.0) / 2.0) * K_IC / (2.0 * math.sqrt(math.pi * HALF_CRACK) * math.sin(
        math.radians(60.0)))  # fmt: skip
    return sigma0 * math.pi * RADIUS * THICKNESS


@pytest.mark.slow
def test_the_disc_between_platens_grows_wing_cracks_to_its_peak_force(tmp_path, capsys):
    out = tmp_path / "disc"
    result = run_case(load_case(str(path("pmma_disc"))), out)
    h, s = result.history, result.summary
    info = s["solver_info"]
    assert info["soft_pins"] == 3 and info["pinned_dofs"] == 0 and info["pin_reaction"] == 0.0
    # the platens balance each other at every held load (the bottom's force minus the top's;
    # measured 1e-11 of the force), the body hangs on nothing else
    held = np.asarray(h["residual"]) <= result.model.settings.solver.beta
    top, bottom = np.asarray(h["impactor:top:fy"]), np.asarray(h["impactor:bottom:fy"])
    assert np.all(np.abs(top + bottom)[held] <= 1e-6 * np.abs(top).max())
    peak = s["peak_force"]
    assert peak["unit"] == "N" and peak["load_unit"] == "m"
    # measured: first damage at 2.52 kN, peak 4.35 kN at 513 um; the wings grow stably from
    # initiation, so the peak lies above LEFM's initiation load (3.62 kN) and the first
    # damage below it (the cut tip starts early, issue 31: 1.142 against 1.312 K_ref)
    p_init = mts_mode_ii_load()
    assert p_init == pytest.approx(3616.0, rel=1e-3)
    assert peak["value"] > p_init
    first = next(f for f, b in zip(h["drive_force"], h["broken_bonds"], strict=True) if b > 0)
    assert first < p_init < peak["value"]
    assert (out / "load_curve.png").stat().st_size > 1000
    # perifrac crack: two wings, one from each tip, each kinked counter-clockwise from the
    # pre-crack towards the loaded diameter's direction (the y axis, 30 deg away) and
    # reaching towards its platen; measured kink 30-40 deg, spread 3 deg at one horizon
    capsys.readouterr()
    assert main(["crack", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    wings = [c for c in rep["cracks"] if "pre_crack" in c]
    assert len(wings) == 2
    for c in wings:
        assert abs(c["tip"][1]) > abs(c["start"][1]) + 0.015  # 15 mm on towards a platen
        kinks = [k for k in c["kink"] if k is not None]
        assert kinks and all(0.0 < k < 90.0 for k in kinks)
        assert c["spread"][0] is not None


#: LEFM's load of the SENB for point supports and load (ASTM E399, Annex A3; the case file):
#: sqrt(E G0) B W^1.5 / (S f(0.5)), E = 22 GPa, G0 = 110 J/m^2, B = 1 m, W = 0.1 m, S = 0.4 m,
#: f = 2.66
SENB_LEFM = math.sqrt(22.0e9 * 110.0) * 0.1**1.5 / (0.4 * 2.66)


@pytest.mark.slow
def test_the_senb_on_bearing_strips_traces_its_load_cmod_curve(tmp_path):
    out = tmp_path / "senb"
    result = run_case(load_case(str(path("senb_platens"))), out)
    h, s = result.history, result.summary
    assert s["status"] == "completed"
    assert s["solver_info"]["soft_pins"] == 3
    force = np.asarray(h["drive_force"])
    cmod = np.asarray(h["gauge:cmod"])
    # the supports carry the load platen's force (each converged row)
    supports = -(np.asarray(h["impactor:left:fy"]) + np.asarray(h["impactor:right:fy"]))
    assert np.allclose(supports, force, rtol=1e-6, atol=1e-6 * force.max())
    peak = s["peak_force"]
    assert peak["value"] == force.max()
    # measured at dx = 2 mm: 41.5 kN, -10.2 % of ASTM's 46.2 kN; the cut tip's deficit of
    # issue 31 (the SENB -9.8 % against its FEM at 2 mm with the cut tip's factor)
    assert SENB_LEFM == pytest.approx(46.2e3, rel=2e-3)
    assert 0.85 * SENB_LEFM < peak["value"] < SENB_LEFM
    # past the peak the crack grows stably under the strip's displacement: the force falls
    # to under a fifth of the peak by the end, while the CMOD keeps opening
    after = np.argmax(force)
    assert force[-1] < 0.2 * peak["value"]
    assert np.all(np.diff(cmod[after:]) > -1e-9)
    assert (out / "load_curve.png").stat().st_size > 1000
