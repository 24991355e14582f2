"""The toughness factor K_PD / sqrt(E' G0) of the linear peridynamic solid, and its table.

The LPS counterpart of :mod:`perifrac.material.toughness`: ``critical_stretch.source:
calibrated`` with ``material.model: lps`` takes LPS's energy-integral s0
(:func:`perifrac.material.lps.critical_stretch`) divided by the factor that the K-field
problem of :mod:`perifrac.calibration.kfield` measures for LPS
(``python -m perifrac.calibration.kfield --model lps``), which writes
``lps_toughness_table.json``.

Plane strain is looked up in plane stress. The 2D LPS law, its s0 and K_ref depend on E, nu
and the setting only through the 2D bulk modulus kappa and the shear modulus mu (and E'):
plane strain at (E, nu) has kappa = E / (2 (1 + nu)(1 - 2 nu)) and mu = E / (2 (1 + nu)),
which are plane stress's E* / (2 (1 - nu*)) and E* / (2 (1 + nu*)) at E* = E / (1 - nu^2)
= E' and nu* = nu / (1 - nu). The run is then the same up to the round-off of kappa and mu,
and so is the factor (:func:`plane_stress_equivalent`;
``tests/unit/calibration/test_lps_toughness.py`` checks the constants and a K-field search).

LPS reads ``paper-current`` and ``paper-reference`` alike (reference partial volumes under
both, :mod:`perifrac.material.lps`), so one entry serves the two.
"""

from __future__ import annotations

import json
from pathlib import Path

#: the shipped table of LPS toughness factors, written by
#: ``python -m perifrac.calibration.kfield --model lps``
LPS_TABLE = Path(__file__).with_name("lps_toughness_table.json")

#: the set-up of the grown tips' factors (``setup["grown"]`` in the table,
#: :func:`perifrac.material.toughness.setup_for`): the search at R = 40 delta and at 20 delta,
#: steps of 0.0025 K_ref, and the factor their limit in R
#: (:func:`perifrac.calibration.kfield.richardson`: LPS's grown factor still rises by 0.6 %
#: from 40 to 80 delta, as 1 / R; the limit from 20 and 40 delta predicted the 80 delta run;
#: docs/verification.md, "LPS with grown tips")
LPS_GROWN_SETUP = {"radius_horizons": 40.0, "fine": 0.0025, "extrapolate_from": 20.0}

#: the set-up behind the shipped LPS factors (as the bond-based table's, whose notes say why:
#: perifrac.material.toughness.TABLE_SETUP), but R = 20 delta: the machine time the table was
#: made in did not allow 40 delta at every nu; the checks at R = 5, 10 and 40 delta (nu = 1/3:
#: 1.03, 1.105, 1.21 against 1.17) are in the table and docs/verification.md; grown tips at
#: their own (``grown``)
LPS_TABLE_SETUP = {
    "radius_horizons": 20.0,
    "dx": 0.004,
    "coarse": 0.05,
    "fine": 0.005,
    "grown": LPS_GROWN_SETUP,
}

LPS_TABLE_DESCRIPTION = (
    "LPS K_PD / sqrt(E' G0) of the K-field problem (perifrac.calibration.kfield); regenerate "
    "with python -m perifrac.calibration.kfield --model lps; plane strain at nu is looked up "
    "at the plane-stress nu / (1 - nu) (perifrac.material.lps_toughness)"
)

#: how close a case's (plane-stress equivalent) nu must come to a tabulated one: the table
#: holds nu to double precision, a case file writes 1/3 as 0.3333333333333333 or 0.333333
NU_TOLERANCE = 1.0e-6

#: the rules LPS reads alike (module docstring)
_SAME_RULE = {"paper-reference": "paper-current"}


def plane_stress_equivalent(dimension: str, nu: float) -> float:
    """The plane-stress Poisson's ratio of the same 2D LPS: nu itself in plane stress,
    nu / (1 - nu) in plane strain (module docstring)."""
    if dimension == "plane_stress":
        return nu
    if dimension == "plane_strain":
        return nu / (1.0 - nu)
    raise ValueError(f"the LPS toughness table is 2D only, got {dimension!r}")


