"""A material added at run time, as a new one is: its schema class, its factory, and the one
line that registers both (:func:`perifrac.build.registry.register_material`). The law is the
paper's bond-based one with the constant kernel, its micro-modulus ``scale`` times the
energy match's; the bonds never break."""

from __future__ import annotations

import math
from typing import Literal

from perifrac.build.materials.base import MaterialFactory
from perifrac.build.registry import register_material
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.material.bond_based import BondBased
from perifrac.material.constants import micromodulus_constant
from perifrac.material.kernels import get_kernel
from perifrac.schema import Case, MaterialSpec, PositiveFloat

#: its name in ``material.model``
NAME = "scaled"


class ScaledMaterial(MaterialSpec):
    """The keys of ``material.model: scaled``: the common ones and ``scale``."""

    model: Literal["scaled"]
    scale: PositiveFloat = 1.0  # the energy match's c0 unscaled


class ScaledFactory(MaterialFactory):
    """Builds the constant kernel's bond-based material, c0 times ``scale``."""

    schema = ScaledMaterial

    def build(self, case: Case, horizon: float, volume: float) -> BondBased:
        m = case.material
        kernel = get_kernel("constant")
        thickness = case.geometry.thickness if case.dim == 2 else 1.0
        c0 = micromodulus_constant(kernel, case.dimension, m.youngs_modulus, horizon)
        return BondBased(
            kernel=kernel,
            dimension=case.dimension,
            youngs_modulus=m.scale * m.youngs_modulus,
            c0=m.scale * c0 / thickness,
            damage=CriticalStretch(math.inf),  # bonds never break
            horizon=horizon,
            dx=case.discretization.dx,
            volume=volume,
            partial_volume=m.partial_volume,
        )

    def describe(self, spec: ScaledMaterial) -> str:
        return f"constant kernel, c0 x {spec.scale:g}"


register_material(NAME, ScaledMaterial, ScaledFactory())
