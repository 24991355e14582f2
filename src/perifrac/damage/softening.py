"""Softening bonds: a bond carries c s up to an elastic-limit stretch s_y, then a decreasing
force down to zero at the critical stretch s_c, and remembers the largest stretch it reached.

The force of a bond of micro-modulus c at stretch s, whose largest stretch so far is m, is

    f = c s g(m)     (s > 0),        f = c s     (s <= 0, compression: the full elastic force),

with the secant factor g(m) = min(1, phi(m) s_y / m) of the law's envelope phi (the force on
first loading over c s_y). A bond loads and unloads along its secant to the origin; its
damage D = 1 - g(m) follows m, which never decreases, so a bond never heals. It breaks (the
state ``BROKEN``, as under the brittle rule) once s >= s_c. The envelopes, with
x = (m - s_y) / (s_c - s_y):

- ``bilinear``: phi = 1 - x, linear softening (PeriPy's bilinear law; Zaccariotto et al.
  2018's concrete bond); its bond dissipates (1/2) c s_y s_c |xi|, the brittle
  (1/2) c s0^2 |xi| where s_y s_c = s0^2;
- ``trilinear``: two linear branches through a knee at (s_k, beta): the first from 1 at s_y to
  beta at s_k, the second from beta to 0 at s_c (PeriPy's trilinear law; Petersson's 1981
  bilinear softening of concrete puts the knee at beta = 1/3 and (s_k - s_y) / (s_c - s_y) =
  2/9, w_1 = 0.8 G_F / f_t of w_c = 3.6 G_F / f_t);
- ``exponential``: phi = exp(-k x) - x exp(-k), which decays from 1 to 0 at s_c (Hordijk's
  1991 concrete curve without its cubic term; k = 6.93 is Hordijk's c_2).

Each law's energy per bond is (1/2) c |xi| s_y (s_y + 2 a (s_c - s_y)), where a is the area
under the softening branch per unit x (1/2 bilinear, (gamma + beta) / 2 trilinear, (1 - e^-k)
/ k - e^-k / 2 exponential): :meth:`Softening.energy_stretch` inverts it for s_c.

With s_y = s_c the bilinear law is the brittle rule of paper Eq. (6), bit for bit: every bond
not broken has m < s_c = s_y and g = 1 exactly.

The history is one float per bond entry, ``max_stretch`` (m), written in the force loop where
bonds may fail (:func:`~perifrac.damage.interface.bond_fails` with allow_break 1) and only for
entries ``INTACT`` (an ``UNBREAKABLE`` entry of a no-fail zone never softens); an evaluation at
a given state (allow_break 0) reads m and leaves it, so its force is the secant one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.damage.interface import HistoryField, bond_fails, damaged_coef, entry_value
from perifrac.serial import SERIAL

#: the softening laws of ``material.damage.law`` (``brittle`` is the critical stretch)
LAWS = ("bilinear", "trilinear", "exponential")
#: trilinear's knee where a case gives none: (beta, gamma) = (1/3, 2/9), Petersson's (1981,
#: "Crack growth and development of fracture zones in plain concrete", Lund, report TVBM-1006)
#: bilinear softening of concrete: f_t / 3 at w_1 = 0.8 G_F / f_t, zero at w_c = 3.6 G_F / f_t
PETERSSON_KNEE = (1.0 / 3.0, 2.0 / 9.0)
#: exponential's decay k where a case gives none: Hordijk's (1991, "Local approach to fatigue
#: of concrete", PhD thesis, TU Delft) c_2 = 6.93
HORDIJK_DECAY = 6.93
#: the history field of every softening law
MAX_STRETCH = "max_stretch"


class BilinearParams(NamedTuple):
    """Bilinear softening in the force loop: s_y, s_c and 1 / (s_c - s_y) (inf at s_y = s_c),
    each a float or one per bond entry; the history m per entry is the loop's ``memory``."""

    sy: float | np.ndarray
    sc: float | np.ndarray
    inv: float | np.ndarray


class TrilinearParams(NamedTuple):
    """Trilinear softening: s_y, s_c, beta, the slopes (1 - beta) / (s_k - s_y) and
    beta / (s_c - s_k)."""

    sy: float | np.ndarray
    sc: float | np.ndarray
    beta: float
    a1: float | np.ndarray
    a2: float | np.ndarray


