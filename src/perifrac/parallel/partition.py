"""A rank's piece of the body, :class:`LocalModel`: its own particles, then the ghosts within
a horizon of them.

Every rank builds the per-particle part of the case (:func:`~perifrac.build.body.build_body`:
lattice, sets, conditions, probes; O(n) and cheap), splits it by
:func:`~perifrac.parallel.decomposition.rcb`, and builds the bonds of its own particles only
(:func:`~perifrac.bonds.search.find_bonds_of`), in global neighbour order. An owned
particle's force is then the same floating-point sum, term for term, as in a serial run,
and its update the same bits.

Local numbering: owned particles 0 .. n_owned - 1 by global index, then the ghosts by owner
rank and global index. Ghost rows have no bonds and are inert: no loads, no constraints, no
sets, so sums over all rows held here count each particle of the body once, on its owner.

A :class:`LocalModel` is a :class:`~perifrac.model.Model` of these rows whose parallel hooks
(``comm``, ``n_owned``, ``global_ids``, ``exchange``, ``gather_owned`` ...) answer for the
rank; the serial model knows nothing of partitions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.bonds.search import BondFamily, find_bonds_of
from perifrac.build.assembly import assemble, build_model, model_keywords
from perifrac.build.body import build_body
from perifrac.conditions import Conditions
from perifrac.errors import CaseError
from perifrac.geometry.lattice import Lattice
from perifrac.model import Model
from perifrac.parallel.decomposition import bond_counts, rcb
from perifrac.parallel.halo import Halo
from perifrac.schema import Case


@dataclass
class Partition:
    """What a rank knows of the whole body beyond its own rows.

    Attributes
    ----------
    comm
        :class:`~perifrac.parallel.comm.MpiComm`.
    n_owned
        Particles this rank owns (local rows 0 .. n_owned - 1).
    global_ids
        Global index of each local row, owned then ghosts, shape (n_local,), int64.
    owner
        Rank of every particle of the body, shape (n_global,), int32.
    halo
        The ghost exchange plan.
    probe_counts
        Per probe, the particles it averages over in the whole body.
    entries_global
        Bond entries in the whole body.
    """

    comm: object
    n_owned: int
    global_ids: np.ndarray
    owner: np.ndarray
    halo: Halo
    probe_counts: dict[str, int]
    entries_global: int

    @property
    def n_global(self) -> int:
        return int(self.owner.size)

    def gather_owned(self, values: np.ndarray) -> np.ndarray | None:
        """Rows of the owned particles from every rank, in global order, on rank 0 (None
        elsewhere); ``values`` has shape (n_local, ...). For end-of-run plots only."""
        parts = self.comm.gather((self.global_ids[: self.n_owned], values[: self.n_owned]))
        if parts is None:
            return None
        out = np.empty((self.n_global, *values.shape[1:]), dtype=values.dtype)
        for ids, vals in parts:
            out[ids] = vals
        return out

    def whole(self, values: np.ndarray) -> np.ndarray:
        """:meth:`gather_owned` on every rank (collective)."""
        parts = self.comm.raw.allgather((self.global_ids[: self.n_owned], values[: self.n_owned]))
        out = np.empty((self.n_global, *values.shape[1:]), dtype=values.dtype)
        for ids, vals in parts:
            out[ids] = vals
        return out


@dataclass(kw_only=True)
class LocalModel(Model):
    """A rank's model: its owned particles (rows 0 .. n_owned - 1), then its ghosts, which
    have no bonds; ``partition`` says what it knows of the rest of the body.

    Attributes
    ----------
    partition
        The rank's :class:`Partition`.
    """

    distributed: ClassVar[bool] = True

    partition: Partition

    @property
    def comm(self):
        return self.partition.comm

    @property
    def n_owned(self) -> int:
        return self.partition.n_owned

    @property
    def global_ids(self) -> np.ndarray:
        return self.partition.global_ids

    @property
    def n_global(self) -> int:
        return self.partition.n_global

    @property
    def entries_global(self) -> int:
        return self.partition.entries_global

    def exchange(self, values: np.ndarray) -> None:
        """Refresh the ghost rows of ``values`` (n, d) from their owners (collective)."""
        self.partition.halo.exchange(values)

    def gather_owned(self, values: np.ndarray) -> np.ndarray | None:
        return self.partition.gather_owned(values)

    def whole(self, values: np.ndarray) -> np.ndarray:
        return self.partition.whole(values)


def build_local_model(case: Case, comm) -> LocalModel:
    """This rank's :class:`LocalModel` of ``case`` on the ranks of ``comm``."""
    body = build_body(case)
    lat = body.lattice
    n = lat.n
    size, rank = comm.size, comm.rank
    grown, growth = _grown_pairs(case, body)
    if n < size:
        raise CaseError("mpiexec -n", size, f"needs at most {n} ranks, one per particle")
    if case.parallel.balance == "bonds":  # each rank counts a block of particles, all share
        lo, hi = rank * n // size, (rank + 1) * n // size
        counts = bond_counts(lat.points, body.horizon, lo, hi).tolist()
        weights = np.asarray(comm.concat(counts))
    else:
        weights = np.zeros(n)
    owner = rcb(lat.points, weights, size)
    if np.bincount(owner, minlength=size).min() == 0:
        raise CaseError("mpiexec -n", size, "leaves a rank without particles: use fewer ranks")

    own = np.flatnonzero(owner == rank)
    bonds = find_bonds_of(lat.points, own, body.horizon, body.cracks)
    gids_rows = np.repeat(own, np.diff(bonds.indptr))
    cols = bonds.indices.astype(np.int64)
    ghosts = np.unique(cols[owner[cols] != rank])
    ghosts = ghosts[np.lexsort((ghosts, owner[ghosts]))]
    gids = np.concatenate([own, ghosts])
    local = np.full(n, -1, dtype=np.int64)
    local[gids] = np.arange(gids.size)

    # the halo: ghosts received by owner rank; owned rows sent to every rank they touch
    neighbours = sorted(set(owner[ghosts].tolist()))
    recv, send = [], []
    first = own.size
    for q in neighbours:
        count = int(np.count_nonzero(owner[ghosts] == q))
        recv.append((first, first + count))
        first += count
        touches = owner[cols] == q
        send.append(local[np.unique(gids_rows[touches])])
    halo = Halo(comm, neighbours, send, recv, lat.dim)

    n_local = gids.size
    indptr = np.concatenate([bonds.indptr, np.full(ghosts.size, bonds.indptr[-1])])
    family = BondFamily(indptr=indptr, indices=local[cols].astype(np.int32), lengths=bonds.lengths)
    points = np.ascontiguousarray(lat.points[gids])
    # from the global points and sets: the same bits on every rank, and as build_model's
    local_bonds, material = assemble(
        case, body, family, gids_rows, cols, points, halo.exchange, comm
    )
    if grown is not None:  # the grown tips' bonds, broken as in the serial model
        local_bonds.state0[np.isin(gids_rows * n + cols, grown)] = BROKEN

    is_owned = np.zeros(n_local, dtype=bool)
    is_owned[: own.size] = True
    lattice = Lattice(
        points=points,
        dx=lat.dx,
        lower=lat.lower,
        upper=lat.upper,
        fictitious={k: v[gids] & is_owned for k, v in lat.fictitious.items()},
        volumes=None if lat.volumes is None else np.ascontiguousarray(lat.volumes[gids]),
    )
    sets = {k: v[gids] & is_owned for k, v in body.sets.items()}
    conditions = _local_conditions(body.conditions, gids, is_owned)
    probes = {k: local[v[owner[v] == rank]] for k, v in body.probes.items()}
    part = Partition(
        comm=comm,
        n_owned=int(own.size),
        global_ids=gids,
        owner=owner,
        halo=halo,
        probe_counts={k: int(v.size) for k, v in body.probes.items()},
        entries_global=int(comm.sum(int(bonds.n_entries))),
    )
    assert n_local == lattice.n
    model = LocalModel(
        **model_keywords(case, body, local_bonds, material),
        lattice=lattice,
        conditions=conditions,
        sets=sets,
        probes=probes,
        partition=part,
        blocks=None if body.blocks is None else body.blocks.map.take(gids),
    )
    model.growth = growth
    return model


