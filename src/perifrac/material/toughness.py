"""The toughness factor of the discrete model, K_PD / sqrt(E' G0), and its shipped table.

The paper's model (any kernel, m and partial-volume rule, s0 from Eq. 13 / 14) breaks at a
stress intensity above the LEFM toughness K_Ic = sqrt(E' G0), by a factor that does not depend
on dx (the K-field problem is self-similar in dx at fixed m), so the overshoot is a property of
the discrete model, measured once and divided out: ``critical_stretch.source: calibrated``
takes the paper's s0 divided by the factor. The factors are measured on the K-field problem of
:mod:`perifrac.calibration.kfield`, which writes ``toughness_table.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

from perifrac.material.constants import POISSON


def effective_modulus(dimension: str, youngs_modulus: float, nu: float | None = None) -> float:
    """E' of LEFM's G = K^2 / E': E in plane stress, E / (1 - nu^2) in plane strain, with
    ``nu`` the material's Poisson's ratio (None: the bond-based one of the dimension)."""
    if dimension == "plane_stress":
        return youngs_modulus
    nu = POISSON[dimension] if nu is None else nu
    return youngs_modulus / (1.0 - nu * nu)


#: the shipped table of toughness factors, written by ``python -m perifrac.calibration.kfield``
TABLE = Path(__file__).with_name("toughness_table.json")

#: the set-up behind the shipped factors: R = 40 delta (the issue's minimum; 80 delta moves the
#: factor by the amount the table's notes give), dx = 4 mm (any dx gives the same factor), and
#: a search resolution of 0.005 K_ref after the first damage
TABLE_SETUP = {"radius_horizons": 40.0, "dx": 0.004, "coarse": 0.05, "fine": 0.005}

TABLE_DESCRIPTION = (
    "K_PD / sqrt(E' G0) of the K-field problem (perifrac.calibration.kfield); regenerate with "
    "python -m perifrac.calibration.kfield"
)


def setup_for(setup: dict, tip: str) -> dict:
    """The set-up of a table's entries for ``tip``: the table's ``setup``, with the keys its
    ``setup[tip]`` changes (a grown tip's factors are measured at another R and resolution,
    :data:`perifrac.material.lps_toughness.LPS_GROWN_SETUP`)."""
    own = {k: v for k, v in setup.items() if not isinstance(v, dict)}
    return {**own, **setup.get(tip, {})}


def table_key(
    dimension: str,
    kernel: str,
    horizon_factor: float,
    partial_volume: str,
    mode: str = "I",
    tip: str = "cut",
    surface_correction: str = "none",
) -> str:
    """The name of a table entry, e.g. ``plane_stress/quartic/m=3/paper-current/I``, with
    ``/grown`` for the factor of a grown pre-crack tip (:mod:`perifrac.build.growth`) and
    ``/surface=energy`` for the model with ``material.surface_correction: energy``."""
    base = f"{dimension}/{kernel}/m={horizon_factor:g}/{partial_volume}"
    return base + _suffix(mode, tip, surface_correction)


def _suffix(mode: str, tip: str, surface_correction: str) -> str:
    """The part of :func:`table_key` after the partial-volume rule."""
    tip_part = "" if tip == "cut" else f"/{tip}"
    surface = "" if surface_correction == "none" else f"/surface={surface_correction}"
    return f"/{mode}{tip_part}{surface}"


def load_table(path: Path = TABLE) -> dict[str, dict]:
    """The table's entries by :func:`table_key` (an entry without ``tip`` is a cut's)."""
    data = json.loads(Path(path).read_text())
    return {
        table_key(
            e["dimension"],
            e["kernel"],
            e["horizon_factor"],
            e["partial_volume"],
            e["mode"],
            e.get("tip", "cut"),
            e.get("surface_correction", "none"),
        ): e
        for e in data["entries"]
    }


def toughness_factor(
    dimension: str,
    kernel: str,
    horizon_factor: float,
    partial_volume: str,
    tip: str = "cut",
    surface_correction: str = "none",
) -> float:
    """The mode I factor K_PD / sqrt(E' G0) of the paper's s0 (Eq. 13 / 14), from the table,
    for pre-cracks with a ``cut`` or a ``grown`` tip, of the model with or without the
    surface correction (:mod:`perifrac.material.surface`; its rows are measured with it).

    Raises
    ------
    KeyError
        Naming the entries the table has, when it has none for these settings.
    """
    entries = load_table()
    key = table_key(
        dimension, kernel, horizon_factor, partial_volume, "I", tip, surface_correction
    )
    if key not in entries:
        suffix = _suffix("I", tip, surface_correction)
        known = ", ".join(sorted(k.removesuffix(suffix) for k in entries if k.endswith(suffix)))
        what = f"{tip} tips" + (
            "" if surface_correction == "none" else f", surface_correction {surface_correction}"
        )
        raise KeyError(
            f"no toughness factor for {key.removesuffix(suffix)} ({what}); "
            f"tabulated: {known or 'none'}"
        )
    return float(entries[key]["factor"])
