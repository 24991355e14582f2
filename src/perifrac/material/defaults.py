"""The members of the :class:`~perifrac.material.interface.Material` protocol that follow from
the others, for a material to inherit (the bond-based model, LPS and the tests' own material
do).

A material that keeps these gets: its kernels' ``law`` from its ``params`` and its damage
model; its critical stretch, summary entries and ``info`` lines from its damage model; no
work on its bonds (``on_bonds`` returns itself, ``check_bonds`` accepts any) and no first pass
to split for a rank (``split_params`` is None).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from perifrac.bonds.arrays import BondArrays
from perifrac.damage.interface import loop_memory


class MaterialDefaults:
    """Defaults of the material protocol; a material overrides what it does otherwise."""

    def law(self, history: Mapping[str, np.ndarray]) -> tuple:
        """The kernels' ``law``: (``params``, the damage model's kernel parameters over a
        state's damage ``history``, the loop's memory,
        :func:`~perifrac.damage.interface.loop_memory`)."""
        damage = self.damage
        return self.params, damage.kernel_params(history), loop_memory(damage, history)

    @property
    def critical_stretch(self) -> float:
        """The damage model's (inf where bonds never break)."""
        return self.damage.critical_stretch

    @property
    def onset_stretch(self) -> float:
        """The stretch up to which every bond is elastic: the damage model's ``onset_stretch``
        (a softening law's s_y), else its critical stretch."""
        damage = self.damage
        return getattr(damage, "onset_stretch", damage.critical_stretch)

    def summary(self) -> dict:
        """summary.json's entries: no c0, the damage model's, the model and its Poisson's
        ratio."""
        return {
            "c0": None,
            **self.damage.summary(),
            "model": self.model,
            "poissons_ratio": self.poisson,
        }

    def info_lines(self, factor: float | None) -> list[tuple[str, str]]:
        """The damage model's ``info`` lines."""
        return self.damage.info_lines(factor, f"the {self.model} material's rule")

    def on_bonds(self, bonds: BondArrays, exchange=None):
        """Itself: nothing of it depends on the bonds."""
        return self

    def check_bonds(self, bonds: BondArrays) -> None:
        """Any bonds will do."""

    def split_params(self) -> None:
        """None: no first pass, so a rank's kernels run as they are."""
        return None
