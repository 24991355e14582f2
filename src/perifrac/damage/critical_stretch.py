"""The paper's brittle rule (Eq. 6): a bond breaks for good once its stretch reaches s0.

One damage model serves a body of one material (s0 a scalar) and material blocks, whose
interface rules give every bond entry its own s0 (:mod:`perifrac.material.blocks`; s0 an
array over the entries, inf on those that never break). No-fail sets and unbreakable blocks
are bond states (``UNBREAKABLE``, :mod:`perifrac.bonds.arrays`) that this rule never breaks.
It keeps no history: the bond state is all it needs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from perifrac.bonds.arrays import INTACT
from perifrac.damage.interface import bond_fails, damaged_coef, entry_value
from perifrac.serial import SERIAL


class CriticalStretchParams(NamedTuple):
    """The rule's constant in the force loop: s0, a float or one per bond entry, shape
    (nb,) (inf where a bond never breaks)."""

    s0: float | np.ndarray


def _is_mine(damage) -> bool:
    return isinstance(damage, types.BaseNamedTuple) and (
        damage.instance_class is CriticalStretchParams
    )


@overload(bond_fails, inline="always")
def _overload_bond_fails(damage, memory, st, k, dl2, den, allow_break):
    """s >= s0 (dl2 >= s0 den, den > 0), an intact entry and breaking allowed: paper
    Eq. (6)."""
    if not _is_mine(damage):
        return None

    def impl(damage, memory, st, k, dl2, den, allow_break):
        return (allow_break != 0) & (st == INTACT) & (dl2 >= entry_value(damage.s0, k) * den)

    return impl


@overload(damaged_coef, inline="always")
def _overload_damaged_coef(damage, memory, k, dl2, den, coef):
    """An entry not broken carries its whole force: the coefficient as it is."""
    if not _is_mine(damage):
        return None

    def impl(damage, memory, k, dl2, den, coef):
        return coef

    return impl


@dataclass(frozen=True, eq=False)
class CriticalStretch:
    """The brittle rule of paper Eq. (6) (:class:`~perifrac.damage.interface.DamageModel`).

    Parameters
    ----------
    s0
        The critical stretch, inf where bonds never break; or one per bond entry, shape (nb,)
        (material blocks).
    smallest
        For s0 per entry, the smallest over the breakable entries (what the increment bounds
        and the summary read); None for a scalar s0.
    """

    s0: float | np.ndarray
    smallest: float | None = None
    name: str = field(default="critical-stretch", init=False)
    fields: tuple = field(default=(), init=False)
    after_step = None

    @property
    def critical_stretch(self) -> float:
        if isinstance(self.s0, np.ndarray):
            return math.inf if self.smallest is None else self.smallest
        return self.s0

    @property
    def per_entry(self) -> bool:
        """Whether s0 is one per bond entry (material blocks)."""
        return isinstance(self.s0, np.ndarray)

    @property
    def entry_stretches(self) -> tuple[float]:
        """(s0,): what a bond entry of material blocks takes of it."""
        return (self.critical_stretch,)

    def over_entries(
        self, stretches: np.ndarray, unbreakable: np.ndarray, comm=SERIAL
    ) -> CriticalStretch:
        """This rule over bond entries of s0 ``stretches[0]`` (shape (1, nb)): one s0 where
        the breakable entries share one (or there are none), else one per entry (inf on the
        unbreakable ones; the smallest breakable one is the critical stretch).

        The values are those of the whole body: a rank's entries (``comm``, a parallel run)
        are joined with every other rank's, so that all ranks take the same kind of s0 and
        the same smallest one, which the increment bounds read (issue 33: a weak block on
        one rank alone had given the ranks different ADR splits, and a hang)."""
        s0 = stretches[0]
        values = np.unique(np.asarray(comm.concat(np.unique(s0[~unbreakable]).tolist())))
        if values.size <= 1:
            return CriticalStretch(float(values[0]) if values.size else self.critical_stretch)
        return CriticalStretch(np.where(unbreakable, np.inf, s0), float(values.min()))

    def kernel_params(self, history: Mapping[str, np.ndarray]) -> CriticalStretchParams:
        return CriticalStretchParams(self.s0)

    def info_lines(self, factor: float | None, plain: str) -> list[tuple[str, str]]:
        """``perifrac info``'s line: s0, and where it was calibrated (``factor``, the toughness
        factor) the s0 of the energy rule ``plain`` names, which it divides."""
        s0 = self.critical_stretch
        if factor is None:
            return [("s0", f"{s0:.6g}")]
        text = (
            f"{s0:.6g} (calibrated: {plain}'s {s0 * factor:.6g} / toughness factor {factor:.4g})"
        )
        return [("s0", text)]

    def summary(self) -> dict:
        """summary.json's entries: the critical stretch (the smallest, for s0 per entry)."""
        return {"critical_stretch": self.critical_stretch}
