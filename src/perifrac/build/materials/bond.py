"""The paper's bond-based material of a case (``material.model: bond``, the default) and its
factory: the micro-modulus c0 of its kernel (calibrated to the lattice where asked), s0 of
the critical-stretch source (over the toughness table's factor for ``calibrated``), LAMMPS
``peri/pmb``'s breaking rule, material blocks and the surface correction."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from perifrac.bonds.search import BondFamily
from perifrac.build.blocks import block_set
from perifrac.build.inputs import finite_positive, refuse_derived
from perifrac.build.materials.base import CALIBRATED, MaterialFactory
from perifrac.build.materials.softening import softening_damage
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.damage.lammps import ALPHA, LammpsRule
from perifrac.errors import CaseError
from perifrac.material.blocks import Blocks
from perifrac.material.bond_based import BondBased
from perifrac.material.calibration import (
    continuum_moduli,
    discrete_moduli,
    lattice_calibration,
)
from perifrac.material.constants import critical_stretch, micromodulus_constant
from perifrac.material.kernels import get_kernel
from perifrac.material.surface import surface_factors
from perifrac.material.toughness import toughness_factor
from perifrac.schema import BondMaterial, Case


def bond_material(case: Case, horizon: float, volume: float) -> BondBased:
    """The paper's :class:`~perifrac.material.bond_based.BondBased` of ``case``; raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    if m.alpha is not None and m.breaking != "lammps":
        raise CaseError("material.alpha", m.alpha, "is for material.breaking: lammps")
    if m.breaking == "lammps" and m.critical_stretch.source == "none":
        raise CaseError(
            "material.breaking", m.breaking, "needs a critical stretch (s00), not source none"
        )
    kernel = get_kernel(m.kernel)
    _check_lattice_stiffness(case, kernel)
    thickness = case.geometry.thickness if case.dim == 2 else 1.0
    # 2D constants are per unit thickness (docs/theory.md section 1)
    try:
        c0 = micromodulus_constant(kernel, case.dimension, m.youngs_modulus, horizon) / thickness
    except (ZeroDivisionError, OverflowError):  # delta^(d+1) underflows to 0, or E / it
        c0 = math.inf
    if not finite_positive(c0):
        raise refuse_derived(case, f"the micro-modulus c0 = {c0:g}")
    s0 = 1.0 if m.damage.softening else _s0(case, kernel, horizon)  # softening: its own
    if m.calibration == "lattice":
        factor = lattice_calibration(
            kernel, case.dimension, case.discretization.horizon_factor, m.partial_volume
        )
        c0 *= factor
        if not finite_positive(c0):
            raise refuse_derived(case, f"the lattice-calibrated micro-modulus c0 = {c0:g}")
        if m.critical_stretch.source in ("paper", "energy"):
            s0 /= math.sqrt(factor)  # G0 is proportional to c0 s0^2: keep the fracture energy
    material = BondBased(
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
    if m.damage.softening:
        material = dataclasses.replace(material, damage=softening_damage(case, material))
    return material


#: the least axial stiffness C11 of an interior lattice particle's bonds, as a fraction of
#: the continuum's, that a lattice body takes: the quartic kernel vanishes at the horizon,
#: so at horizon_factor 1 every bond (of length dx) has c = 0, a body without stiffness (and
#: a division by zero in ``calibration: lattice`` and ``surface_correction: energy``, which
#: scale by lattice sums); at 1.01 the bonds carry 0.002 of C11 in 2D
#: (:func:`perifrac.material.calibration.discrete_moduli`)
MIN_LATTICE_STIFFNESS = 1e-3


def _check_lattice_stiffness(case: Case, kernel) -> None:
    """Refuse a horizon at which the kernel leaves a lattice body's bonds (nearly) without
    stiffness (:data:`MIN_LATTICE_STIFFNESS`); an imported body's bonds are its own."""
    if case.geometry.mesh is not None or case.geometry.points is not None:
        return
    m = case.material
    factor = case.discretization.horizon_factor
    ratio = (
        discrete_moduli(kernel, case.dimension, factor, m.partial_volume)["C11"]
        / continuum_moduli(case.dimension, 1.0)["C11"]
    )
    if not ratio >= MIN_LATTICE_STIFFNESS:
        raise CaseError(
            "discretization.horizon_factor",
            factor,
            f"with material.kernel {m.kernel!r} the lattice's bonds carry {ratio:.2g} of the "
            "continuum's axial stiffness (the kernel vanishes at the horizon); "
            f"at least {MIN_LATTICE_STIFFNESS:g} needs a larger horizon_factor (the default "
            "is 3) or kernel constant",
        )


def _s0(case: Case, kernel, horizon: float) -> float:
    """s0 of the case's ``critical_stretch`` for ``kernel`` at ``horizon`` (m)."""
    m = case.material
    src = m.critical_stretch.source
    if src == "none":
        return math.inf
    if src == "calibrated":
        factor = toughness(case)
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


def case_tip(case: Case) -> str:
    """The tip the case's pre-cracks share, whose toughness factor a calibrated s0 takes:
    ``cut`` for a case without pre-cracks; raises :class:`CaseError` for a mix of cut and
    grown ones (the factors differ, and s0 is one per material)."""
    tips = sorted({c.tip for c in case.geometry.cracks})
    if len(tips) > 1:
        raise CaseError(
            CALIBRATED,
            "calibrated",
            "takes the toughness factor of one kind of tip: give every pre-crack the same "
            f"geometry.cracks[].tip (got {', '.join(tips)})",
        )
    return tips[0] if tips else "cut"


def toughness(case: Case) -> float:
    """The toughness table's factor of the bond-based ``case``
    (:func:`perifrac.material.toughness.toughness_factor`); raises :class:`CaseError` where
    the table has none."""
    m = case.material
    if m.calibration != "continuum":
        raise CaseError(
            CALIBRATED,
            "calibrated",
            "the toughness table holds the continuum calibration: needs calibration: continuum",
        )
    try:
        return toughness_factor(
            case.dimension,
            m.kernel,
            case.discretization.horizon_factor,
            m.partial_volume,
            case_tip(case),
            m.surface_correction,
        )
    except KeyError as exc:
        cli = "python -m perifrac.calibration.kfield"
        if m.surface_correction != "none":
            cli += f" --surface-correction {m.surface_correction}"
        raise CaseError(CALIBRATED, "calibrated", f"{exc.args[0]} ({cli} adds one)") from None


class BondFactory(MaterialFactory):
    """The factory of ``material.model: bond``."""

    schema = BondMaterial

    def build(self, case: Case, horizon: float, volume: float) -> BondBased:
        """:func:`bond_material`, its damage model LAMMPS's rule (:mod:`perifrac.damage.lammps`:
        the rule's own pass breaks bonds) where ``material.breaking`` asks."""
        m = case.material
        if m.breaking == "lammps" and case.blocks:
            raise CaseError(
                "material.breaking",
                m.breaking,
                "takes one material (one s00 and alpha), not blocks",
            )
        if m.breaking == "lammps" and m.damage.softening:
            raise CaseError(
                "material.breaking",
                m.breaking,
                f"is LAMMPS's brittle rule; damage.law {m.damage.law} takes breaking: perifrac",
            )
        material = bond_material(case, horizon, volume)
        if m.breaking == "lammps":
            rule = LammpsRule(material.critical_stretch, ALPHA if m.alpha is None else m.alpha)
            material = dataclasses.replace(material, damage=rule)
        return material

    def describe(self, spec: BondMaterial) -> str:
        return f"{spec.kernel} kernel"

    def toughness_factor(self, case: Case) -> float:
        return toughness(case)

    def blocks(
        self,
        case: Case,
        sets: dict[str, np.ndarray],
        material: BondBased,
        horizon: float,
        volume: float,
    ) -> Blocks:
        """:func:`perifrac.build.blocks.block_set`, each block's material made by
        :func:`bond_material`."""
        return block_set(case, sets, material, horizon, volume, bond_material)

    def check_off_lattice(self, case: Case, key: str) -> None:
        """The surface correction and the lattice calibration are a lattice's."""
        m = case.material
        if m.surface_correction != "none":
            raise CaseError(
                "material.surface_correction",
                m.surface_correction,
                f"is for lattice bodies; with {key}: use none",
            )
        if m.calibration != "continuum":
            raise CaseError(
                "material.calibration",
                m.calibration,
                f"with {key} use continuum: the lattice calibration is a lattice's sum",
            )

    def surface_factors(
        self,
        case: Case,
        material: BondBased,
        points: np.ndarray,
        family: BondFamily,
        exchange=None,
    ) -> np.ndarray | None:
        """:func:`perifrac.material.surface.surface_factors` for ``surface_correction:
        energy``."""
        if case.material.surface_correction != "energy":
            return None
        m = case.discretization.horizon_factor
        return surface_factors(material, m, points, family, exchange)
