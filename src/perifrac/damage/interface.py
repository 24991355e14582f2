"""What a damage model supplies, and the two Numba-level calls of a material's force loop.

A material's force loop (:func:`perifrac.material.interface.particle_force`) asks its damage
model about every bond entry k it visits, with the entry's current state ``st`` (a code of
:mod:`perifrac.bonds.arrays`), dl2 = |y|^2 - |xi|^2 and den = |xi| (|y| + |xi|), so that the
stretch is s = dl2 / den (paper Eq. 4) without cancellation:

- :func:`bond_fails` says whether the entry fails now (the loop then stores it ``BROKEN``
  and counts it), and may grow the model's history;
- :func:`damaged_coef` gives the force coefficient of an entry that is not broken from its
  undamaged one: the coefficient itself under the brittle rule, a fraction of it under a
  softening law. A broken entry carries nothing whatever the model: the loop selects 0 for
  it, as it always has.

Both are stubs that each damage model overloads (``numba.extending.overload``) for the type
of its kernel parameters (:meth:`DamageModel.kernel_params`), as the materials overload
:func:`~perifrac.material.interface.particle_force`. Both return a scalar and take the
permission to break as an int, not a bool: a tuple-valued helper or a bool argument would
make Numba's alias analysis drop the parallel loop's no-alias attributes, and LLVM would no
longer vectorise it (:func:`perifrac.material.bond_based.bond_force`). Neither holds a
conditional expression of its own: one in an overload's body trips Numba's pedantic IR check
once inlined into a parallel loop (NumbaIRAssumptionWarning, numba 0.68), so the selects stay
in the material's loop.

The damage parameters reach the kernels as an argument of their own, beside the
material's (``law = (params, damage, memory)`` in the backend's kernels, flat arguments in
the parallel loops), never as a field of the material's params: Numba's parfor lowering
passes a parallel loop's inputs to its gufunc one by one and refuses a tuple that holds a
tuple ("scalar type ... given for non scalar argument", numba 0.68), so the kernels' bundles
stay flat. The parameters are read-only there: the one per-bond history array a loop writes
is its ``memory`` (:func:`loop_memory`), an array argument of its own, since the stores into
an array reached through a tuple argument are lost in a parallel loop.

The history of a damage model lives in the solver's state (``State.history``, a dict of
arrays by field name), never in the model: the state's kept fields are what a checkpoint
writes and what the critical-load search copies and restores, so a history that lived
elsewhere would escape both. The kernel parameters are built from the state's arrays at every
kernel call (:meth:`DamageModel.kernel_params`), so the loop reads and writes the state's own
arrays.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np
from numba import types
from numba.extending import overload

#: what a :class:`HistoryField` is kept per: a bond entry or a particle
PER = ("bond", "particle")


class _NoHistory(Mapping):
    """The history of no state: what a material's ``params`` (outside a solver) builds the
    kernel parameters over; a damage model that keeps a history finds none in it, and says
    so."""

    def __getitem__(self, key: str) -> np.ndarray:
        raise KeyError(
            f"damage history {key!r}: this damage model keeps a history, so its kernel "
            "parameters come from a solver's state (material.law(state.history)), not from "
            "material.params"
        )

    def __iter__(self):
        return iter(())

    def __len__(self) -> int:
        return 0


#: no state's history (:class:`_NoHistory`)
EMPTY_HISTORY: Mapping[str, np.ndarray] = _NoHistory()

#: the force loop's memory of a damage model that writes no per-bond history there
NO_MEMORY = np.zeros(0)


def loop_memory(damage: DamageModel, history: Mapping[str, np.ndarray]) -> np.ndarray:
    """The per-bond history array that the force loop of ``damage`` writes, shape (nb,)
    (its ``memory`` field of ``history``), or :data:`NO_MEMORY` where it writes none.

    The loop's kernels take it as an argument of its own, beside the bond states, never as
    a field of the damage parameters: a parallel loop (numba 0.68 parfor) loses the stores
    into an array it reaches through a tuple argument, while the stores into an array
    argument land, as the bond states' do (tests/unit/damage/test_softening.py runs the seam
    in a parallel loop).
    """
    name = getattr(damage, "memory", None)
    return NO_MEMORY if name is None else history[name]


def bond_fails(damage, memory, st, k, dl2, den, allow_break):
    """Whether bond entry k fails now (a bool); a stub for Numba that each damage model
    overloads for the type of ``damage``, its kernel parameters.

    Parameters
    ----------
    damage
        The damage model's kernel parameters (:meth:`DamageModel.kernel_params`), with the
        state's history arrays where the model keeps any.
    st
        The entry's state before this call: only an ``INTACT`` entry may fail (an
        ``UNBREAKABLE`` one never does, a ``BROKEN`` one has).
    k
        The bond entry.
    dl2, den
        |y|^2 - |xi|^2 and |xi| (|y| + |xi|), m^2: s = dl2 / den.
    allow_break
        1 where bonds may fail (and a history may grow), 0 where not (an evaluation of L u
        at a given state): an int, see the module docstring.
    """
    raise NotImplementedError("bond_fails runs in Numba kernels only, via an overload")


def damaged_coef(damage, memory, k, dl2, den, coef):
    """The force coefficient of entry k, not broken, from its undamaged ``coef``; a stub for
    Numba like :func:`bond_fails`."""
    raise NotImplementedError("damaged_coef runs in Numba kernels only, via an overload")


def entry_value(value, k):
    """A constant of bond entry k: ``value[k]`` of a per-entry array, or a scalar itself.

    A stub for Numba (overloaded below), so that one loop serves a constant per model and one
    per entry (material blocks' critical stretch).
    """
    raise NotImplementedError("entry_value is called only from Numba-compiled code")


@overload(entry_value, inline="always")
def _overload_entry_value(value, k):
    if isinstance(value, types.Array):
        return lambda value, k: value[k]
    return lambda value, k: value


class HistoryField(NamedTuple):
    """One array of a damage model's history.

    Attributes
    ----------
    name
        Its key in ``State.history`` and in a checkpoint.
    per
        ``bond``: one value per bond entry, shape (nb,); ``particle``: one per particle,
        shape (n,), whose ghost rows a rank of a parallel run exchanges.
    dtype
        Its numpy dtype: ``np.float64`` (a checkpoint validates float arrays by shape and
        finiteness, and its uint8 arrays as bond states).
    initial
        The value of every element before the first step.
    """

    name: str
    per: str
    dtype: type
    initial: float


@runtime_checkable
class DamageModel(Protocol):
    """What a damage model supplies (:mod:`perifrac.damage`).

    A model whose history needs a pass after each central-difference step (LAMMPS's rule)
    also has ``after_step(x, bonds, u, bond_state, history) -> int``: on the reference
    positions, the bonds (CSR) and the displacement the step's force was evaluated at, it
    updates the bond states and the history in place and returns the bond entries it broke
    (this rank's); the explicit solver then steps one kernel call at a time. A model without
    one has ``after_step = None``. On a rank of a parallel run, the ghost rows of every
    per-particle history field are refreshed from their owners before each force pass
    (:func:`perifrac.solvers.forcing.rank_params`): a model writes its owned rows only.
    """

    #: its name in the summary and ``info``
    name: str
    #: the history arrays it keeps, in ``State.history``
    fields: tuple[HistoryField, ...]

    @property
    def critical_stretch(self) -> float:
        """The smallest stretch at which a bond may fail (inf where none does): the
        quasi-static solvers' increment bounds and the summary read it."""

    def kernel_params(self, history: Mapping[str, np.ndarray]) -> NamedTuple:
        """Its parameters for the force loop, over the state's ``history`` arrays; their type
        selects its :func:`bond_fails` and :func:`damaged_coef`."""

    def summary(self) -> dict:
        """Its entries in summary.json (``critical_stretch`` at least)."""

    def info_lines(self, factor: float | None, plain: str) -> list[tuple[str, str]]:
        """``perifrac info``'s (label, text) lines: ``factor`` the toughness factor where the
        case calibrates s0 (None elsewhere), ``plain`` the rule the uncalibrated s0 is from."""


def history_shapes(damage: DamageModel, n: int, entries: int) -> dict[str, tuple[int]]:
    """The shape of each history array of ``damage`` (what a checkpoint must hold): (entries,)
    per bond, (n,) per particle; raises ValueError on a field of another kind or dtype."""
    out = {}
    for f in damage.fields:
        if f.per not in PER:
            raise ValueError(f"history field {f.name!r}: per must be one of {PER}, not {f.per!r}")
        if np.dtype(f.dtype) != np.float64:
            raise ValueError(f"history field {f.name!r}: dtype must be float64, not {f.dtype}")
        out[f.name] = (entries,) if f.per == "bond" else (n,)
    return out


def new_history(damage: DamageModel, n: int, entries: int) -> dict[str, np.ndarray]:
    """The history arrays of ``damage`` before the first step, shaped by
    :func:`history_shapes`."""
    shapes = history_shapes(damage, n, entries)
    return {f.name: np.full(shapes[f.name], f.initial, dtype=f.dtype) for f in damage.fields}


def particle_fields(damage: DamageModel) -> tuple[str, ...]:
    """The names of the per-particle history arrays (those a rank exchanges)."""
    return tuple(f.name for f in damage.fields if f.per == "particle")
