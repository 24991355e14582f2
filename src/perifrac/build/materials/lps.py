"""The linear peridynamic solid of a case (``material.model: lps``) and its factory: the
influence function and its isotropy correction, s0 by the LPS energy integral (over the LPS
toughness table's factor for ``calibrated``), and the reach of its assembled tangent."""

from __future__ import annotations

import dataclasses
import math

from perifrac.build.materials.base import CALIBRATED, MaterialFactory
from perifrac.build.materials.softening import softening_damage
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.errors import CaseError
from perifrac.material.lps import (
    DEFAULT_CORRECTION,
    DEFAULT_INFLUENCE,
    Lps,
    isotropy_coefficient,
    nu_allowed,
    nu_in_range,
)
from perifrac.material.lps import critical_stretch as lps_critical_stretch
from perifrac.material.lps_toughness import lps_toughness_factor
from perifrac.schema import Case, LpsMaterial

#: the assembled LPS tangent couples particles 2 delta apart (perifrac.material.lps): its
#: matrix and factor hold the pattern of a family of twice the horizon, not the bonds' family.
#: Measured (benchmarks/README.md, "The static solver's LPS tangent"): 2319 MB peak for the
#: 2 mm mode I plate's search (40,000 particles), 795 MB at 4 mm and 777 MB for the 1 mm slab,
#: where the bonds' family gave 744, 306 and 461 MB; the 2-delta family gives 2186, 667 and
#: 1204 MB (the plate's search state adds about 100 MB under either tangent)
TANGENT_REACH = 2.0


def lps_material(case: Case, horizon: float, volume: float) -> Lps:
    """The :class:`~perifrac.material.lps.Lps` of ``case`` (no bonds yet); raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    nu = m.poissons_ratio
    if not nu_in_range(case.dimension, nu):
        raise CaseError(
            "material.poissons_ratio",
            nu,
            f"lps in {case.dimension} needs {nu_allowed(case.dimension)}",
        )
    src = m.critical_stretch.source
    influence = m.influence or DEFAULT_INFLUENCE
    isotropy = _isotropy(case, influence)
    if m.damage.softening:
        s0 = 1.0  # a placeholder: the softening law replaces the damage model below
    elif src == "none":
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
            s0 /= toughness(case)
    material = Lps(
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
    if m.damage.softening:

        def energy(_family) -> float:  # the LPS energy construction's s0 of G0
            return lps_critical_stretch(
                influence, case.dimension, m.youngs_modulus, nu, horizon, m.fracture_energy
            )

        material = dataclasses.replace(material, damage=softening_damage(case, material, energy))
    return material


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


def toughness(case: Case) -> float:
    """The LPS toughness table's factor of ``case``
    (:func:`perifrac.material.lps_toughness.lps_toughness_factor`, by nu, the influence
    function, its correction and the pre-cracks' tip); raises :class:`CaseError` where the
    table has none."""
    from perifrac.build.materials.bond import case_tip

    m = case.material
    try:
        return lps_toughness_factor(
            case.dimension,
            m.poissons_ratio,
            m.influence or DEFAULT_INFLUENCE,
            m.influence_correction or DEFAULT_CORRECTION,
            case.discretization.horizon_factor,
            m.partial_volume,
            case_tip(case),
        )
    except KeyError as exc:
        cli = "python -m perifrac.calibration.kfield --model lps"
        raise CaseError(CALIBRATED, "calibrated", f"{exc.args[0]} ({cli} adds one)") from None


class LpsFactory(MaterialFactory):
    """The factory of ``material.model: lps``."""

    schema = LpsMaterial
    tangent_reach = TANGENT_REACH

    def build(self, case: Case, horizon: float, volume: float) -> Lps:
        return lps_material(case, horizon, volume)

    def describe(self, spec: LpsMaterial) -> str:
        return f"lps, nu = {spec.poissons_ratio:g}"

    def toughness_factor(self, case: Case) -> float:
        return toughness(case)
