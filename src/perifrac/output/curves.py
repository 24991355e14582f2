"""Which load-displacement pair ``load_curve.png`` plots, or why it plots none.

A curve is drawn only where the case names one without guessing:

1. a force or traction load whose net resultant is not zero: the load against the first
   probe's displacement along the resultant;
2. otherwise a prescribed displacement scaled by the load factor: the support reaction of the
   set driven farthest against that set's prescribed displacement.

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


def load_displacement(
    rows: list[dict],
    load: np.ndarray,
    magnitudes: np.ndarray,
    probes: list[str],
    drives: dict[str, np.ndarray],
    unit: str,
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
    """
    if len(rows) < 2:
        return "fewer than two history rows"
    lam = np.array([r["load_factor"] for r in rows])
    if np.ptp(lam) == 0.0:
        return "the load factor does not vary"
    scale = float(np.max(magnitudes)) if magnitudes.size else 0.0
    if scale > 0.0 and np.max(np.abs(load)) > BALANCED * scale:
        if not probes:
            return "no probe to plot the load against"
        axis = int(np.argmax(np.abs(load)))
        sign = float(np.sign(load[axis]))
        comp = f"u{COMPONENTS[axis]}"
        x = sign * np.array([r[f"{probes[0]}_{comp}"] for r in rows])
        y = np.array([r["load"] for r in rows])
        label = f"{probes[0]} {'-' if sign < 0 else ''}{comp} (m)"
        return Curve(x, y, label, f"load ({unit})")
    driven = {name: u for name, u in drives.items() if np.any(u)}
    if driven:
        name = max(driven, key=lambda s: float(np.max(np.abs(driven[s]))))
        axis = int(np.argmax(np.abs(driven[name])))
        u = float(driven[name][axis])
        sign = float(np.sign(u))
        c = COMPONENTS[axis]
        column = f"reaction_{name}_{c}"
        if column not in rows[0]:
            return f"no reaction recorded for the driven set {name!r}"
        x = sign * u * lam
        y = sign * np.array([r[column] for r in rows])
        minus = "-" if sign < 0 else ""
        return Curve(
            x, y, f"{name}: prescribed {minus}u{c} (m)", f"reaction on {name}, {minus}F{c} (N)"
        )
    if scale > 0.0:
        return "the applied forces balance (net zero) and no displacement drives the body"
    return "no load scaled by the load factor"