def settings_key(
    influence: str,
    correction: str,
    horizon_factor: float,
    partial_volume: str,
    tip: str = "cut",
) -> str:
    """The part of an entry's name besides nu, e.g. ``constant/isotropic/m=3/paper-current``,
    with ``/grown`` for the factor of a grown pre-crack tip (:mod:`perifrac.build.growth`)."""
    rule = _SAME_RULE.get(partial_volume, partial_volume)
    key = f"{influence}/{correction}/m={horizon_factor:g}/{rule}"
    return key if tip == "cut" else f"{key}/{tip}"


def load_lps_table(path: Path = LPS_TABLE, mode: str = "I") -> dict[str, list[tuple]]:
    """The entries of ``mode`` by :func:`settings_key` (an entry without ``tip`` is a cut's):
    lists of (plane-stress nu, factor, entry), sorted by nu."""
    data = json.loads(Path(path).read_text())
    out: dict[str, list[tuple]] = {}
    for e in data["entries"]:
        if e["mode"] != mode:
            continue
        key = settings_key(
            e["influence"],
            e["influence_correction"],
            e["horizon_factor"],
            e["partial_volume"],
            e.get("tip", "cut"),
        )
        nu = plane_stress_equivalent(e["dimension"], e["poissons_ratio"])
        out.setdefault(key, []).append((nu, float(e["factor"]), e))
    for rows in out.values():
        rows.sort(key=lambda r: r[0])
    return out


def interpolated(rows: list[tuple], nu: float) -> float | None:
    """The factor at plane-stress ``nu`` from ``rows`` (:func:`load_lps_table`'s, sorted by
    nu): a tabulated one within :data:`NU_TOLERANCE`, else linear between the two around it,
    None outside the tabulated range. The leave-one-out error of this interpolation at the
    measured points is in docs/verification.md ("Toughness factor", LPS)."""
    for nu_row, factor, _ in rows:
        if abs(nu_row - nu) <= NU_TOLERANCE:
            return factor
    for (lo, f_lo, _), (hi, f_hi, _) in zip(rows, rows[1:], strict=False):
        if lo < nu < hi:
            return f_lo + (f_hi - f_lo) * (nu - lo) / (hi - lo)
    return None


def lps_toughness_factor(
    dimension: str,
    nu: float,
    influence: str,
    correction: str,
    horizon_factor: float,
    partial_volume: str,
    tip: str = "cut",
    path: Path = LPS_TABLE,
) -> float:
    """The mode I factor K_PD / sqrt(E' G0) of LPS's energy-integral s0 for pre-cracks with a
    ``cut`` or a ``grown`` tip, from the table at the case's plane-stress equivalent nu
    (:func:`interpolated`).

    Raises
    ------
    KeyError
        A one-line message naming what the table holds, where it has no entry for the
        settings or nu lies outside the tabulated range.
    """
    table = load_lps_table(path)
    key = settings_key(influence, correction, horizon_factor, partial_volume, tip)
    held = "; ".join(
        f"{k} at plane-stress nu = {', '.join(f'{r[0]:.4g}' for r in rows)} (linear between)"
        for k, rows in sorted(table.items())
    )
    where = f"(plane strain looks up nu / (1 - nu)); tabulated: {held}"
    if dimension not in ("plane_stress", "plane_strain"):
        raise KeyError(f"no LPS toughness factor in {dimension}: the table is 2D {where}")
    nu_ps = plane_stress_equivalent(dimension, nu)
    factor = interpolated(table.get(key, []), nu_ps)
    if factor is None:
        raise KeyError(
            f"no LPS toughness factor for {dimension}, nu = {nu:.6g} (plane-stress "
            f"{nu_ps:.6g}), {key} {where}"
        )
    return factor