class ExponentialParams(NamedTuple):
    """Exponential softening: s_y, s_c, 1 / (s_c - s_y), k and exp(-k)."""

    sy: float | np.ndarray
    sc: float | np.ndarray
    inv: float | np.ndarray
    decay: float
    tail: float


PARAMS = (BilinearParams, TrilinearParams, ExponentialParams)


def _is(damage, classes) -> bool:
    return isinstance(damage, types.BaseNamedTuple) and damage.instance_class in classes


@overload(bond_fails, inline="always")
def _overload_bond_fails(damage, memory, st, k, dl2, den, allow_break):
    """m = max(m, s) where an intact entry may fail, then s >= s_c: the entry breaks. The
    store is unconditional (the old m where nothing grows), so the loop stays branch-free."""
    if not _is(damage, PARAMS):
        return None

    def impl(damage, memory, st, k, dl2, den, allow_break):
        grow = (allow_break != 0) & (st == INTACT)
        memory[k] = max(memory[k], np.float64(grow) * (dl2 / den))
        return grow & (dl2 >= entry_value(damage.sc, k) * den)

    return impl


@overload(damaged_coef, inline="always")
def _overload_bilinear_coef(damage, memory, k, dl2, den, coef):
    """coef g(m) in tension, coef in compression; bilinear phi = (s_c - m) / (s_c - s_y)."""
    if not _is(damage, (BilinearParams,)):
        return None

    def impl(damage, memory, k, dl2, den, coef):
        m = memory[k]
        sy = entry_value(damage.sy, k)
        phi = (entry_value(damage.sc, k) - m) * entry_value(damage.inv, k)
        g = max(0.0, min(1.0, sy * phi / m))
        return coef * max(g, np.float64(dl2 <= 0.0))

    return impl


@overload(damaged_coef, inline="always")
def _overload_trilinear_coef(damage, memory, k, dl2, den, coef):
    """The trilinear envelope is the larger of its two lines (convex: beta + gamma <= 1)."""
    if not _is(damage, (TrilinearParams,)):
        return None

    def impl(damage, memory, k, dl2, den, coef):
        m = memory[k]
        sy = entry_value(damage.sy, k)
        first = 1.0 - entry_value(damage.a1, k) * (m - sy)
        second = (entry_value(damage.sc, k) - m) * entry_value(damage.a2, k)
        g = max(0.0, min(1.0, sy * max(first, second) / m))
        return coef * max(g, np.float64(dl2 <= 0.0))

    return impl


@overload(damaged_coef, inline="always")
def _overload_exponential_coef(damage, memory, k, dl2, den, coef):
    """phi = exp(-k x) - x exp(-k), x = max(m - s_y, 0) / (s_c - s_y)."""
    if not _is(damage, (ExponentialParams,)):
        return None

    def impl(damage, memory, k, dl2, den, coef):
        m = memory[k]
        sy = entry_value(damage.sy, k)
        x = max(m - sy, 0.0) * entry_value(damage.inv, k)
        phi = math.exp(-damage.decay * x) - x * damage.tail
        g = max(0.0, min(1.0, sy * phi / m))
        return coef * max(g, np.float64(dl2 <= 0.0))

    return impl


def _per_entry(value) -> bool:
    return isinstance(value, np.ndarray)


