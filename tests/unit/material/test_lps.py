"""The linear peridynamic solid (perifrac.material.lps): keys, constants, elastic constants
against the closed form, the tangent and the time-step and ADR bounds."""

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.material.calibration import lattice_offsets
from perifrac.material.lps import (
    cubic_harmonic,
    force_constants,
    fracture_energy_factors,
    isotropy_coefficient,
    moduli,
)
from perifrac.solvers.forcing import evaluate_force
from tests.conftest import PAPER_MATERIAL, plate_case

DIMENSIONS = ["plane_stress", "plane_strain", "3d"]
#: the bond-based Poisson's ratio per setting (perifrac.material.bond_based.POISSON)
BOND_NU = {"plane_stress": 1.0 / 3.0, "plane_strain": 0.25, "3d": 0.25}
E = 22e9  # tests.conftest.PAPER_MATERIAL, paper section 4


def lps_case(dimension, nu=0.2, influence="constant", **overrides):
    """A plate big enough to have particles 2 delta from every side (dx = 2 mm, m = 3)."""
    size = [0.036, 0.036, 0.036] if dimension == "3d" else [0.05, 0.04]
    given = dict(
        material__model="lps",
        material__poissons_ratio=nu,
        material__influence=influence,
        geometry__size=size,
    )
    return plate_case(dimension, **{**given, **overrides})


def test_bond_is_the_default_and_takes_no_poissons_ratio(build):
    assert build(plate_case()).material.model == "bond"
    with pytest.raises(CaseError, match="material.poissons_ratio.*bond-based fixes nu"):
        build(plate_case(material__poissons_ratio=0.2))
    with pytest.raises(CaseError, match="material.influence.*is for material.model: lps"):
        build(plate_case(material__influence="quartic"))
    with pytest.raises(CaseError, match="material.influence_correction.*is for material.mod"):
        build(plate_case(material__influence_correction="none"))


def test_lps_needs_a_poissons_ratio_in_range(build):
    with pytest.raises(CaseError, match="material.poissons_ratio: got nothing; is required"):
        build(plate_case(material__model="lps"))
    for dimension, bad, ok in [
        ("3d", 0.5, 0.49),
        ("plane_strain", 0.5, -0.9),
        ("plane_stress", 0.51, 0.5),  # plane stress keeps nu = 1/2: its kappa is E
        ("plane_stress", -1.0, -0.99),
    ]:
        with pytest.raises(CaseError, match=f"material.poissons_ratio: got {bad}; lps in"):
            build(plate_case(dimension, material__model="lps", material__poissons_ratio=bad))
        model = build(plate_case(dimension, material__model="lps", material__poissons_ratio=ok))
        assert model.material.poisson == ok  # the stress output's nu (kernels/fields.py)


def test_lps_refuses_what_is_bond_based_only(build):
    # (critical_stretch.source: calibrated has its own table: tests/unit/calibration)
    base = dict(material__model="lps", material__poissons_ratio=0.2)
    with pytest.raises(CaseError, match="material.calibration: got 'lattice'"):
        build(plate_case(**base, material__calibration="lattice"))
    with pytest.raises(CaseError, match="material.surface_correction: got 'energy'"):
        build(plate_case(**base, material__surface_correction="energy"))
    assert build(plate_case(**base)).material.influence == "constant"  # the default


def test_isotropic_correction_is_the_default_and_needs_off_axis_bonds(build):
    base = dict(material__model="lps", material__poissons_ratio=0.2)
    material = build(plate_case(**base)).material
    assert material.isotropy == isotropy_coefficient("constant", 2, 3.0, "paper-current")
    assert build(plate_case(**base, material__influence_correction="none")).material.isotropy == 0
    # below m = sqrt(2) every bond lies on an axis: no positive factor balances them
    with pytest.raises(
        CaseError, match="material.influence_correction: got 'isotropic'; needs a lattice"
    ):
        build(plate_case(**base, discretization__horizon_factor=1.2))


def _moments(influence, d, m, rule, c):
    """(M_xxxx, M_xxyy) of w (1 + c h) |xi|^2 V over an interior particle's bonds, dx = 1."""
    from perifrac.bonds.volumes import reference_factors

    offsets = lattice_offsets(m, d)
    length = np.linalg.norm(offsets, axis=1)
    n = offsets / length[:, None]
    shape = (1.0 - np.minimum(length / m, 1.0) ** 2) ** 2 if influence == "quartic" else 1.0
    w = shape * reference_factors(length, m, 1.0, rule) * (1.0 + c * cubic_harmonic(n))
    weight = w * length**2
    return np.sum(weight * n[:, 0] ** 4), np.sum(weight * n[:, 0] ** 2 * n[:, 1] ** 2)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("influence", ["constant", "quartic"])
