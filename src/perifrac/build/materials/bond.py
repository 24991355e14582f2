"""The paper's bond-based material of a case (``material.model: bond``)."""

from __future__ import annotations

import math

from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.errors import CaseError
from perifrac.material.bond_based import BondBased
from perifrac.material.calibration import lattice_calibration
from perifrac.material.constants import critical_stretch, micromodulus_constant
from perifrac.material.kernels import get_kernel
from perifrac.schema import Case


def bond_material(case: Case, horizon: float, volume: float) -> BondBased:
    """The paper's :class:`~perifrac.material.bond_based.BondBased` of ``case``; raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    for key in ("poissons_ratio", "influence", "influence_correction"):
        if getattr(m, key) is not None:
            raise CaseError(
                f"material.{key}",
                getattr(m, key),
                "is for material.model: lps; bond-based fixes nu per dimension (1/3 plane "
                "stress, 1/4 plane strain and 3d)",
            )
    if m.alpha is not None and m.breaking != "lammps":
        raise CaseError("material.alpha", m.alpha, "is for material.breaking: lammps")
    if m.breaking == "lammps" and m.critical_stretch.source == "none":
        raise CaseError(
            "material.breaking", m.breaking, "needs a critical stretch (s00), not source none"
        )
    kernel = get_kernel(m.kernel)
    thickness = case.geometry.thickness if case.dim == 2 else 1.0
    # 2D constants are per unit thickness (docs/theory.md section 1)
    c0 = micromodulus_constant(kernel, case.dimension, m.youngs_modulus, horizon) / thickness
    s0 = _s0(case, kernel, horizon)
    if m.calibration == "lattice":
        factor = lattice_calibration(
            kernel, case.dimension, case.discretization.horizon_factor, m.partial_volume
        )
        c0 *= factor
        if m.critical_stretch.source in ("paper", "energy"):
            s0 /= math.sqrt(factor)  # G0 is proportional to c0 s0^2: keep the fracture energy
    return BondBased(
        kernel=kernel,
        dimension=case.dimension,
        youngs_modulus=m.youngs_modulus,
        c0=c0,
        damage=CriticalStretch(s0),
        horizon=horizon,
        dx=case.discretization.dx,
        volume=volume,
        partial_volume=m.partial_volume,
    )


def _s0(case: Case, kernel, horizon: float) -> float:
    m = case.material
    src = m.critical_stretch.source
    if src == "none":
        return math.inf
    if src == "calibrated":
        from perifrac.material.toughness import calibrated_factor

        factor = calibrated_factor(case)
        src = "paper"
    else:
        factor = 1.0
    if src == "paper" and case.dim == 3:
        raise CaseError(
            "material.critical_stretch.source",
            src,
            "'paper' (Eq. 13/14) is 2D only; use 'energy', 'strength' or 'value'",
        )
    return (
        critical_stretch(
            src,
            kernel=kernel,
            dimension=case.dimension,
            youngs_modulus=m.youngs_modulus,
            horizon=horizon,
            fracture_energy=m.fracture_energy,
            tensile_strength=m.tensile_strength,
            value=m.critical_stretch.value,
        )
        / factor
    )
