"""Discrete moduli of the lattice beside the continuum (docs/theory.md section 1, engine issue).

The table printed by ``test_report_table`` (run pytest with -s) is the one in the engine
issue's note. The assertions check structure and convergence, not a tuned band.
"""

import math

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
from tests.conftest import PAPER_MATERIAL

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


def test_lattice_calibration_matches_the_energy_of_a_uniform_strain(build):
    """The factor against an independent measurement: the bond-energy kernel's density at an
    interior particle under uniform strains gives C11 (uniaxial) and C11 + C12 (biaxial),
    hence E_x = C11 - C12^2 / C11; the factor is E / E_x."""
    import numpy as np

    from perifrac.material.bond_based import strain_energy_density
    from perifrac.solvers.state import initial_state
    from tests.conftest import plate_case

    data = plate_case(geometry={"size": [0.06, 0.06]})  # 30 x 30 particles: the centre is
    data["material"]["partial_volume"] = "paper-reference"  # 4 horizons from any side
    model = build(data)
    state = initial_state(model, 1.0e-9)
    x = model.lattice.points
    centre = int(np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1)))
    eps = 1.0e-6  # small: the bond stretch is linear in eps to O(eps), 1e-6 relative
    b = model.bonds

    def density(grad):
        u = x @ np.asarray(grad, dtype=float).T
        out = np.empty(model.n)
        args = (b.indptr, b.indices, b.lengths, b.cv, b.vfac, model.material.current_rule)
        strain_energy_density(x, u, *args, state.bond_state, out)
        return out[centre]

    c11 = 2.0 * density([[eps, 0.0], [0.0, 0.0]]) / eps**2  # W = C11 eps^2 / 2
    c12 = density([[eps, 0.0], [0.0, eps]]) / eps**2 - c11  # W = (C11 + C12) eps^2
    e_x = c11 - c12**2 / c11
    youngs = PAPER_MATERIAL["youngs_modulus"]
    factor = lattice_calibration(KERNELS["quartic"], "plane_stress", 3.0, "paper-current")
    assert factor == pytest.approx(youngs / e_x, rel=1e-5)


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_lattice_fracture_energy_tends_to_the_continuum_integral(dimension):
    from perifrac.material.calibration import discrete_fracture_energy
    from perifrac.material.constants import critical_stretch

    quartic = KERNELS["quartic"]
    e, g0, dx = 22e9, 110.0, 1e-3  # paper section 4

    def ratio(m):
        s0 = critical_stretch(
            "energy", kernel=quartic, dimension=dimension, youngs_modulus=e, horizon=m * dx,
            fracture_energy=g0, tensile_strength=1.6e6, value=None,
        )  # fmt: skip
        return discrete_fracture_energy(quartic, dimension, m, s0, youngs_modulus=e, dx=dx) / g0

    ratios = [ratio(m) for m in (3, 5, 8, 16)]
    # measured 0.960 / 0.989 / 0.994 / 0.999 in 2D and 0.947 / 0.978 / 0.991 / 0.998 in 3D:
    # below G0 at m = 3, rising to the exact integral (s0 by Eq. 13's integral, 'energy')
    assert all(a < b for a, b in zip(ratios, ratios[1:], strict=False))
    assert ratios[0] < 0.97
    assert ratios[-1] == pytest.approx(1.0, abs=0.003)


def test_lattice_fracture_energy_scales_with_s0_squared():
    from perifrac.material.calibration import discrete_fracture_energy
    from perifrac.material.constants import critical_stretch

    quartic = KERNELS["quartic"]
    args = dict(kernel=quartic, dimension="plane_stress", youngs_modulus=22e9, horizon=3e-3,
                fracture_energy=110.0, tensile_strength=1.6e6, value=None)  # fmt: skip
    g = {
        src: discrete_fracture_energy(
            quartic, "plane_stress", 3, critical_stretch(src, **args), youngs_modulus=22e9,
            dx=1e-3,
        )
        for src in ("paper", "energy")
    }  # fmt: skip
    # Eq. 14's factor against the exact integral: s0_paper^2 / s0_energy^2 = 240 / (120 pi - 133)
    assert g["paper"] / g["energy"] == pytest.approx(240.0 / (120.0 * math.pi - 133.0), rel=1e-12)
