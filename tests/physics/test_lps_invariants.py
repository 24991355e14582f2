"""Physical invariants of the linear peridynamic solid: Newton's third law, momentum and
energy in free explicit dynamics, stability at the stable dt, fracture, and the coarse slab
against FEM."""

import numpy as np
import pytest

from perifrac.case import load_case
from perifrac.reference import fem
from perifrac.run import run_case
from perifrac.solvers.forcing import evaluate_force
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case, with_hole_and_crack

LPS = dict(material__model="lps", material__poissons_ratio=0.2)


def _random_u(model, scale, seed):
    rng = np.random.default_rng(seed)
    return scale * model.lattice.dx * rng.standard_normal((model.n, model.dim))


@pytest.mark.parametrize("dimension", ["plane_stress", "plane_strain", "3d"])
@pytest.mark.parametrize("influence", ["constant", "quartic"])
def test_internal_forces_sum_to_zero(build, dimension, influence):
    data = plate_case(dimension, **LPS, material__influence=influence)
    with_hole_and_crack(data, dimension)  # irregular neighbourhoods
    model = build(data)
    state = model.bonds.state0.copy()
    # broken bonds change the dilatations; both entries of a bond break together, as the
    # kernels' stretch criterion (symmetric in i and j) breaks them
    state[(model.bonds.rows() + model.bonds.indices) % 7 == 0] = 0
    f = evaluate_force(model, _random_u(model, 0.05, 1), state) * model.volume
    total = np.abs(f.sum(axis=0))
    scale = np.abs(f).sum(axis=0)
    # t_ij + t_ji acts on i and its negative on j: f is antisymmetric pair by pair, so the
    # sum is round-off (relative 1e-12, engine issue)
    assert np.all(total <= 1e-12 * scale)


def _momenta(model, s, dt):
    v = (s.u - s.u_prev) / dt
    pos = model.lattice.points + 0.5 * (s.u + s.u_prev)
    if model.dim == 2:
        ang = np.sum(pos[:, 0] * v[:, 1] - pos[:, 1] * v[:, 0])
    else:
        ang = np.cross(pos, v).sum(axis=0)
    return v.sum(axis=0), ang, np.abs(v).sum(), np.abs(pos).max() * np.abs(v).sum()


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
def test_momentum_conserved_free_dynamics(build, dimension):
    model = build(plate_case(dimension, **LPS))
    dt = 0.5 * model.stable_dt()
    state = initial_state(model, dt)
    state.u[:] = _random_u(model, 1e-3, 2)
    state.u_prev[:] = state.u - _random_u(model, 1e-3, 3) * 1e-2
    p0, l0, vs, ls = _momenta(model, state, dt)
    advance(model, state, 400, 0.0, 0.0, 0.0, np.inf)
    p1, l1, _, _ = _momenta(model, state, dt)
    assert np.all(np.abs(p1 - p0) <= 1e-12 * vs)
    # the bound of tests/physics/test_newton.py: round-off plus O(dt^2 |a|)
    assert np.all(np.abs(np.asarray(l1) - np.asarray(l0)) <= 1e-9 * ls)


def _total_energy(model, state):
    probe = state.copy()
    advance(model, probe, 1, 0.0, 0.0, 0.0, np.inf)
    v = (probe.u - state.u_prev) / (2.0 * state.dt)  # the central velocity at step n
    w = np.empty(model.n)
    model.material.strain_energy_density(
        model.lattice.points, state.u, model.bonds.arrays, state.bond_state, w
    )
    return 0.5 * model.density * model.volume * np.sum(v * v) + w.sum() * model.volume


