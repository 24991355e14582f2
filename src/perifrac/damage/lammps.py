"""LAMMPS ``peri/pmb``'s breaking rule (``material.breaking: lammps``, docs/theory.md
section 6), a damage model with a per-particle history and a pass of its own after each
central-difference step.

LAMMPS (``src/PERI/pair_peri_pmb.cpp``) adds every intact bond's force at step n, then breaks
the bond i -> j when its stretch s = (|y| - |xi|) / |xi| exceeds min(s0_i, s0_j), the limits
of step n - 1, so the bond acts one last time in the step it breaks; then each particle's
limit becomes s0_i = max over its bonds intact at the step's start of (s00 - alpha s). A
particle starts at s0 = DBL_MAX (``atom_vec_peri.cpp``): nothing breaks in the first step.

So the force loop breaks nothing under this rule (its kernel parameters are those of
:class:`~perifrac.damage.critical_stretch.CriticalStretch` with s0 = inf: the loop's own test
never fires, and the loop is the brittle one bit for bit), and :meth:`LammpsRule.after_step`
does the rest on the displacement the step's force was evaluated at. The limits s0_i are the
rule's history (``s0_particle``), kept by the solver's state and its checkpoints.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.bonds.search import BondFamily
from perifrac.damage.critical_stretch import CriticalStretchParams
from perifrac.damage.interface import HistoryField

#: LAMMPS's s0 of a particle before its first step (atom_vec_peri.cpp: s0 = DBL_MAX)
UNSET = float(np.finfo(np.float64).max)
#: alpha of the LAMMPS examples/peri decks (pair_coeff ... 0.25), the default
ALPHA = 0.25
#: the rule's history: each particle's limit s0_i (its checkpoint key since the rule landed)
LIMITS = "s0_particle"


@nb.njit(parallel=True, cache=True)
def lammps_breaking(x, u, indptr, indices, lengths, state, s0, s0_new, s00, alpha, broke):
    """Break the bonds past min(s0_i, s0_j) at displacement ``u`` and update the limits.

    Parameters
    ----------
    x, u
        Reference positions and the displacement the step's force was evaluated at (u^n),
        shape (n, d), m; ghosts' rows current.
    indptr, indices, lengths
        The bonds (CSR) and their reference lengths |xi| (m); rows without bonds are ghosts.
    state
        Bond states, shape (nb,), updated in place (only intact ones break; unbreakable ones
        never do).
    s0, s0_new
        The particles' limits of the last step (ghosts' current) and the new ones, shape (n,).
    s00, alpha
        The rule's constants (LAMMPS ``pair_coeff``'s s00 and alpha).
    broke
        Bond entries each particle broke, shape (n,), int64.

    Returns
    -------
    int
        Bond entries broken.
    """
    n, d = x.shape
    huge = 1.7976931348623157e308  # DBL_MAX: LAMMPS's s0 of a particle without a bond
    for i in nb.prange(n):
        best = -math.inf
        count = 0
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            j = indices[k]
            r2 = 0.0
            for a in range(d):
                e = x[j, a] + u[j, a] - x[i, a] - u[i, a]
                r2 += e * e
            stretch = (math.sqrt(r2) - lengths[k]) / lengths[k]
            if state[k] == INTACT and stretch > min(s0[i], s0[j]):
                state[k] = BROKEN
                count += 1
            best = max(best, s00 - alpha * stretch)
        s0_new[i] = best if best > -math.inf else huge
        broke[i] = count
    total = 0
    for i in range(n):
        s0[i] = s0_new[i]
        total += broke[i]
    return total


@dataclass(frozen=True)
class LammpsRule:
    """s0_i = s00 - alpha s_min per particle, a bond breaking past min(s0_i, s0_j)
    (:class:`~perifrac.damage.interface.DamageModel`).

    Attributes
    ----------
    s00
        The material's critical stretch.
    alpha
        The PMB's alpha (LAMMPS ``pair_coeff``).
    """

    s00: float
    alpha: float = ALPHA
    name: str = field(default="lammps", init=False)
    fields: tuple = field(
        default=(HistoryField(LIMITS, "particle", np.float64, UNSET),), init=False
    )

    @property
    def critical_stretch(self) -> float:
        """s00: no bond breaks below it before its particles' limits fall."""
        return self.s00

    def info_lines(self, factor: float | None, plain: str) -> list[tuple[str, str]]:
        """``perifrac info``'s line: s00 and alpha."""
        return [("s0", f"{self.s00:.6g} (s00 of LAMMPS's rule, alpha = {self.alpha:g})")]

    def summary(self) -> dict:
        """summary.json's entries: s00 as the critical stretch, the rule and its alpha."""
        return {"critical_stretch": self.s00, "breaking": "lammps", "alpha": self.alpha}

    def kernel_params(self, history: Mapping[str, np.ndarray]) -> CriticalStretchParams:
        """The brittle loop's parameters with s0 = inf: the loop breaks nothing, this rule's
        pass does (module docstring)."""
        return CriticalStretchParams(math.inf)

    def after_step(
        self,
        x: np.ndarray,
        bonds: BondFamily,
        u: np.ndarray,
        bond_state: np.ndarray,
        history: dict[str, np.ndarray],
    ) -> int:
        """Judge every intact bond at ``u`` (n, d), the step's u^n with its ghosts current, on
        the reference positions ``x`` (n, d) and the bonds (CSR), against the limits of the
        last step (their ghost rows current: a rank refreshes every per-particle history
        before each force pass, :func:`perifrac.solvers.forcing.rank_params`), and update
        the limits in ``history`` in place. Returns this rank's broken entries."""
        s0 = history[LIMITS]
        n = x.shape[0]
        total = lammps_breaking(
            x,
            u,
            bonds.indptr,
            bonds.indices,
            bonds.lengths,
            bond_state,
            s0,
            np.empty(n),
            self.s00,
            self.alpha,
            np.zeros(n, dtype=np.int64),
        )
        return int(total)
