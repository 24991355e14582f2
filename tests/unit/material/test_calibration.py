"""Discrete moduli of the lattice beside the continuum (SPEC section 1, engine issue).

The table printed by ``test_report_table`` (run pytest with -s) is the one in the engine
issue's note. The assertions check structure and convergence, not a tuned band.
"""

import pytest

from perifrac.material.calibration import (
    axial_modulus,
    bulk_energy_ratio,
    continuum_moduli,
    discrete_moduli,
    lattice_calibration,
    lattice_offsets,
)
from perifrac.material.kernels import KERNELS

DIMS = ("plane_stress", "plane_strain", "3d")


def test_offsets_count():
    # interior neighbours at m = 3: 28 in 2D (|o|^2 <= 9), 122 in 3D
    assert len(lattice_offsets(3, 2)) == 28
    assert len(lattice_offsets(3, 3)) == 122


@pytest.mark.parametrize("dimension", DIMS)
@pytest.mark.parametrize("kernel", ["constant", "quartic"])
def test_cauchy_relation(dimension, kernel):
    # bond-based PD: C12 = C66 identically
    m = discrete_moduli(KERNELS[kernel], dimension, 3)
    assert m["C12"] == pytest.approx(m["C66"], rel=1e-14)


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_quartic_converges_to_continuum(dimension):
    # the energy match is exact in the continuum limit; the lattice sum converges to it
    ref = continuum_moduli(dimension, 1.0)
    dim = 3 if dimension == "3d" else 2
    errors = [
        abs(bulk_energy_ratio(discrete_moduli(KERNELS["quartic"], dimension, m), ref, dim) - 1.0)
        for m in (3, 5, 10, 20)
    ]
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-3  # measured 8e-5 (2D) and 6e-5 (3D) at m = 20


def test_report_table(capsys):
    lines = ["dimension kernel partial_volume m | W/W0 C11/C11 C12/C12 C66/C66"]
    for dimension in DIMS:
        ref = continuum_moduli(dimension, 1.0)
        dim = 3 if dimension == "3d" else 2
        for kernel in ("constant", "quartic"):
            for rule in ("paper-reference", "none"):
                for m in (3, 4, 5):
                    d = discrete_moduli(KERNELS[kernel], dimension, m, rule)
                    w = bulk_energy_ratio(d, ref, dim)
                    lines.append(
                        f"{dimension} {kernel} {rule} {m} | {w:.4f} "
                        f"{d['C11'] / ref['C11']:.4f} {d['C12'] / ref['C12']:.4f} "
                        f"{d['C66'] / ref['C66']:.4f}"
                    )
                    assert 0.5 < w < 1.5
    with capsys.disabled():
        print("\n" + "\n".join(lines))


def test_axial_modulus_of_the_continuum_is_e():
    # plane stress: C11 - C12^2 / C11 = E; 3D: (C11 - C12)(C11 + 2 C12) / (C11 + C12) = E
    for dimension, dim in (("plane_stress", 2), ("3d", 3)):
        assert axial_modulus(continuum_moduli(dimension, 1.0), dim) == pytest.approx(1.0)


@pytest.mark.parametrize("dimension", DIMS)
def test_lattice_calibration_makes_the_axial_modulus_e(dimension):
    dim = 3 if dimension == "3d" else 2
    kernel = KERNELS["quartic"]
    factor = lattice_calibration(kernel, dimension, 3.0, "paper-current")
    d = discrete_moduli(kernel, dimension, 3.0, "paper-reference")
    scaled = {k: v * factor for k, v in d.items()}
    target = axial_modulus(continuum_moduli(dimension, 1.0), dim)
    assert axial_modulus(scaled, dim) == pytest.approx(target, rel=1e-12)
    if dimension == "plane_stress":
        assert factor == pytest.approx(1.0 / 1.037, abs=1e-3)  # E_x = 1.037 E at m = 3
