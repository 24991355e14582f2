"""The material blocks of a bond-based body (``blocks``, ``interface``): their materials
and the constants and states of their bonds."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydantic import ValidationError

from perifrac.bonds.arrays import UNBREAKABLE
from perifrac.errors import CaseError
from perifrac.material.blocks import BlockMap, Blocks
from perifrac.material.bond_based import BondBased
from perifrac.schema import Case, InterfaceSpec
from perifrac.serial import SERIAL

#: what makes a block's material: (case, horizon (m), particle volume (m^3)) -> material
MakeMaterial = Callable[[Case, float, float], BondBased]


def block_set(
    case: Case,
    sets: dict[str, np.ndarray],
    material: BondBased,
    horizon: float,
    volume: float,
    make: MakeMaterial,
) -> Blocks:
    """The :class:`~perifrac.material.blocks.Blocks` of ``case`` (which has ``blocks``),
    block 0 being ``material``, each other block's material ``make`` of the case with the
    block's keys; raises :class:`CaseError` on a block that names no set, blocks that
    overlap, and keys a block cannot take."""
    n = next(iter(sets.values())).size
    ids = np.zeros(n, dtype=np.int32)
    names, materials, breakable = ["(none)"], [material], [True]
    for k, b in enumerate(case.blocks):
        key = f"blocks[{k}]"
        if b.name in names:
            raise CaseError(f"{key}.name", b.name, f"must be unique and not one of {names}")
        if b.set not in sets:
            raise CaseError(f"{key}.set", b.set, f"must name a set: {sorted(sets)}")
        mask = sets[b.set]
        taken = mask & (ids != 0)
        if taken.any():
            other = int(ids[taken][0]) - 1
            raise CaseError(
                f"{key}.set",
                b.set,
                f"shares {int(taken.sum())} particles with blocks[{other}] "
                f"({case.blocks[other].name!r}): blocks must be disjoint (make the sets so with "
                "a difference)",
            )
        ids[mask] = k + 1
        names.append(b.name)
        materials.append(_block_material(case, k, (horizon, volume), make))
        breakable.append(b.breakable)
    given = None
    if case.interface.rule == "given":
        given = _given_s0(case, materials, (horizon, volume), make)
    modulus = np.array([mat.youngs_modulus for mat in materials])
    s0 = np.array([mat.critical_stretch for mat in materials])
    return Blocks(
        BlockMap(tuple(names), ids, modulus, s0),
        tuple(materials),
        np.array(breakable),
        case.interface.rule,
        given,
    )


def _with_material(
    case: Case, overrides: dict, key: str, scale: tuple[float, float], make: MakeMaterial
) -> BondBased:
    """The bond-based material ``make`` of ``case`` with the material keys ``overrides``
    (errors name ``key``) at the case's horizon and particle volume, ``scale``."""
    m = case.material
    if "kernel" in overrides and m.surface_correction != "none":
        raise CaseError(
            f"{key}.kernel",
            overrides["kernel"],
            "one kernel per body with material.surface_correction (its factors are the body "
            "kernel's)",
        )
    try:
        mat = type(m).model_validate(m.model_dump() | overrides)
    except ValidationError as exc:
        msg = exc.errors()[0]["msg"].removeprefix("Value error, ")
        raise CaseError(key, overrides, msg) from None
    sub = case.model_copy(update={"material": mat})
    try:
        return make(sub, *scale)
    except CaseError as exc:
        raise CaseError(f"{key}.{exc.key}", exc.value, exc.allowed) from None


def _block_material(
    case: Case, k: int, scale: tuple[float, float], make: MakeMaterial
) -> BondBased:
    """The bond-based material of ``blocks[k]``."""
    over = case.blocks[k].material.overrides()
    return _with_material(case, over, f"blocks[{k}].material", scale, make)


def _given_s0(
    case: Case, materials: list[BondBased], scale: tuple[float, float], make: MakeMaterial
) -> np.ndarray:
    """The stretches of the ``given`` interface between each pair of blocks, shape (nk, nk, p)
    (p = 1: s0; 2: a softening law's s_y and s_c): the body's
    material with the interface's keys and, as E, the harmonic mean of the two blocks' (the
    series stiffness of its bonds)."""
    own = case.interface.model_dump(exclude_none=True, exclude={"rule"})
    nk = len(materials)
    out = np.full((nk, nk, len(materials[0].damage.entry_stretches)), np.nan)
    for a in range(nk):
        for b in range(a + 1, nk):
            ea, eb = materials[a].youngs_modulus, materials[b].youngs_modulus
            keys = own | {"youngs_modulus": 2.0 * ea * eb / (ea + eb)}
            out[a, b] = out[b, a] = _with_material(
                case, keys, "interface", scale, make
            ).damage.entry_stretches
    return out


def block_bonds(
    blocks: Blocks,
    rows: np.ndarray,
    cols: np.ndarray,
    lengths: np.ndarray,
    state0: np.ndarray,
    vectors: np.ndarray,
    off: dict[str, np.ndarray],
    comm=SERIAL,
) -> tuple[np.ndarray, np.ndarray, BondBased]:
    """(cv, state0, material) of the bond entries rows[k] -> cols[k] (global particle
    indices, shape (nb,)) of vectors ``vectors`` (nb, d) of a body with blocks, ``off`` the
    neighbours' volumes and radii off a lattice (:func:`neighbour_volumes`): each entry's
    micro-modulus, the initial states ``state0`` with the entries that touch an unbreakable
    block made so, and the material (its s0 per entry where the entries' s0 differ over the
    whole body: the ranks of ``comm`` join their values)."""
    cv, s0 = blocks.bond_constants(rows, cols, lengths, vectors, **off)
    state0 = state0.copy()
    state0[blocks.unbreakable(rows, cols)] = UNBREAKABLE
    return cv, state0, blocks.material(s0, state0 == UNBREAKABLE, comm)


def check_no_interface(case: Case) -> None:
    """Refuse an ``interface`` other than the default in a case without blocks."""
    if case.interface != InterfaceSpec():  # the default, however written
        given = case.interface.model_dump(exclude_none=True)
        raise CaseError("interface", given, "is for blocks: none given")
