"""Fig. 9's data: the PD curves on the same side of both axes as Eq. 26 and FEM (issue 19,
item 8: they were mirrored to -10...0 kN)."""

from pathlib import Path

import numpy as np

from perifrac.reference.closed_forms import timoshenko_tip_deflection
from perifrac.verify.context import Context
from perifrac.verify.studies.cantilever import CURVE_FORCE, CURVE_INCREMENTS, fig9_series


def test_pd_and_reference_curves_have_the_same_sign(tmp_path: Path):
    base = Context(tmp_path, fast=True).case("cantilever_elastic")
    length, height = base.geometry.size
    e = base.material.youngs_modulus
    # a history as the run writes it: the load factor 0 ... 1 of the downward 10 kN tip force,
    # and a tip that moves down (uy < 0), here 3 % more than Eq. 26 as the quartic PD beam does
    # at dx = 10 mm (REPORT.md); nu = 1/3 is the FEM reference's (docs/verification.md)
    lam = np.linspace(0.0, 1.0, CURVE_INCREMENTS + 1)
    tip = 1.03 * np.array(
        [timoshenko_tip_deflection(-f, length, height, e, 1.0 / 3.0) for f in lam * CURVE_FORCE]
    )
    hist = {"load_factor": lam, "load": lam * CURVE_FORCE, "tip_uy": tip}
    series = fig9_series([("quartic", hist, "o-")], base, tip_fem=float(tip[-1]) / 1.03)
    labels = [s[0] for s in series]
    assert labels == ["PD, quartic kernel", "Eq. 26 (Timoshenko)", "FEM P2"]
    for label, x, y, _ in series:
        # F from 0 to +10 kN and the deflection -uy from 0 up, for every series
        assert x[0] == 0.0 and x[-1] == CURVE_FORCE / 1e3, label
        assert np.all(np.diff(x) > 0.0) and np.all(y[1:] > 0.0), label
    pd, timo = series[0], series[1]
    np.testing.assert_allclose(pd[1], timo[1])  # the same load points
    np.testing.assert_allclose(pd[2][1:], 1.03 * timo[2][1:], rtol=1e-12)
