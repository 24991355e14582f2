"""Softening bonds on bars: a block pulled apart across one plane dissipates G0 per unit area
(the calibration's check on a lattice, through the force kernel and its history), and the
uniaxial bar of examples/softening_bar.yaml peaks at the tensile strength.

References: G0 and ft themselves (the law's two inputs); the calibration
(perifrac.material.softening) computes both on an interior particle's family, these tests on
a whole lattice with surfaces, through the solvers' own kernels.
"""

import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN
from perifrac.build import build_model
from perifrac.case import from_mapping, load_case
from perifrac.damage.interface import new_history
from perifrac.run import run_case

G0, FT, E = 65.0, 2.7e6, 25.85e9  # the example's concrete (Winkler et al. 2001's benchmark)
THICKNESS = 0.1  # m


def _block(law: str, m: float, dx: float) -> dict:
    return {
        "name": "block",
        "geometry": {"size": [60 * dx, 20 * dx], "thickness": THICKNESS},
        "discretization": {"dx": dx, "horizon_factor": m},
        "material": {
            "youngs_modulus": E,
            "density": 2400.0,
            "fracture_energy": G0,
            "tensile_strength": FT,
            "damage": {"law": law},
        },  # fmt: skip
        "sets": {"left": {"boundary": "left"}, "right": {"boundary": "right"}},
        "boundary_conditions": [
            {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
            {"type": "displacement", "set": "right", "ux": 1e-6},
        ],
        "solver": {"type": "explicit", "steps": 1},
    }


#: the bilinear law at m = 3 in the default suite; the other laws and m = 4 (each law's kernel
#: a compilation of its own, some 18 s) in make verify
CASES = [
    pytest.param(law, m, marks=() if (law, m) == ("bilinear", 3.0) else pytest.mark.slow)
    for law in ("bilinear", "trilinear", "exponential")
    for m in (3.0, 4.0)
]


@pytest.mark.parametrize(("law", "m"), CASES)
def test_a_block_pulled_apart_across_one_plane_dissipates_g0(law, m):
    """The upper half moves up rigidly by w, in steps to full separation, each a pass of the
    force kernel with breaking on (the history grows as in a run); the energy that the bonds
    of the particles below the plane dissipate, over the columns at least a horizon from the
    sides, per unit area, is G0: what the calibration's plane sum promises (measured: within
    1e-9 at m = 3 and 4; the bonds stretch on their envelopes exactly, and the partial-volume
    rule of the lattice is the calibration's)."""
    dx = 0.005
    model = build_model(from_mapping(_block(law, m, dx)))
    mat = model.material
    x = model.lattice.points
    mid = 0.5 * (x[:, 1].min() + x[:, 1].max())
    above = x[:, 1] > mid
    state = model.bonds.state0.copy()
    history = new_history(mat.damage, model.n, model.bonds.n_entries)
    law_params = mat.law(history)
    nbroke = np.zeros(model.n, dtype=np.int64)
    u = np.zeros_like(x)
    w_end = 1.2 * mat.damage.critical_stretch * m * m * dx  # the flattest bond breaks by then
    for w in np.linspace(0.0, w_end, 300)[1:]:
        u[above, 1] = w
        model.kernels.break_bonds(x, u, model.bonds.arrays, state, law_params, nbroke,
                                  model.workspace())  # fmt: skip
    rows = model.bonds.rows()
    cols = model.bonds.indices
    crossing = ~above[rows] & above[cols]
    assert np.all(state[crossing] == BROKEN)  # separated
    assert not np.any(state[~(crossing | (above[rows] & ~above[cols]))] == BROKEN)
    d = mat.damage.dissipated_stretch_energy(history, state)
    energy = model.volume * mat.bond_moduli(model.bonds.arrays) * model.bonds.arrays.length * d
    horizon = m * dx
    inner = (x[rows, 0] > x[:, 0].min() + horizon) & (x[rows, 0] < x[:, 0].max() - horizon)
    columns = np.unique(np.floor(x[rows[inner], 0] / dx)).size
    g = energy[inner & ~above[rows]].sum() / (columns * dx * THICKNESS)
    assert g == pytest.approx(G0, rel=1e-6)


def _bar(dx: float, m: float):
    case = load_case(
        "examples/softening_bar.yaml",
        [
            f"discretization.dx={dx}",
            f"discretization.horizon_factor={m}",
            "output.vtk=false",
            "output.plots=false",
        ],  # fmt: skip
    )
    return run_case(case, None)


def _peak(result) -> float:
    """The peak nominal stress, Pa: the grip's largest reaction over the bar's section."""
    g = result.model.settings.geometry
    return float(result.history["reaction_right_x"].max()) / (g.size[1] * g.thickness)


def test_the_uniaxial_bar_peaks_at_ft():
    result = _bar(0.0025, 3.0)
    assert _peak(result) == pytest.approx(FT, rel=0.02)
    h = result.history
    assert h["reaction_right_x"][-1] < 0.1 * h["reaction_right_x"].max()  # it separated


@pytest.mark.slow
@pytest.mark.parametrize("m", [3.0, 4.0])
@pytest.mark.parametrize("dx", [0.0025, 0.00125])
def test_the_uniaxial_bar_peaks_at_ft_at_two_dx_and_m(dx, m):
    assert _peak(_bar(dx, m)) == pytest.approx(FT, rel=0.02)
