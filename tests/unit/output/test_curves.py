"""Which pair load_curve.png plots (issue 18: never a wrong plot; a chosen pair)."""

import numpy as np

from perifrac.output.curves import Curve, chosen, column_label, load_displacement


def _rows(n=3):
    # a force of -10 N per unit load factor in y on a tip that moves 1 um per unit down; a
    # support "end" driven to 2 um in x at lambda = 1 with a reaction of 5 N per unit
    return [
        {
            "load_factor": lam,
            "load": 10.0 * lam,
            "applied_load_x": 0.0,
            "applied_load_y": -10.0 * lam,
            "time": 1e-3 * lam,
            "step": int(round(100 * lam)),
            "tip_ux": 0.0,
            "tip_uy": -1e-6 * lam,
            "reaction_end_x": 5.0 * lam,
            "reaction_end_y": 0.0,
        }
        for lam in np.linspace(0.0, 1.0, n)
    ]


def test_a_net_force_plots_the_load_against_the_probe_along_it():
    curve = load_displacement(
        _rows(), np.array([0.0, -10.0]), np.array([0.0, 10.0]), ["tip"], {}, "N"
    )
    assert isinstance(curve, Curve)
    assert np.allclose(curve.displacement, [0.0, 0.5e-6, 1e-6])  # -uy: positive with the load
    assert np.allclose(curve.load, [0.0, 5.0, 10.0])
    assert curve.displacement_label == "tip -uy (m)"
    assert curve.load_label == "applied force -Fy (N)"


def test_a_displacement_drive_plots_its_reaction_against_the_prescribed_displacement():
    drives = {"end": np.array([2e-6, 0.0]), "clamp": np.array([0.0, 0.0])}
    curve = load_displacement(_rows(), np.zeros(2), np.zeros(2), ["tip"], drives, "m")
    assert isinstance(curve, Curve)
    assert np.allclose(curve.displacement, [0.0, 1e-6, 2e-6])
    assert np.allclose(curve.load, [0.0, 2.5, 5.0])
    assert "reaction on end" in curve.load_label


def test_a_balanced_load_without_a_drive_plots_nothing_and_says_why():
    # a plate pulled up on top and down at the bottom: net zero, the magnitudes are not
    reason = load_displacement(
        _rows(), np.array([0.0, 1e-12]), np.array([0.0, 2e4]), ["tip"], {}, "Pa"
    )
    assert isinstance(reason, str) and "balance" in reason


def test_nothing_to_plot_is_a_reason_not_a_curve():
    rows = _rows()
    assert isinstance(load_displacement(rows[:1], np.ones(2), np.ones(2), ["tip"], {}, "N"), str)
    flat = [dict(r, load_factor=1.0) for r in rows]
    assert isinstance(load_displacement(flat, np.ones(2), np.ones(2), ["tip"], {}, "N"), str)
    assert "probe" in load_displacement(rows, np.ones(2), np.ones(2), [], {}, "N")


def test_a_velocity_drive_plots_its_reaction_against_v_lambda():
    rates = {"end": np.array([0.0, 0.0]), "pull": np.array([-0.5, 0.0])}
    integrals = np.array([0.0, 1e-3, 2e-3])  # s: Lambda at the rows (lambda = 1: t)
    rows = [dict(r, load_factor=1.0, reaction_pull_x=-7.0 * k) for k, r in enumerate(_rows())]
    curve = load_displacement(rows, np.zeros(2), np.zeros(2), [], {}, "1", rates, integrals)
    assert isinstance(curve, Curve)
    assert np.allclose(curve.displacement, [0.0, 0.5e-3, 1e-3])  # -ux: positive with the pull
    assert np.allclose(curve.load, [0.0, 7.0, 14.0])
    assert curve.displacement_label == "pull: prescribed -ux (m)"


def test_a_chosen_pair_plots_those_columns_or_says_why_not():
    rows = _rows()
    curve = chosen(rows, "tip_uy", "reaction_end_x", ("a (m)", "b (N)"))
    assert isinstance(curve, Curve) and np.allclose(curve.load, [0.0, 2.5, 5.0])
    assert "does not vary" in chosen(rows, "tip_ux", "load", ("a", "b"))
    nan = [dict(r, residual=float("nan")) for r in rows]
    assert "not finite" in chosen(nan, "tip_uy", "residual", ("a", "b"))
    # readable names (the history's column names with their prefixes dropped) and units
    assert column_label("gauge:cmod", "N", {"gauge:cmod": "m"}) == "cmod (m)"
    assert column_label("load", "kN", {}) == "load (kN)"
    assert column_label("reaction_end_x", "kN", {}) == "reaction end x (N)"
    assert column_label("impactor:top:fy", "m", {"impactor:top:fy": "N"}) == "top fy (N)"