def _grown_pairs(case: Case, body) -> tuple[np.ndarray | None, tuple]:
    """The bond entries a case's grown tips break, as global row * n + column keys, and what
    the growth did; (None, ()) without grown tips. The growth is a linear stage on the whole
    body (:mod:`perifrac.build.growth`), so every rank runs it on the serial model: the same
    bits on each, at the cost of one serial build per rank."""
    if not body.tips:
        return None, ()
    whole = build_model(case)
    broken = whole.bonds.state0 == BROKEN  # broken at the start: by the growth alone
    rows = whole.bonds.rows()[broken].astype(np.int64)
    return np.sort(rows * whole.n + whole.bonds.arrays.indices[broken]), whole.growth


def _local_conditions(c: Conditions, gids: np.ndarray, is_owned: np.ndarray) -> Conditions:
    """The conditions of the local rows, inert (zero) on the ghosts."""
    keep = is_owned[:, None]

    def take(a):
        return np.ascontiguousarray(np.where(keep, a[gids], 0).astype(a.dtype))

    return Conditions(
        take(c.fixed),
        take(c.u_fix_load),
        take(c.u_fix_const),
        take(c.b_load),
        take(c.b_const),
        take(c.velocity),
        {k: take(v) for k, v in c.supports.items()},
        c.reference,
        take(c.u_fix_rate),
        c.period,
    )
