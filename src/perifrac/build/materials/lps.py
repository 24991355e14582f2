"""The linear peridynamic solid of a case (``material.model: lps``)."""

from __future__ import annotations

import math

from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.errors import MISSING, CaseError
from perifrac.material.lps import (
    DEFAULT_CORRECTION,
    DEFAULT_INFLUENCE,
    Lps,
    isotropy_coefficient,
    nu_allowed,
    nu_in_range,
)
from perifrac.material.lps import critical_stretch as lps_critical_stretch
from perifrac.schema import Case


def lps_material(case: Case, horizon: float, volume: float) -> Lps:
    """The :class:`~perifrac.material.lps.Lps` of ``case`` (no bonds yet); raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    nu = m.poissons_ratio
    if nu is None:
        raise CaseError("material.poissons_ratio", MISSING, "is required for material.model: lps")
    if not nu_in_range(case.dimension, nu):
        raise CaseError(
            "material.poissons_ratio",
            nu,
            f"lps in {case.dimension} needs {nu_allowed(case.dimension)}",
        )
    if m.calibration != "continuum":
        raise CaseError(
            "material.calibration",
            m.calibration,
            "lps takes continuum only: the lattice calibration scales the bond-based c0, and "
            "LPS normalises by each particle's discrete weighted volume",
        )
    if m.surface_correction != "none":
        raise CaseError(
            "material.surface_correction",
            m.surface_correction,
            "lps takes none only: its weighted volume and dilatation use each particle's "
            "actual neighbourhood",
        )
    src = m.critical_stretch.source
    if m.breaking != "perifrac":
        raise CaseError(
            "material.breaking", m.breaking, "lps takes perifrac only (LAMMPS's rule is PMB's)"
        )
    influence = m.influence or DEFAULT_INFLUENCE
    isotropy = _isotropy(case, influence)
    if src == "none":
        s0 = math.inf
    elif src == "value":
        s0 = m.critical_stretch.value
    elif src == "strength":
        s0 = m.tensile_strength / m.youngs_modulus
    else:  # paper, energy, calibrated: G0 by the energy integral of perifrac.material.lps
        s0 = lps_critical_stretch(
            influence, case.dimension, m.youngs_modulus, nu, horizon, m.fracture_energy
        )
        if src == "calibrated":  # over the LPS table's factor (perifrac.material.lps_toughness)
            from perifrac.material.toughness import calibrated_factor

            s0 /= calibrated_factor(case)
    return Lps(
        influence=influence,
        dimension=case.dimension,
        youngs_modulus=m.youngs_modulus,
        poissons_ratio=nu,
        damage=CriticalStretch(s0),
        horizon=horizon,
        dx=case.discretization.dx,
        volume=volume,
        partial_volume=m.partial_volume,
        isotropy=isotropy,
    )


def _isotropy(case: Case, influence: str) -> float:
    """c of LPS's direction factor on w (0 for ``influence_correction: none``); raises
    :class:`CaseError` where no positive factor makes the fourth moment isotropic."""
    correction = case.material.influence_correction or DEFAULT_CORRECTION
    if correction == "none":
        return 0.0
    m = case.discretization.horizon_factor
    c = isotropy_coefficient(influence, case.dim, m, case.material.partial_volume)
    if c is None:
        raise CaseError(
            "material.influence_correction",
            correction,
            f"needs a lattice whose bonds off the axes can balance the axial ones, which "
            f"horizon_factor {m} does not give (it takes at least sqrt(2) and a positive "
            f"factor on every bond): use none",
        )
    return c
