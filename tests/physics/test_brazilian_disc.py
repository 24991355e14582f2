"""The Brazilian disc of examples/brazilian_disc.yaml at dx = 2 mm, elastic: the load reaches
the centre as Hondros' solution says, and the first bond to break lies on the loaded diameter
between the centre and the flats, where a maximum-strain criterion puts it in elasticity.

Bond-based PD breaks a bond at the stretch s0 = ft / E, a maximum-strain criterion: along the
loaded diameter the hoop strain (sigma_theta - nu sigma_r) / E of Hondros' field grows from
the centre (1.93 sigma / E, sigma = 2 P / (pi D t)) to 2.21 sigma / E at 0.31 D from it, as the
radial compression grows towards the flats; the split tensile stress sigma itself is largest
at the centre.
"""

import math

import numpy as np
import pytest

from perifrac.case import load_case
from perifrac.kernels.fields import strain_field, stress_field
from perifrac.reference.closed_forms import (
    brazilian_tension,
    hondros_diameter,
    hondros_strain_peak,
)
from perifrac.run import run_case

EXAMPLE = "examples/brazilian_disc.yaml"
D, T, P = 0.1, 0.05, 1.0e5  # the example's diameter and thickness, m, and load at lambda = 1, N
ALPHA = math.acos(0.049 / 0.05)  # half the loading angle: the flats at y = +-49 mm, rad
NU = 1.0 / 3.0  # plane stress, bond-based


@pytest.fixture(scope="module")
def elastic():
    """The example at dx = 2 mm, unbreakable, solved once at lambda = 1."""
    overrides = ["discretization.dx=0.002", "material.critical_stretch={source: none}",
                 "solver={type: static}", "output={vtk: false, plots: false}"]  # fmt: skip
    return run_case(load_case(EXAMPLE, overrides), None)


def test_the_centre_carries_hondros_compression(elastic):
    m, state = elastic.model, elastic.state
    eps = strain_field(m.lattice.points, state.u, m.bonds.indptr, m.bonds.indices,
                       m.bonds.vfac, state.bond_state)  # fmt: skip
    sig = stress_field(eps, m.material.youngs_modulus, m.material.poisson, "plane_stress")
    centre = np.argsort(np.linalg.norm(m.lattice.points, axis=1))[:4]
    sigma_yy = sig[centre, 1, 1].mean() / brazilian_tension(P, D, T)
    # Hondros: -(sin 2 alpha / alpha + 1) = -2.947; measured -2.929 (0.6 %)
    assert sigma_yy == pytest.approx(hondros_diameter(0.0, ALPHA)[1], rel=0.02)


def test_the_first_bond_to_break_lies_on_the_loaded_diameter(elastic):
    m, state = elastic.model, elastic.state
    b, x = m.bonds, m.lattice.points
    rows = b.rows()
    stretch = np.linalg.norm(x[b.indices] + state.u[b.indices] - x[rows] - state.u[rows],
                             axis=1) / b.lengths - 1.0  # fmt: skip
    k = int(np.argmax(stretch))
    mid = 0.5 * (x[rows[k]] + x[b.indices[k]])
    assert abs(mid[0]) < m.lattice.dx  # on the loaded diameter
    # elasticity's strain maximum lies 0.31 D from the centre; measured 0.20 D (0.255 D at
    # dx = 1 mm): in the band between the centre and the maximum
    assert 0.1 < abs(mid[1]) / D <= 0.31
    # the load of first damage, linear in lambda: P s0 / max stretch, s0 = ft / E
    s0 = 1.6e6 / 22.0e9  # the example's ft and E
    sigma = brazilian_tension(P * s0 / stretch[k], D, T)
    peak, rho = hondros_strain_peak(ALPHA, NU)
    assert peak == pytest.approx(2.208, abs=1e-3) and rho == pytest.approx(0.62, abs=0.01)
    # elasticity with a maximum-strain criterion: sigma = ft / 2.208 = 0.725 MPa; measured
    # 0.932 MPa (+29 %), 0.875 MPa at dx = 1 mm (+21 %): PD's disc strains less across the
    # loaded diameter than the continuum does (its centre sigma_xx is 0.69 of Hondros' 0.947)
    assert 1.0 < sigma / (1.6e6 / peak) < 1.35
