"""Material blocks: parts of one bond-based body with their own constants (case key
``blocks``, docs/case-files.md#blocks).

Each particle belongs to at most one block; block 0 is the body's own ``material`` (the
particles in no block), block k + 1 is ``blocks[k]``. A bond inside a block takes that
block's micro-modulus and critical stretch; a bond between two blocks takes the interface
rule's (:func:`interface_constants`):

- ``weaker``: both constants of the end whose bond breaks at the smaller force, c V s0;
- ``mean``: the two halves of the bond as springs in series, c V = 2 c_a c_b / (c_a + c_b)
  (the harmonic mean of the micro-moduli), and the arithmetic mean of the two s0;
- ``given``: the series micro-modulus of ``mean`` and the interface's own s0.

The micro-modulus lives per bond entry already (``BondArrays.cv``); the critical stretch
is the damage model's (:class:`~perifrac.damage.critical_stretch.CriticalStretch`): where the
blocks' s0 differ, it holds one per bond entry, and the bond-based force loop reads it there.
Cases whose bonds share one s0 (no blocks, or blocks that differ in stiffness or
breakability only) keep one s0.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from perifrac.material.bond_based import BondBased
from perifrac.serial import SERIAL

#: the rules of ``interface.rule``
INTERFACE_RULES = ("weaker", "mean", "given")


@dataclass(frozen=True)
class BlockMap:
    """Which block each particle belongs to, for the outputs.

    Attributes
    ----------
    names
        The blocks' names, block 0 first (``(none)``: the particles in no block).
    ids
        Block of each particle, shape (n,), int32.
    youngs_modulus
        E of each block, shape (len(names),), Pa (the stress fields of the frames).
    critical_stretch
        s0 of the bonds inside each block, shape (len(names),).
    """

    names: tuple[str, ...]
    ids: np.ndarray
    youngs_modulus: np.ndarray
    critical_stretch: np.ndarray

    def take(self, rows: np.ndarray) -> BlockMap:
        """The map of the particles ``rows`` (a rank's owned particles and ghosts)."""
        return dataclasses.replace(self, ids=self.ids[rows])


def interface_constants(
    rule: str,
    cv: tuple[np.ndarray, np.ndarray],
    s0: tuple[np.ndarray, np.ndarray],
    given_s0: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(cv, s0) of bonds between two blocks a and b, elementwise: cv shape (m,), s0 the
    damage model's stretches, shape (p, m) (p = 1: the brittle s0; p = 2: a softening law's
    s_y and s_c, :meth:`~perifrac.damage.softening.Softening.entry_stretches`).

    Parameters
    ----------
    rule
        ``weaker``, ``mean`` or ``given`` (module docstring).
    cv
        (cv_a, cv_b): c V of each bond as block a's and as block b's constants would give it.
    s0
        (s0_a, s0_b): the blocks' stretches of each bond, each (p, m) or (m,) (inf: never
        breaks); ``weaker`` compares the bond force at the first (the brittle s0, a
        softening law's s_y: its peak) and takes every stretch of the weaker end.
    given_s0
        The interface's own stretches of each bond, for ``given``.
    """
    (ca, cb), (sa, sb) = cv, s0
    if rule == "weaker":
        first_a = sa if sa.ndim == 1 else sa[0]
        first_b = sb if sb.ndim == 1 else sb[0]
        with np.errstate(invalid="ignore"):
            a_weaker = ca * first_a <= cb * first_b  # the bond force at s0; inf only if s0 is
        return np.where(a_weaker, ca, cb), np.where(a_weaker, sa, sb)
    # two half-bonds in series; 0 where both are 0 (a kernel that vanishes at the horizon)
    total = ca + cb
    series = np.divide(2.0 * ca * cb, total, out=np.zeros_like(total), where=total > 0.0)
    if rule == "mean":
        return series, 0.5 * (sa + sb)
    return series, given_s0


@dataclass(frozen=True)
class Blocks:
    """The blocks of a body, built before its bonds: what :meth:`bond_constants` and
    :meth:`unbreakable` need to fill each bond entry.

    Attributes
    ----------
    map
        Block of each particle, with the names (:class:`BlockMap`).
    materials
        The bond-based material of each block, block 0 (the body's ``material``) first.
    breakable
        Whether bonds touching each block may break, shape (len(materials),), bool.
    rule
        The interface rule (:data:`INTERFACE_RULES`).
    given_s0
        The stretches of the bonds between blocks a and b under the rule ``given``, shape
        (nk, nk, p) (None for the other rules).
    """

    map: BlockMap
    materials: tuple[BondBased, ...]
    breakable: np.ndarray
    rule: str
    given_s0: np.ndarray | None = None

    def bond_constants(
        self,
        rows: np.ndarray,
        cols: np.ndarray,
        lengths: np.ndarray,
        vectors: np.ndarray,
        volumes: np.ndarray | None = None,
        radii: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(cv, s0) of the bond entries rows[k] -> cols[k] (indices of the particles in
        :attr:`map`, shape (nb,)) of reference lengths ``lengths`` (nb,), m, vectors
        ``vectors`` (nb, d) and, off a lattice, the neighbours' ``volumes`` and ``radii``
        (nb,) (:meth:`perifrac.material.bond_based.BondBased.bond_constants`).

        Elementwise in the bond and symmetric in its ends, so both entries of a bond get the
        same bits whichever rank builds them.
        """
        ids = self.map.ids
        a, b = ids[rows], ids[cols]

        def of(mat: BondBased, where: np.ndarray) -> np.ndarray:
            off = {
                k: v[where] for k, v in (("volumes", volumes), ("radii", radii)) if v is not None
            }
            return mat.bond_constants(lengths[where], vectors[where], **off)[0]

        cv = np.empty(lengths.size)
        p = len(self.materials[0].damage.entry_stretches)
        s0 = np.empty((p, lengths.size))
        for k, mat in enumerate(self.materials):
            inside = (a == k) & (b == k)
            cv[inside] = of(mat, inside)
            s0[:, inside] = np.asarray(mat.damage.entry_stretches)[:, None]
        for ka in range(len(self.materials)):
            for kb in range(ka + 1, len(self.materials)):
                pair = ((a == ka) & (b == kb)) | ((a == kb) & (b == ka))
                if not pair.any():
                    continue
                ma, mb = self.materials[ka], self.materials[kb]
                m = int(pair.sum())

                def full(values, m=m):
                    return np.repeat(np.asarray(values, dtype=float)[:, None], m, axis=1)

                given = None if self.given_s0 is None else full(self.given_s0[ka, kb])
                cv[pair], s0[:, pair] = interface_constants(
                    self.rule,
                    (of(ma, pair), of(mb, pair)),
                    (full(ma.damage.entry_stretches), full(mb.damage.entry_stretches)),
                    given,
                )
        return cv, s0

    def unbreakable(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Whether each entry rows[k] -> cols[k] touches a block with ``breakable: false``,
        shape (nb,), bool."""
        ids = self.map.ids
        return ~self.breakable[ids[rows]] | ~self.breakable[ids[cols]]

    def material(self, s0: np.ndarray, unbreakable: np.ndarray, comm=SERIAL) -> BondBased:
        """The body's material for bond entries of stretches ``s0`` ((p, nb), as
        :meth:`bond_constants` gives them): block 0's with its damage model over them
        (:meth:`~perifrac.damage.critical_stretch.CriticalStretch.over_entries`: one value
        where the breakable entries share one, else one per entry; the values those of every
        rank of ``comm``)."""
        base = self.materials[0]
        damage = base.damage.over_entries(s0, unbreakable, comm)
        return dataclasses.replace(base, damage=damage)


def block_counts(blocks: BlockMap, rows: np.ndarray, cols: np.ndarray, owned: int) -> np.ndarray:
    """Per block: its particles, the bond entries inside it and the entries between it and
    another block, shape (nk, 3), int64; over the particles 0 .. owned - 1 and the entries
    rows[k] -> cols[k] (a rank's own ones: sum over ranks, halve the entries for bonds)."""
    nk = len(blocks.names)
    a, b = blocks.ids[rows], blocks.ids[cols]
    out = np.zeros((nk, 3), dtype=np.int64)
    out[:, 0] = np.bincount(blocks.ids[:owned], minlength=nk)
    out[:, 1] = np.bincount(a[a == b], minlength=nk)
    between = a != b
    out[:, 2] = np.bincount(a[between], minlength=nk) + np.bincount(b[between], minlength=nk)
    return out
