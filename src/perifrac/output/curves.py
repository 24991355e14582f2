"""Which pair of history columns ``load_curve.png`` plots, or why it plots none.

A case may name the pair, ``output.load_curve: {x, y}`` (:func:`chosen`). Otherwise a curve
is drawn only where the case names one without guessing (:func:`load_displacement`):

1. a force or traction load whose net resultant is not zero: the applied force along the
   resultant against the first probe's displacement along it;
2. otherwise a prescribed displacement scaled by the load factor, or a prescribed velocity:
   the support reaction of the set driven farthest against that set's prescribed
   displacement (lambda u, or v Lambda(t) for a velocity in explicit dynamics);
3. otherwise a platen that alone drives a quasi-static run: its force against its motion
   against its travel.

A load that balances itself (a plate pulled at both ends) and has no displacement drive names
no single pair; then no plot is written and the reason goes into ``summary.json``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

COMPONENTS = "xyz"

#: a net load below this fraction of the summed magnitudes is a balanced one (round-off of
#: the per-particle sums, relative; float64 sums of ~1e6 terms stay far below it)
BALANCED = 1e-9


@dataclass
class Curve:
    """The two series of a load-displacement plot, both positive when they agree."""

    displacement: np.ndarray
    load: np.ndarray
    displacement_label: str
    load_label: str


#: units of the history columns, by name or prefix (``load`` takes the load reference's)
UNITS = {
    "step": "",
    "time": "s",
    "load_factor": "",
    "residual": "",
    "broken_bonds": "",
    "max_damage": "",
    "strain_energy": "J",
    "kinetic_energy": "J",
    "drive_force": "N",
    "external_work": "J",
    "dissipated_energy": "J",
    "softening_bonds": "",
}


def signed(name: str) -> tuple[float, str]:
    """(sign, column) of an ``output.load_curve`` name: a leading ``-`` plots the column
    negated (a reaction of a set pushed down, say), so a curve need not come out upside
    down."""
    return (-1.0, name[1:]) if name.startswith("-") else (1.0, name)


def readable(name: str) -> str:
    """A history column's name as an axis reads it: ``gauge:cmod`` as ``cmod``,
    ``impactor:top:fy`` as ``top fy``, ``drive_force`` as ``drive force``."""
    if name.startswith("gauge:"):
        return name.removeprefix("gauge:")
    if name.startswith("impactor:"):
        return name.removeprefix("impactor:").replace(":", " ")
    return name.replace("_", " ")


def column_unit(name: str, unit: str, kinds: dict[str, str]) -> str:
    """The unit of the history column ``name`` ("" for a count or a ratio). ``unit`` is the
    ``load`` column's; ``kinds`` maps a gauge's (or impactor's) column to its unit."""
    if name in kinds:
        return kinds[name]
    if name == "load":
        return unit
    if name in UNITS:
        return UNITS[name]
    if name.startswith(("applied_load_", "reaction_")):
        return "N"
    return "m"  # a probe's <name>_u<c>


def column_label(name: str, unit: str, kinds: dict[str, str]) -> str:
    """An axis label for the history column ``name``: its readable name (:func:`readable`)
    and its unit (:func:`column_unit`) in brackets."""
    found = column_unit(name, unit, kinds)
    label = readable(name)
    return f"{label} ({found})" if found else label


def chosen(
    rows: list[dict], x: str, y: str, labels: tuple[str, str], signs=(1.0, 1.0)
) -> Curve | str:
    """The curve of the history columns ``x`` and ``y`` (``output.load_curve``), each times
    its sign of ``signs`` (:func:`signed`), labelled ``labels``, or the reason there is
    none: too few rows, a column that is not finite throughout, or an x that does not
    vary."""
    if len(rows) < 2:
        return "fewer than two history rows"
    xs = signs[0] * np.array([r[x] for r in rows], dtype=float)
    ys = signs[1] * np.array([r[y] for r in rows], dtype=float)
    for name, values in ((x, xs), (y, ys)):
        if not np.all(np.isfinite(values)):
            return f"the column {name!r} is not finite in every row"
    if np.ptp(xs) == 0.0:
        return f"the column {x!r} does not vary"
    return Curve(xs, ys, labels[0], labels[1])


def load_displacement(
    rows: list[dict],
    load: np.ndarray,
    magnitudes: np.ndarray,
    probes: list[str],
    drives: dict[str, np.ndarray],
    unit: str,
    rates: dict[str, np.ndarray] | None = None,
    integrals: np.ndarray | None = None,
    platen: str | None = None,
) -> Curve | str:
    """The curve of a run's history, or the reason there is none.

    Parameters
    ----------
    rows
        History rows (``load_factor``, ``load``, ``<probe>_u<c>``, ``reaction_<set>_<c>``).
    load
        Net scaled external force at lambda = 1, shape (d,), N.
    magnitudes
        Summed magnitudes of the same forces per component, shape (d,), N.
    probes
        Probe names, in the case's order.
    drives
        Per displacement-driven set, its largest prescribed displacement at lambda = 1 per
        component (signed, 0 where not driven), shape (d,), m.
    unit
        Unit of the ``load`` column.
    rates, integrals
        Per velocity-driven set, its largest prescribed velocity at lambda = 1 per component
        (signed), shape (d,), m/s; and Lambda(t), the integral of the load factor, at each
        row, s (needed where ``rates`` drives a set).
    platen
        The name of the platen that alone drives a quasi-static run
        (:func:`perifrac.loading.platen_drive`), or None: then its force against its motion
        (``drive_force``) is plotted against its travel (``load``, m).
    """
    if len(rows) < 2:
        return "fewer than two history rows"
    lam = np.array([r["load_factor"] for r in rows])
    moving = any(np.any(v) for v in (rates or {}).values())  # a velocity moves at any lambda
    if np.ptp(lam) == 0.0 and not moving:
        return "the load factor does not vary"
    scale = float(np.max(magnitudes)) if magnitudes.size else 0.0
    if scale > 0.0 and np.max(np.abs(load)) > BALANCED * scale:
        if not probes:
            return "no probe to plot the load against"
        axis = int(np.argmax(np.abs(load)))
        sign = float(np.sign(load[axis]))
        c = COMPONENTS[axis]
        x = sign * np.array([r[f"{probes[0]}_u{c}"] for r in rows])
        y = sign * np.array([r[f"applied_load_{c}"] for r in rows])
        minus = "-" if sign < 0 else ""
        return Curve(x, y, f"{probes[0]} {minus}u{c} (m)", f"applied force {minus}F{c} (N)")
    series = {}  # per driven set: its axis and its prescribed displacement at each row
    for name, u in drives.items():
        if np.any(u):
            axis = int(np.argmax(np.abs(u)))
            series[name] = (axis, float(u[axis]) * lam)
    for name, v in (rates or {}).items():
        if np.any(v):
            axis = int(np.argmax(np.abs(v)))
            series[name] = (axis, float(v[axis]) * integrals)
    if series:
        name = max(series, key=lambda s: float(np.max(np.abs(series[s][1]))))
        axis, driven = series[name]
        sign = float(np.sign(driven[np.argmax(np.abs(driven))]))
        c = COMPONENTS[axis]
        column = f"reaction_{name}_{c}"
        if column not in rows[0]:
            return f"no reaction recorded for the driven set {name!r}"
        y = sign * np.array([r[column] for r in rows])
        minus = "-" if sign < 0 else ""
        return Curve(
            sign * driven,
            y,
            f"{name}: prescribed {minus}u{c} (m)",
            f"reaction on {name}, {minus}F{c} (N)",
        )
    if platen is not None:
        x = np.array([r["load"] for r in rows], dtype=float)
        y = np.array([r["drive_force"] for r in rows], dtype=float)
        return Curve(x, y, f"{platen}: travel (m)", f"force on {platen}, against its motion (N)")
    if scale > 0.0:
        return "the applied forces balance (net zero) and no displacement drives the body"
    return "no load scaled by the load factor"