@pytest.mark.parametrize("rule", ["paper-reference", "none"])
@pytest.mark.parametrize("m", [1.5, 2.0, 3.0, 4.0, 5.0])
def test_isotropy_coefficient_makes_the_fourth_moment_isotropic(d, influence, rule, m):
    c = isotropy_coefficient(influence, d, m, rule)
    assert c is not None
    xxxx, xxyy = _moments(influence, d, m, rule, c)
    assert xxxx == pytest.approx(3.0 * xxyy, rel=1e-12)  # isotropic: M_xxxx = 3 M_xxyy


def test_cubic_harmonic_has_zero_mean():
    """The mean over the circle and the sphere is 0: rules exact for degree-4 polynomials,
    16 equal angles on the circle, 3 Gauss-Legendre nodes in cos(theta) times 16 angles on
    the sphere."""
    phi = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
    circle = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    assert abs(cubic_harmonic(circle).mean()) < 1e-15
    t, wt = np.polynomial.legendre.leggauss(3)
    ct, p = np.meshgrid(t, phi, indexing="ij")
    st = np.sqrt(1.0 - ct**2)
    sphere = np.stack([st * np.cos(p), st * np.sin(p), ct], axis=-1).reshape(-1, 3)
    weights = np.repeat(wt, phi.size) / (2.0 * phi.size)
    assert abs(np.sum(weights * cubic_harmonic(sphere))) < 1e-15


@pytest.mark.parametrize("dimension", DIMENSIONS)
def test_pairwise_at_the_bond_based_poissons_ratio(dimension):
    beta, gamma = force_constants(dimension, E, BOND_NU[dimension])
    assert abs(beta) <= 1e-12 * gamma  # beta = d kappa - a mu / d vanishes there


def test_fracture_energy_pair_term_is_madenci_oterkus():
    # Madenci and Oterkus (2014), w = delta / |xi|: G0 = s0^2 delta (6 mu / pi + ...) in 2D
    # and (3 mu + ...) in 3D; gamma = a mu with a = 8 (2D), 15 (3D)
    _, c2 = fracture_energy_factors(lambda x: 1.0 / x, "plane_stress")
    _, c3 = fracture_energy_factors(lambda x: 1.0 / x, "3d")
    assert 8.0 * c2 == pytest.approx(6.0 / math.pi, rel=1e-8)
    assert 15.0 * c3 == pytest.approx(3.0, rel=1e-8)


def test_critical_stretch_from_g0_at_the_bond_based_nu(build):
    # at beta = 0 the law is pairwise: G0 = s0^2 delta gamma c_gamma, the bond-based argument
    model = build(
        lps_case("plane_stress", nu=1.0 / 3.0, material__critical_stretch={"source": "energy"})
    )
    _, gamma = force_constants("plane_stress", E, 1.0 / 3.0)
    _, c = fracture_energy_factors(lambda x: 1.0, "plane_stress")
    assert model.material.critical_stretch == pytest.approx(
        math.sqrt(110.0 / (model.horizon * gamma * c)), rel=1e-9
    )


def _interior(model, depth):
    x = model.lattice.points
    lo, hi = model.lattice.lower, model.lattice.upper
    return np.all((x > lo + depth) & (x < hi - depth), axis=1)


@pytest.mark.parametrize("dimension", DIMENSIONS)
@pytest.mark.parametrize("influence", ["constant", "quartic"])
@pytest.mark.parametrize("correction", ["isotropic", "none"])
def test_uniform_strain_energy_and_force(build, dimension, influence, correction):
    """Interior W against the closed form (kappa/2) tr^2 + mu eps_d : eps_d, and no force.

    The dilatation is exact on the lattice for any strain. Without the correction the
    deviatoric energy of a single deviatoric mode carries the square lattice's fourth-moment
    anisotropy at m = 3 (cubic symmetry), and only the orientation average of the modes,
    weights 1:1 in 2D (xy and xx - yy) and 3:2 in 3D (shears and the two normal modes), is
    exact; with it every mode is.
    """
    nu = 0.2
    model = build(
        lps_case(dimension, nu=nu, influence=influence, material__influence_correction=correction)
    )
    d = model.dim
    x = model.lattice.points
    inner = _interior(model, model.horizon)
    assert inner.sum() >= 8
    kappa, mu = moduli(dimension, E, nu)

    def energy(eps):
        w = np.empty(model.n)
        model.material.strain_energy_density(
            x, x @ eps.T, model.bonds.arrays, model.bonds.state0, w
        )
        return w[inner].mean()

    iso = 1e-4 * np.eye(d)
    assert energy(iso) == pytest.approx(0.5 * kappa * (d * 1e-4) ** 2, rel=1e-9)
    shear = np.zeros((d, d))
    shear[0, 1] = shear[1, 0] = 1e-4
    normal = np.zeros((d, d))
    normal[0, 0], normal[1, 1] = 1e-4, -1e-4
    closed = mu * 2e-8  # both modes: eps_d : eps_d = 2e-8
    if d == 3:
        w_avg = (3.0 * energy(shear) + 2.0 * energy(normal)) / 5.0
    else:
        w_avg = 0.5 * (energy(shear) + energy(normal))
    assert w_avg == pytest.approx(closed, rel=1e-9)
    if correction == "isotropic":  # e = |y| - |xi| is linear in eps to O(eps^2) = 1e-8
        assert energy(shear) == pytest.approx(closed, rel=1e-7)
        assert energy(normal) == pytest.approx(closed, rel=1e-7)
    else:  # the modes' moduli, 2D constant (the least anisotropic): 0.975 mu and 1.025 mu
        assert abs(energy(normal) / energy(shear) - 1.0) > 0.04  # (docs/theory.md table)
    # the patch test of a uniform strain: no force 2 delta inside
    rng = np.random.default_rng(3)
    grad = 1e-3 * rng.standard_normal((d, d))
    f = np.linalg.norm(evaluate_force(model, x @ grad.T, model.bonds.state0), axis=1)
    deep = _interior(model, 2.0 * model.horizon)
    assert deep.any() and f[deep].max() <= 1e-10 * f.max()


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_tangent_is_the_linearised_force(build, dimension):
    size = [0.02, 0.02, 0.02] if dimension == "3d" else [0.03, 0.02]
    model = build(lps_case(dimension, nu=0.3, geometry__size=size))
    n, d = model.n, model.dim
    k = model.material.stiffness_coo(model.lattice.points, model.bonds.arrays, model.bonds.state0)
    a = sp.csr_matrix((k[2], (k[0], k[1])), shape=(n * d, n * d))
    assert abs(a - a.T).max() <= 1e-12 * abs(a).max()
    rng = np.random.default_rng(5)
    u = 1e-9 * rng.standard_normal((n, d))  # small: the force's nonlinearity is O(|u|^2)
    f = evaluate_force(model, u, model.bonds.state0).ravel()
    assert np.linalg.norm(a @ u.ravel() + f) <= 1e-6 * np.linalg.norm(f)


