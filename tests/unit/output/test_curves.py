"""Which load-displacement pair load_curve.png plots (issue: never a wrong plot)."""

import numpy as np

from perifrac.output.curves import Curve, load_displacement


def _rows(n=3):
    # a force of -10 N per unit load factor in y on a tip that moves 1 um per unit down; a
    # support "end" driven to 2 um in x at lambda = 1 with a reaction of 5 N per unit
    return [
        {
            "load_factor": lam,
            "load": 10.0 * lam,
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
