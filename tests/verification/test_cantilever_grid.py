"""Cantilever tip deflection as dx shrinks (paper Fig. 10), the static solver. `make verify`.

Two beam references. Timoshenko (paper Eq. 26, isotropic E and nu = 1/3) is what the paper
compares with. But the bond-based model on a square lattice with m = 3 is not isotropic, and
with m fixed it converges, as dx -> 0, to the lattice's own anisotropic continuum
(:mod:`perifrac.material.calibration`): for the quartic kernel C11 = 1.0099, C12 = C66 =
0.894 of their isotropic values, so the beam's axial modulus is E_x = C11 - C12^2 / C11 =
1.037 E and its shear modulus 0.894 G. Timoshenko's formula with those moduli is the
reference the PD deflection must approach.
"""

import pytest

from perifrac.material.calibration import continuum_moduli, discrete_moduli
from perifrac.material.kernels import KERNELS
from perifrac.reference.closed_forms import timoshenko_tip_deflection
from tests.conftest import EXAMPLE, run_example

E = 22e9  # paper section 4
NU = 1.0 / 3.0  # plane stress, bond-based
F, L, H = -1000.0, 1.0, 0.2  # paper section 4.1
REF = timoshenko_tip_deflection(F, L, H, E, NU)  # Eq. (26): -2.364e-5 m


def lattice_beam() -> float:
    """Eq. (26) with the discrete moduli of the quartic kernel at m = 3."""
    d = discrete_moduli(KERNELS["quartic"], "plane_stress", 3, youngs_modulus=E)
    iso = continuum_moduli("plane_stress", E)
    e_x = d["C11"] - d["C12"] ** 2 / d["C11"]
    g_ratio = d["C66"] / iso["C66"]
    inertia, area = H**3 / 12.0, H
    shear = E / (2.0 * (1.0 + NU)) * g_ratio
    return F * (L**3 / (3.0 * e_x * inertia) + L / (2.0 / 3.0 * shear * area))


def test_lattice_beam_value():
    # E_x = 1.0372 E, G = 0.894 G_iso: -2.293e-5 m
    assert lattice_beam() == pytest.approx(-2.2929e-5, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.004, 0.002, 0.001])
def test_tip_deflection_approaches_the_lattice_beam(dx):
    s = run_example(EXAMPLE, [f"discretization.dx={dx}"]).summary
    assert s["status"] == "completed"
    tip = s["probes"]["tip"]["uy"]
    # measured (static): +1.3 % at 4 mm, 0.0 % at 2 mm, -0.6 % at 1 mm from the lattice
    # beam; -1.75 %, -3.0 %, -3.6 % from isotropic Timoshenko
    assert tip / lattice_beam() == pytest.approx(1.0, abs=0.015)
    assert tip / REF == pytest.approx(1.0, abs=0.04)