def _max_deviation(model, state, steps, every):
    e0 = _total_energy(model, state)
    dev = 0.0
    for _ in range(steps // every):
        advance(model, state, every, 0.0, 0.0, 0.0, np.inf)
        dev = max(dev, abs(_total_energy(model, state) - e0) / e0)
    return dev


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_energy_conserved_free_vibration(build, dimension, nu):
    """Within 0.5 % over 2000 steps (engine issue), as tests/physics/test_energy.py: the
    plate released from its first axial mode, at 0.4 of the stable dt."""
    model = build(plate_case(dimension, material__model="lps", material__poissons_ratio=nu))
    state = initial_state(model, 0.4 * model.stable_dt())
    x = model.lattice.points
    length = model.lattice.upper[0] - model.lattice.lower[0]
    state.u[:, 0] = 1e-6 * np.cos(np.pi * x[:, 0] / length)
    state.u_prev[:] = state.u
    assert _max_deviation(model, state, 2000, 100) < 5e-3


@pytest.mark.parametrize("dimension", ["plane_stress", "plane_strain", "3d"])
@pytest.mark.parametrize("nu", [-0.5, 0.45])
def test_stable_at_the_stable_dt(build, dimension, nu):
    """A random field excites every mode; at the full stable dt (safety 1) none grows. An
    unstable mode grows by a factor above 1 every step, so 2000 steps would take the energy
    far past twice its start; a stable one keeps the energy error bounded (central
    differences conserve a shadow energy)."""
    model = build(plate_case(dimension, material__model="lps", material__poissons_ratio=nu))
    state = initial_state(model, model.stable_dt())
    state.u[:] = _random_u(model, 1e-6, 4)
    state.u_prev[:] = state.u
    assert _max_deviation(model, state, 2000, 500) < 1.0


def test_bonds_break_past_s0(build):
    model = build(plate_case(**LPS, material__critical_stretch={"source": "value", "value": 1e-3}))
    state = initial_state(model, model.stable_dt())
    x = model.lattice.points
    state.u[:, 0] = np.where(x[:, 0] > 0.02, 2e-5, 0.0)  # a 20 um step: stretch 1e-2 > s0
    state.u_prev[:] = state.u
    assert advance(model, state, 1, 0.0, 0.0, 0.0, np.inf) > 0
    cut = model.bonds.rows()
    crossing = (x[cut, 0] > 0.02) != (x[model.bonds.indices, 0] > 0.02)
    assert np.all(state.bond_state[crossing & (model.bonds.lengths < 0.0021)] == 0)


SLAB = "examples/slab_tension.yaml"
LPS_SLAB = ["material.model=lps", "material.poissons_ratio=0.25"]


def test_slab_against_fem_coarse():
    """max |uy| of the slab at dx = 5 mm against P2 FEM with the same nu.

    Bound: with the default ``influence_correction: isotropic`` the interior's elastic
    constants are exact, and what is left comes from the layers within delta of the free
    edges, in proportion to delta / H (measured: +1.9 % at 5 mm, +0.85 % at 2 mm, +0.44 % at
    1 mm; without the correction +6.8 %, +5.7 % and +5.3 %, docs/theory.md). Bond-based PD
    cannot take nu = 0.25 in plane stress at all.
    """
    res = run_case(load_case(SLAB, [*LPS_SLAB, "discretization.dx=0.005"]))
    assert res.summary["model"] == "lps" and res.summary["poissons_ratio"] == 0.25
    model = res.model
    keep = model.lattice.physical_mask()
    ref = fem.slab(0.2, 0.1, 1e-4, 22e9, poisson=0.25, cells_across=20)
    ours = np.abs(res.state.u[keep, 1]).max()
    theirs = np.abs(ref.at(model.lattice.points[keep])[:, 1]).max()
    assert 0.0 < ours / theirs - 1.0 < 0.025


def test_adr_reaches_the_static_equilibrium_of_the_slab():
    """ADR and the static solver meet on the LPS slab at dx = 5 mm, within the bound that
    Eq. (19) gives: each run's out-of-balance force psi = -K_ff (u - u*) on the free degrees
    of freedom, so ||u - u*|| <= ||psi|| / lambda_min(K_ff) for each, and the two are within
    the sum (measured: 8.5e-13 m apart in L2 against the bound 6.1e-10 m, lambda_min =
    1.7e11 N/m^4). Bonds may not break here:
    with the paper's s0 (Eq. 13, falling as dx^-1/2) the coarse slab cracks at its ends, and
    the two solvers' cracks differ (at 10 mm by the whole 1e-4 m of the pull)."""
    over = [*LPS_SLAB, "discretization.dx=0.005", "material.critical_stretch.source=none"]
    runs = [run_case(load_case(SLAB, [*over, f"solver.type={k}"])) for k in ("static", "adr")]
    model = runs[0].model
    free = model.conditions.fixed.reshape(-1) == 0
    rows, cols, vals = model.material.stiffness_coo(
        model.lattice.points, model.bonds.arrays, model.bonds.state0
    )
    size = model.n * model.dim
    k = np.zeros((size, size))
    np.add.at(k, (rows, cols), vals)
    lam_min = np.linalg.eigvalsh(k[np.ix_(free, free)])[0]
    psi = []
    for res in runs:
        f = evaluate_force(model, res.state.u, res.state.bond_state).reshape(-1)
        psi.append(np.linalg.norm(f[free]))  # no body force: psi = L u on free dofs
        assert res.summary["residual"] <= 5e-7  # the slab's beta, paper section 4
    du = np.linalg.norm(runs[1].state.u - runs[0].state.u)
    assert du <= (psi[0] + psi[1]) / lam_min
