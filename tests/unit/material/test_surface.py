"""The energy-method surface correction (perifrac.material.surface)."""

import numpy as np
import pytest

from perifrac.errors import CaseError
from perifrac.material.kernels import get_kernel
from perifrac.material.surface import bulk_energy
from tests.conftest import plate_case


def _energies(model) -> np.ndarray:
    """W_i^a of every particle under the uniaxial strain eps_aa, up to a constant, (n, d): the
    model's own micro-moduli, its reference partial volumes, s = e n_a^2."""
    b = model.bonds
    rows = b.rows()
    pts = model.lattice.points
    unit = (pts[b.indices] - pts[rows]) / b.lengths[:, None]
    cv = model.bonds.cv * (model.bonds.vfac if model.material.current_rule else 1.0)
    w = (cv * b.lengths)[:, None] * unit**4
    return np.stack([np.bincount(rows, w[:, a], minlength=model.n) for a in range(model.dim)], 1)


def _interior(model) -> np.ndarray:
    """Particles whose family is complete: more than a horizon from every side."""
    pts, h = model.lattice.points, model.horizon
    return np.all((pts > pts.min(0) + h * 1.001) & (pts < pts.max(0) - h * 1.001), axis=1)


def _factor(plain, corrected) -> np.ndarray:
    """G_ij of each bond entry, 1 where the quartic kernel vanishes (|xi| = delta)."""
    live = plain.bonds.cv > 0.0
    return np.divide(
        corrected.bonds.cv, plain.bonds.cv, out=np.ones_like(plain.bonds.cv), where=live
    )


def _pair(dimension, build, **overrides):
    """The plate without and with the correction; 3D: 15 x 14 x 14 cells, so some families
    are complete."""
    size = [0.03, 0.028, 0.028] if dimension == "3d" else [0.06, 0.04]
    overrides = {"geometry__size": size, **overrides}
    plain = build(plate_case(dimension, **overrides))
    corrected = build(plate_case(dimension, material__surface_correction="energy", **overrides))
    return plain, corrected


@pytest.mark.parametrize("dimension", ["plane_stress", "3d"])
@pytest.mark.parametrize("rule", ["paper-current", "none"])
def test_bulk_is_untouched_and_surfaces_only_stiffen(build, dimension, rule):
    plain, corrected = _pair(dimension, build, material__partial_volume=rule)
    factor = _factor(plain, corrected)
    rows = plain.bonds.rows()
    inner = _interior(plain)
    # a bond between two complete families keeps its micro-modulus (g = 1 at both ends)
    both = inner[rows] & inner[plain.bonds.indices]
    assert both.any()
    assert np.allclose(factor[both], 1.0, rtol=0.0, atol=1e-12)
    # a particle never holds more than the bulk's family, so g >= 1 and G >= 1
    assert factor.min() >= 1.0 - 1e-12 and factor.max() > 1.1
    # G_ij = G_ji: the pair force stays equal and opposite
    assert np.array_equal(factor, factor[plain.bonds.mirror()])
    # the interior family's closed sum is what a complete family of the model holds
    kernel = get_kernel("quartic")
    bulk = bulk_energy(kernel, plain.dim, 3.0, "none" if rule == "none" else "paper-reference")
    w = _energies(plain)[inner]
    assert np.allclose(w / w[0], 1.0, atol=1e-12)
    assert np.allclose(bulk / bulk[0], w[0] / w[0][0], rtol=1e-12)


def test_the_surface_row_stores_the_bulk_energy_along_the_surface(build):
    """The beam's case: axial strain parallel to a free surface."""
    plain, corrected = _pair("plane_stress", build, geometry__size=[0.1, 0.04])
    pts = plain.lattice.points
    # mid-span, the surface row (y = dx/2) against the middle row
    col = np.isclose(pts[:, 0], 0.051)
    row = np.flatnonzero(col & np.isclose(pts[:, 1], 0.001))[0]
    mid = np.flatnonzero(col & np.isclose(pts[:, 1], 0.021))[0]
    before, after = _energies(plain), _energies(corrected)
    # measured: 0.7875 of the bulk before, 0.9987 after (the normal direction, 0.50 -> 0.75,
    # is only half mended: a bond's factor is the mean of its two ends)
    assert before[row, 0] / before[mid, 0] == pytest.approx(0.7875, abs=1e-3)
    assert after[row, 0] / after[mid, 0] == pytest.approx(1.0, abs=0.005)
    # over the whole plate the mean deviation from the bulk falls for both axes (measured
    # x: 0.051 -> 0.025, y: 0.083 -> 0.049)
    for a in (0, 1):
        dev_before = np.mean(np.abs(before[:, a] / before[mid, a] - 1.0))
        dev_after = np.mean(np.abs(after[:, a] / after[mid, a] - 1.0))
        assert dev_after < 0.6 * dev_before


def test_a_pre_crack_face_is_a_surface(build):
    crack = {"points": [[0.03, 0.0], [0.03, 0.02]]}
    plain = build(plate_case(geometry__cracks=[crack], geometry__size=[0.06, 0.04]))
    corrected = build(
        plate_case(
            geometry__cracks=[crack],
            geometry__size=[0.06, 0.04],
            material__surface_correction="energy",
        )
    )
    factor = _factor(plain, corrected)
    rows = plain.bonds.rows()
    pts = plain.lattice.points
    # particles beside the crack face, away from the outer sides, get stiffer bonds
    beside = (
        (np.abs(pts[rows, 0] - 0.03) < 0.002) & (pts[rows, 1] > 0.008) & (pts[rows, 1] < 0.012)
    )
    assert factor[beside & (plain.bonds.cv > 0.0)].min() > 1.0


def test_unknown_surface_correction_is_refused(build):
    with pytest.raises(CaseError, match="material.surface_correction"):
        build(plate_case(material__surface_correction="volume"))