@pytest.mark.parametrize("dimension", ["plane_stress", "plane_strain", "3d"])
@pytest.mark.parametrize("nu", [-0.5, 0.1, 0.45])
def test_time_step_and_adr_density_bound_the_spectrum(build, dimension, nu):
    size = [0.02, 0.016, 0.012] if dimension == "3d" else [0.03, 0.02]
    model = build(lps_case(dimension, nu=nu, geometry__size=size))
    n, d = model.n, model.dim
    k = model.material.stiffness_coo(model.lattice.points, model.bonds.arrays, model.bonds.state0)
    a = sp.csr_matrix((k[2], (k[0], k[1])), shape=(n * d, n * d))
    lam = spla.eigsh(a, k=1, which="LA", return_eigenvectors=False)[0]
    acc = np.empty(n)
    model.material.stability_sum(model.bonds.arrays, acc)
    # central differences are stable for dt <= 2 / omega_max = 2 sqrt(rho / lam)
    assert model.stable_dt() <= 2.0 * math.sqrt(model.density / lam) * (1 + 1e-12)
    assert lam <= 2.0 * acc.max()
    dens = np.empty((n, d))
    model.material.gershgorin_density(model.lattice.points, model.bonds.arrays, dens)
    scaled = sp.diags(1.0 / np.sqrt(dens.ravel())) @ a @ sp.diags(1.0 / np.sqrt(dens.ravel()))
    assert spla.eigsh(scaled, k=1, which="LA", return_eigenvectors=False)[0] <= 4.0


def test_short_range_contact_takes_the_bulk_modulus_micromodulus():
    """LPS with ``contact.short_range`` used to raise TypeError when the solver was built (the
    contact read the model's c0, None for LPS; issue 28). Its micro-modulus is now the
    constant-kernel bond-based c of the same bulk modulus: LAMMPS peri/lps's 18 K / (pi
    delta^4) in 3D (pair_peri_lps.cpp), the constant kernel's c0 at the bond-based nu."""
    from perifrac.damage.critical_stretch import CriticalStretch
    from perifrac.material.constants import micromodulus_constant
    from perifrac.material.kernels import get_kernel
    from perifrac.material.lps import Lps
    from perifrac.run import run_case

    data = plate_case(material__model="lps", material__poissons_ratio=1.0 / 3.0)
    data["contact"] = {"short_range": True}
    result = run_case(from_mapping(data), None)
    assert result.summary["status"] == "completed"
    e, delta, dx = PAPER_MATERIAL["youngs_modulus"], 0.006, 0.002  # plate_case: m = 3
    constant = get_kernel("constant")

    def lps(dimension, nu, volume):
        return Lps(
            "constant", dimension, e, nu, CriticalStretch(math.inf), delta, dx, volume, "none"
        )

    plane = lps("plane_stress", 1.0 / 3.0, dx * dx)  # thickness 1 m
    bond = micromodulus_constant(constant, "plane_stress", e, delta)
    assert plane.contact_modulus == pytest.approx(bond, rel=1e-12)
    solid = lps("3d", 0.3, dx**3)
    kappa = e / (3.0 * (1.0 - 2.0 * 0.3))  # the bulk modulus
    assert solid.contact_modulus == pytest.approx(18.0 * kappa / (math.pi * delta**4), rel=1e-12)