@dataclass(frozen=True, eq=False)
class Softening:
    """A softening bond law (:class:`~perifrac.damage.interface.DamageModel`).

    Parameters
    ----------
    law
        ``bilinear``, ``trilinear`` or ``exponential``.
    elastic_limit, critical
        s_y and s_c, floats or one per bond entry (material blocks), finite everywhere: an
        entry that never breaks is an ``UNBREAKABLE`` bond state, whose m stays 0.
    knee
        Trilinear's (beta, gamma): the knee's force over c s_y and its place
        (s_k - s_y) / (s_c - s_y).
    decay
        Exponential's k.
    sources
        Where s_y and s_c come from, for ``perifrac info`` (``"uniaxial peak at ft"``,
        ``"from G0"`` or ``"given"``).
    """

    law: str
    elastic_limit: float | np.ndarray
    critical: float | np.ndarray
    knee: tuple[float, float] = PETERSSON_KNEE
    decay: float = HORDIJK_DECAY
    sources: tuple[str, str] = ("given", "given")
    fields: tuple = field(
        default=(HistoryField(MAX_STRETCH, "bond", np.float64, 0.0),), init=False
    )
    after_step = None
    #: the per-bond history field the force loop writes (its ``memory``)
    memory = MAX_STRETCH
    #: the static solver (secant or tangent) does not take it yet
    softening = True

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"softening law {self.law!r}: known {LAWS}")
        sy, sc = np.asarray(self.elastic_limit), np.asarray(self.critical)
        if not (np.all(np.isfinite(sy)) and np.all(np.isfinite(sc)) and np.all(sy > 0.0)):
            raise ValueError("the stretches s_y and s_c must be positive and finite")
        strict = self.law != "bilinear"  # bilinear takes s_c = s_y (the brittle rule)
        if np.any((sc <= sy) if strict else (sc < sy)):
            rel = ">" if strict else ">="
            raise ValueError(f"the {self.law} law needs s_c {rel} s_y")

    @property
    def name(self) -> str:
        return f"softening-{self.law}"

    # -- the law ---------------------------------------------------------------------------
    @staticmethod
    def branch_area(law: str, knee=PETERSSON_KNEE, decay=HORDIJK_DECAY) -> float:
        """a: the area under phi over the softening branch per unit x (module docstring)."""
        if law == "bilinear":
            return 0.5
        if law == "trilinear":
            return 0.5 * (knee[0] + knee[1])
        return (1.0 - math.exp(-decay)) / decay - 0.5 * math.exp(-decay)

    @classmethod
    def energy_stretch(cls, law, elastic_limit, s0, knee=PETERSSON_KNEE, decay=HORDIJK_DECAY):
        """s_c such that a bond dissipates what a brittle one of critical stretch ``s0``
        stores: s_y (s_y + 2 a (s_c - s_y)) = s0^2; s_y and s0 floats or arrays."""
        a = cls.branch_area(law, knee, decay)
        sy = np.asarray(elastic_limit, dtype=float)
        out = sy + (np.asarray(s0, dtype=float) ** 2 / sy - sy) / (2.0 * a)
        return float(out) if out.ndim == 0 else out

    def envelope(self, s: np.ndarray, k=None) -> np.ndarray:
        """phi c s_y / c: the force over c on first loading at stretches ``s`` (numpy; the
        kernels' law), of entry ``k``'s constants (the first where they are per entry)."""
        sy, sc = self._constants(k)
        s = np.asarray(s, dtype=float)
        x = (s - sy) / (sc - sy) if sc > sy else np.where(s < sy, -1.0, np.inf)
        if self.law == "bilinear":
            phi = 1.0 - x
        elif self.law == "trilinear":
            beta, gamma = self.knee
            phi = np.maximum(1.0 - (1.0 - beta) * x / gamma, beta * (1.0 - x) / (1.0 - gamma))
        else:
            xc = np.clip(x, 0.0, 1.0)
            phi = np.exp(-self.decay * xc) - xc * math.exp(-self.decay)
        soft = np.where(x >= 1.0, 0.0, sy * phi)
        return np.where(s <= sy, s, soft)

    def secant(self, m: np.ndarray, k=None) -> np.ndarray:
        """g(m): the secant factor of a bond whose largest stretch is m (1 where m <= s_y)."""
        m = np.asarray(m, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(m > 0.0, self.envelope(m, k) / m, 1.0)
        return np.clip(g, 0.0, 1.0)

    def _constants(self, k) -> tuple[float, float]:
        sy, sc = self.elastic_limit, self.critical
        if _per_entry(sy):
            i = 0 if k is None else k
            sy, sc = float(sy[i]), float(sc[i])
        return float(sy), float(sc)

    # -- the damage model ------------------------------------------------------------------
    @property
    def critical_stretch(self) -> float:
        """The smallest s_c (inf where no bond breaks)."""
        return _smallest(self.critical)

    @property
    def onset_stretch(self) -> float:
        """The smallest s_y: up to it every bond is elastic (the quasi-static solvers'
        increment bounds keep a moved layer's nearest bonds below it)."""
        return _smallest(self.elastic_limit)

    @property
    def entry_stretches(self) -> tuple[float, float]:
        """(s_y, s_c): what a bond entry of material blocks takes of it."""
        return (self.onset_stretch, self.critical_stretch)

    def over_entries(
        self, stretches: np.ndarray, unbreakable: np.ndarray, comm=SERIAL
    ) -> Softening:
        """This law over bond entries of s_y ``stretches[0]`` and s_c ``stretches[1]``
        (shape (2, nb)): one pair where the breakable entries share one, else one per entry
        (the unbreakable entries, which never soften, take the first breakable pair). The
        pairs are the whole body's, joined over the ranks of ``comm`` (as
        :meth:`~perifrac.damage.critical_stretch.CriticalStretch.over_entries`)."""
        sy, sc = stretches
        mine = np.unique(stretches[:, ~unbreakable], axis=1).T.tolist()
        pairs = np.unique(np.asarray(comm.concat(mine), dtype=float).reshape(-1, 2), axis=0).T
        same = {"knee": self.knee, "decay": self.decay, "sources": self.sources}
        if pairs.shape[1] <= 1:
            one = pairs[:, 0] if pairs.shape[1] else self.entry_stretches
            return Softening(self.law, float(one[0]), float(one[1]), **same)
        fill = pairs[:, 0]
        sy = np.where(unbreakable, fill[0], sy)
        sc = np.where(unbreakable, fill[1], sc)
        return Softening(self.law, sy, sc, **same)

    def kernel_params(self, history: Mapping[str, np.ndarray]) -> NamedTuple:
        sy, sc = self.elastic_limit, self.critical
        with np.errstate(divide="ignore", invalid="ignore"):
            gap = np.divide(1.0, sc - sy) if _per_entry(sy) else _inverse(sc - sy)
        if self.law == "bilinear":
            return BilinearParams(sy, sc, gap)
        if self.law == "trilinear":
            beta, gamma = self.knee
            return TrilinearParams(sy, sc, beta, (1.0 - beta) / gamma * gap,
                                   beta / (1.0 - gamma) * gap)  # fmt: skip
        return ExponentialParams(sy, sc, gap, self.decay, math.exp(-self.decay))

    def progress(self, history: Mapping[str, np.ndarray], bond_state: np.ndarray) -> np.ndarray:
        """x = (m - s_y) / (s_c - s_y) per bond entry, clipped to [0, 1]: how far each has
        gone along its softening branch (0 elastic, 1 broken), shape (nb,)."""
        m = history[MAX_STRETCH]
        sy = np.broadcast_to(np.asarray(self.elastic_limit, dtype=float), m.shape)
        sc = np.broadcast_to(np.asarray(self.critical, dtype=float), m.shape)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(sc > sy, (m - sy) / (sc - sy), np.where(m > sy, 1.0, 0.0))
        return np.where(bond_state == BROKEN, 1.0, np.clip(x, 0.0, 1.0))

    def bond_damage(self, history: Mapping[str, np.ndarray], bond_state: np.ndarray):
        """D per bond entry: 1 broken, 1 - g(m) softening, 0 elastic, shape (nb,)."""
        m = history[MAX_STRETCH]
        g = self._secant_entries(m)
        return np.where(bond_state == BROKEN, 1.0, 1.0 - g)

    def dissipated_stretch_energy(self, history: Mapping[str, np.ndarray], bond_state):
        """Per bond entry the energy dissipated over c |xi|, shape (nb,): the work along the
        envelope up to m less the elastic energy of the secant, (1/2) g(m) m^2; a broken
        entry has dissipated the whole work to s_c."""
        m = history[MAX_STRETCH]
        sy, sc = self.elastic_limit, self.critical
        sy = np.broadcast_to(sy, m.shape)
        sc = np.broadcast_to(sc, m.shape)
        top = np.where(bond_state == BROKEN, sc, np.minimum(m, sc))
        work = self._work(top, sy, sc)
        stored = np.where(bond_state == BROKEN, 0.0, 0.5 * self._secant_entries(m) * m * m)
        done = (m > sy) | (bond_state == BROKEN)
        return np.where(done, np.maximum(work - stored, 0.0), 0.0)

    def tangent_weights(
        self, stretch: np.ndarray, before: np.ndarray, bond_state: np.ndarray
    ) -> np.ndarray:
        """d(f / c)/ds per bond entry at the stretches ``stretch`` (nb,) from the largest
        stretches ``before`` (the last converged load's): the force over c is
        h(s) = g(max(m, s)) s, so 1 where elastic or compressed, the envelope's slope where the
        bond loads past m and s_y (negative: softening), g(m) where it is back on its secant,
        0 where broken (or past s_c); entries that never soften (not intact: no-fail) 1."""
        sy = np.broadcast_to(np.asarray(self.elastic_limit, dtype=float), stretch.shape)
        sc = np.broadcast_to(np.asarray(self.critical, dtype=float), stretch.shape)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / (sc - sy)
            x = (stretch - sy) * inv
        if self.law == "bilinear":
            slope = -sy * inv
        elif self.law == "trilinear":
            beta, gamma = self.knee
            first = 1.0 - (1.0 - beta) * x / gamma
            second = beta * (1.0 - x) / (1.0 - gamma)
            slope = sy * inv * np.where(first >= second, -(1.0 - beta) / gamma,
                                        -beta / (1.0 - gamma))  # fmt: skip
        else:
            k = self.decay
            slope = sy * inv * (-k * np.exp(-k * np.clip(x, 0.0, 1.0)) - math.exp(-k))
        intact = bond_state == INTACT
        loading = intact & (stretch >= before) & (stretch > sy)
        w = np.where(loading, slope, self._secant_entries(np.maximum(before, stretch)))
        w = np.where(stretch <= 0.0, 1.0, w)
        w = np.where(intact | (bond_state == BROKEN), w, 1.0)
        return np.where((bond_state == BROKEN) | (intact & (x >= 1.0)), 0.0, w)

    def _secant_entries(self, m: np.ndarray) -> np.ndarray:
        if not _per_entry(self.elastic_limit):
            return self.secant(m)
        out = np.ones_like(m)
        for sy, sc in set(zip(self.elastic_limit.tolist(), self.critical.tolist(), strict=True)):
            rows = (self.elastic_limit == sy) & (self.critical == sc)
            out[rows] = Softening(self.law, sy, sc, self.knee, self.decay).secant(m[rows])
        return out

    def _work(self, top: np.ndarray, sy: np.ndarray, sc: np.ndarray) -> np.ndarray:
        """int_0^top phi c s_y ds / c, elementwise (top in [s_y, s_c])."""
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.clip((top - sy) / (sc - sy), 0.0, 1.0)
        if self.law == "bilinear":
            area = x - 0.5 * x * x
        elif self.law == "trilinear":
            beta, gamma = self.knee
            a1 = (1.0 - beta) / gamma
            x1 = np.minimum(x, gamma)
            first = x1 - 0.5 * a1 * x1 * x1
            x2 = np.maximum(x - gamma, 0.0)
            b = beta / (1.0 - gamma)
            second = beta * x2 - 0.5 * b * x2 * x2
            area = first + second
        else:
            k, tail = self.decay, math.exp(-self.decay)
            area = (1.0 - np.exp(-k * x)) / k - 0.5 * tail * x * x
        return 0.5 * sy * sy + sy * (sc - sy) * area

    def summary(self) -> dict:
        """summary.json's entries: the law, s_y and s_c (the smallest, per entry)."""
        return {
            "critical_stretch": self.critical_stretch,
            "damage_law": self.law,
            "elastic_limit_stretch": self.onset_stretch,
        }

    def info_lines(self, factor: float | None, plain: str) -> list[tuple[str, str]]:
        """``perifrac info``'s lines: the law, and s_y and s_c with where each comes from."""
        lines = [("damage", self._law_text())]
        lines.append(("s_y", f"{self.onset_stretch:.6g} ({self.sources[0]})"))
        lines.append(("s_c", f"{self.critical_stretch:.6g} ({self.sources[1]})"))
        return lines

    def _law_text(self) -> str:
        if self.law == "trilinear":
            return f"trilinear softening, knee at {self.knee[0]:.4g} of the peak force"
        if self.law == "exponential":
            return f"exponential softening, k = {self.decay:.4g}"
        return "bilinear softening"


def _inverse(gap: float) -> float:
    return math.inf if gap == 0.0 else 1.0 / gap


def _smallest(value) -> float:
    if _per_entry(value):
        return float(value.min()) if value.size else math.inf
    return float(value)


def sliced(damage, entries: np.ndarray):
    """The law of bond ``entries`` alone: ``damage`` itself where its stretches are one
    pair, else a copy with its per-entry s_y and s_c sliced."""
    sy, sc = np.asarray(damage.elastic_limit), np.asarray(damage.critical)
    if sy.ndim == 0 and sc.ndim == 0:
        return damage
    size = max(sy.size, sc.size)
    sy, sc = np.broadcast_to(sy, (size,))[entries], np.broadcast_to(sc, (size,))[entries]
    return replace(damage, elastic_limit=sy, critical=sc)
