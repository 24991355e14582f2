"""c0 and s0: the energy integrals against their closed forms (docs/theory.md section 1)."""

import math

import pytest

from perifrac.material.constants import critical_stretch, micromodulus_constant
from perifrac.material.kernels import KERNELS

E = 22.0e9  # paper section 4
G0 = 110.0  # paper section 4, J/m^2
DELTA = 3.0e-3  # m = 3 at the paper's dx = 1 mm

# closed forms of c0 in units of E / delta^(d+1), docs/theory.md section 1
C0_CLOSED = {
    ("constant", "plane_stress"): 9.0 / math.pi,  # paper Eq. (10)
    ("quartic", "plane_stress"): 315.0 / (8.0 * math.pi),  # paper Eq. (11)
    ("constant", "plane_strain"): 48.0 / (5.0 * math.pi),  # docs/theory.md section 1
    ("quartic", "plane_strain"): 42.0 / math.pi,  # docs/theory.md section 1
    ("constant", "3d"): 12.0 / math.pi,  # docs/theory.md section 1
    ("quartic", "3d"): 72.0 / math.pi,  # docs/theory.md section 1
}


@pytest.mark.parametrize(("kernel", "dimension"), list(C0_CLOSED))
def test_c0_matches_closed_form(kernel, dimension):
    power = 4 if dimension == "3d" else 3
    c0 = micromodulus_constant(KERNELS[kernel], dimension, E, DELTA)
    assert c0 * DELTA**power / E == pytest.approx(C0_CLOSED[kernel, dimension], rel=1e-12)


def test_constant_kernel_eq12_equals_eq10():
    nu = 1.0 / 3.0  # plane stress, docs/theory.md section 1
    eq12 = 6.0 * E / (math.pi * DELTA**3 * (1.0 - nu))
    eq10 = micromodulus_constant(KERNELS["constant"], "plane_stress", E, DELTA)
    assert eq10 == pytest.approx(eq12, rel=1e-12)


def test_energy_s0_closed_forms_2d():
    # exact integral, docs/theory.md section 1:
    # sqrt(4 pi G0 / (9 E delta)), sqrt(64 pi G0 / (105 E delta))
    kw = dict(dimension="plane_stress", youngs_modulus=E, horizon=DELTA, fracture_energy=G0)
    s_c = critical_stretch("energy", kernel=KERNELS["constant"], **kw)
    s_q = critical_stretch("energy", kernel=KERNELS["quartic"], **kw)
    assert s_c == pytest.approx(math.sqrt(4 * math.pi * G0 / (9 * E * DELTA)), rel=1e-12)
    assert s_q == pytest.approx(math.sqrt(64 * math.pi * G0 / (105 * E * DELTA)), rel=1e-12)


def test_energy_s0_3d_constant_kernel():
    # G0 = (pi/2) s0^2 c0 delta^5 / 5 with c0 = 12E/(pi delta^4): s0 = sqrt(5 G0 / (6 E delta))
    s = critical_stretch(
        "energy",
        kernel=KERNELS["constant"],
        dimension="3d",
        youngs_modulus=E,
        horizon=DELTA,
        fracture_energy=G0,
    )
    assert s == pytest.approx(math.sqrt(5 * G0 / (6 * E * DELTA)), rel=1e-12)


def test_paper_s0_hand_computed():
    # Hand computation for the paper's material at delta = 3 mm:
    # Eq. (14): 1024 pi 110 = 353858; 7 (120 pi - 133) 22e9 3e-3 = 1.12724e11
    #           -> s0^2 = 3.1392e-6, s0 = 1.7718e-3
    # Eq. (13) with Eq. (10): c0 = 9 22e9 / (pi 2.7e-8) = 2.33427e18; c0 delta^4 = 1.89076e8;
    #           960 110 / (243.991 1.89076e8) = 2.28904e-6 -> s0 = 1.51296e-3
    kw = dict(dimension="plane_stress", youngs_modulus=E, horizon=DELTA, fracture_energy=G0)
    assert critical_stretch("paper", kernel=KERNELS["quartic"], **kw) == pytest.approx(
        1.7718e-3, rel=1e-4
    )
    assert critical_stretch("paper", kernel=KERNELS["constant"], **kw) == pytest.approx(
        1.51296e-3, rel=1e-4
    )


def test_paper_factor_beside_exact():
    # docs/theory.md section 1: the paper's 960 / (120 pi - 133) = 3.9346 stands where the
    # integral gives 4
    ratio = critical_stretch(
        "paper",
        kernel=KERNELS["quartic"],
        dimension="plane_stress",
        youngs_modulus=E,
        horizon=DELTA,
        fracture_energy=G0,
    ) / critical_stretch(
        "energy",
        kernel=KERNELS["quartic"],
        dimension="plane_stress",
        youngs_modulus=E,
        horizon=DELTA,
        fracture_energy=G0,
    )
    assert ratio == pytest.approx(math.sqrt(960.0 / (120 * math.pi - 133) / 4.0), rel=1e-12)


def test_strength_and_value():
    ft = 1.6e6  # paper section 4
    kw = dict(kernel=KERNELS["quartic"], dimension="plane_stress", youngs_modulus=E, horizon=DELTA)
    assert critical_stretch("strength", tensile_strength=ft, **kw) == pytest.approx(ft / E)
    assert critical_stretch("value", value=1.0e-3, **kw) == 1.0e-3


def test_paper_source_refused_in_3d():
    with pytest.raises(ValueError, match="2D only"):
        critical_stretch(
            "paper",
            kernel=KERNELS["quartic"],
            dimension="3d",
            youngs_modulus=E,
            horizon=DELTA,
            fracture_energy=G0,
        )


def test_the_schema_takes_every_registered_kernel_and_no_other():
    """``material.kernel``'s names (perifrac.choices, the input layer) are the kernel
    registry's, also for a kernel registered later (register_kernel adds its name)."""
    from perifrac.case import from_mapping
    from perifrac.choices import KERNEL_NAMES
    from perifrac.errors import CaseError
    from perifrac.material.kernels import KERNELS, Kernel, register_kernel
    from tests.conftest import plate_case

    assert KERNEL_NAMES == set(KERNELS)
    with pytest.raises((CaseError, ValueError), match="must be one of"):
        from_mapping(plate_case(material__kernel="cubic"))
    try:
        register_kernel(Kernel("cubic", lambda x: (1.0 - x) ** 3))  # any shape on [0, 1]
        assert KERNEL_NAMES == set(KERNELS)
        assert from_mapping(plate_case(material__kernel="cubic")).material.kernel == "cubic"
    finally:
        KERNELS.pop("cubic", None)
        KERNEL_NAMES.discard("cubic")
