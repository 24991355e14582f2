"""The LPS toughness table (perifrac.material.lps_toughness) and ``critical_stretch.source:
calibrated`` with ``material.model: lps``: lookup, the plane-strain equivalence, refusals."""

import math

import pytest

from perifrac.calibration.kfield import richardson
from perifrac.errors import CaseError
from perifrac.material.lps import critical_stretch, force_constants
from perifrac.material.lps_toughness import (
    LPS_GROWN_SETUP,
    LPS_TABLE_SETUP,
    interpolated,
    load_lps_table,
    lps_toughness_factor,
    plane_stress_equivalent,
)
from perifrac.material.toughness import effective_modulus, setup_for

E = 22.0e9  # the paper's E, section 4
G0 = 110.0  # the paper's G0, section 4
DEFAULTS = "constant/isotropic/m=3/paper-current"  # LPS's defaults, the table's first row


def _lps(nu, dimension="plane_stress", source="calibrated", **material):
    from tests.conftest import plate_case

    data = plate_case(dimension)
    data["material"].update(
        model="lps", poissons_ratio=nu, critical_stretch={"source": source}, **material
    )
    return data


@pytest.mark.parametrize("nu", [0.2, 0.25, 1.0 / 3.0])
def test_plane_strain_is_plane_stress_at_nu_over_one_minus_nu(nu):
    # the claim the lookup rests on: at E* = E / (1 - nu^2) and nu* = nu / (1 - nu) plane
    # stress has plane strain's force constants, s0 (from G0) and K_ref = sqrt(E' G0)
    star = plane_stress_equivalent("plane_strain", nu)
    e_star = effective_modulus("plane_strain", E, nu)
    strain = force_constants("plane_strain", E, nu)
    stress = force_constants("plane_stress", e_star, star)
    # beta = 0 at plane strain's 1/4: there the round-off of gamma's size is the bound
    assert stress == pytest.approx(strain, rel=1e-12, abs=1e-12 * strain[1])
    delta = 0.012  # any horizon: both s0 scale as delta^-1/2
    s_strain = critical_stretch("constant", "plane_strain", E, nu, delta, G0)
    s_stress = critical_stretch("constant", "plane_stress", e_star, star, delta, G0)
    assert s_stress == pytest.approx(s_strain, rel=1e-12)
    assert effective_modulus("plane_stress", e_star) == e_star


def test_the_defaults_are_tabulated_at_the_issues_nu_in_both_plane_settings():
    rows = load_lps_table()[DEFAULTS]
    for dimension in ("plane_stress", "plane_strain"):
        for nu in (0.2, 0.25, 1.0 / 3.0):
            factor = lps_toughness_factor(
                dimension, nu, "constant", "isotropic", 3.0, "paper-current"
            )
            nu_ps = plane_stress_equivalent(dimension, nu)
            (row,) = [r for r in rows if abs(r[0] - nu_ps) < 1e-9]
            assert factor == row[1]


def test_between_rows_the_factor_is_linear_in_nu():
    rows = load_lps_table()[DEFAULTS]
    for (lo, f_lo, _), (hi, f_hi, _) in zip(rows, rows[1:], strict=False):
        nu = lo + 0.25 * (hi - lo)
        factor = lps_toughness_factor(
            "plane_stress", nu, "constant", "isotropic", 3.0, "paper-current"
        )
        assert factor == pytest.approx(0.75 * f_lo + 0.25 * f_hi, rel=1e-12)


@pytest.mark.parametrize(
    "tip, step",
    [
        ("cut", LPS_TABLE_SETUP["fine"]),
        # the grown rows' limit 2 f(40) - f(20) carries up to twice a step of either run
        ("grown", 2.0 * LPS_GROWN_SETUP["fine"]),
    ],
)
def test_leaving_a_row_out_its_interpolated_factor_is_within_the_rows_resolution(tip, step):
    # the error of the interpolation, measured: each interior row against the line through
    # its two neighbours (a wider gap than any the lookup interpolates across). Bound: the
    # factors' own resolution (the search's step after the first damage, 0.005 for the cut
    # rows; for the grown rows' limit in R, twice their 0.0025); docs/verification.md lists
    # the errors
    rows = load_lps_table()[DEFAULTS + ("" if tip == "cut" else "/grown")]
    assert len(rows) >= 3
    for k in range(1, len(rows) - 1):
        nu, measured, _ = rows[k]
        guess = interpolated(rows[:k] + rows[k + 1 :], nu)
        assert abs(guess - measured) <= step * (1 + 1e-9), nu


def test_grown_tips_have_their_own_rows_at_their_own_setup():
    # a grown tip's factor (issue 31) is a row of its own: the cut rows are read as before,
    # and every grown row was measured at the grown setup's R and resolution
    table = load_lps_table()
    grown = table[DEFAULTS + "/grown"]
    assert [r[0] for r in grown] == [r[0] for r in table[DEFAULTS]]  # the same nu
    setup = setup_for(LPS_TABLE_SETUP, "grown")
    for nu, factor, entry in grown:
        assert entry["tip"] == "grown" and entry["growth"]["bonds"] > 0
        assert entry["radius_horizons"] == setup["radius_horizons"]
        assert entry["fine"] == setup["fine"]
        args = ("plane_stress", nu, "constant", "isotropic", 3.0, "paper-current")
        assert lps_toughness_factor(*args, "grown") == factor
        cut = [r for r in table[DEFAULTS] if r[0] == nu][0]
        assert lps_toughness_factor(*args) == cut[1]
        # a grown tip starts nearer to where it runs than a cut one (at its own R)
        grown_gap = entry["first_damage"] / entry["measured"]["40"]
        assert grown_gap > cut[2]["first_damage"] / cut[1]
        # its factor: the limit in R of its runs at 20 and 40 delta
        small = setup["extrapolate_from"]
        measured = entry["measured"]
        limit = richardson(measured[f"{small:g}"], measured["40"], small, 40.0)
        assert factor == pytest.approx(limit, abs=1e-6)
        assert measured["40"] < factor  # the factor rises with R


def test_paper_reference_reads_the_paper_current_entry():
    # LPS takes reference partial volumes under both rules (perifrac.material.lps)
    args = ("plane_stress", 1.0 / 3.0, "constant", "isotropic", 3.0)
    assert lps_toughness_factor(*args, "paper-reference") == lps_toughness_factor(
        *args, "paper-current"
    )


def test_calibrated_s0_is_the_energy_s0_over_the_tabulated_factor(build):
    # plane stress at 1/3 and plane strain at 1/4 read the same entry (1/4 / (1 - 1/4) = 1/3)
    for dimension, nu in (("plane_stress", 1.0 / 3.0), ("plane_strain", 0.25)):
        factor = lps_toughness_factor(dimension, nu, "constant", "isotropic", 3.0, "paper-current")
        calibrated = build(_lps(nu, dimension)).material.critical_stretch
        energy = build(_lps(nu, dimension, source="energy")).material.critical_stretch
        assert calibrated * factor == pytest.approx(energy, rel=1e-12)


@pytest.mark.parametrize(
    "dimension, nu, material, why",
    [
        ("plane_stress", 0.1, {}, r"nu = 0\.1 "),  # below the table's range
        ("plane_strain", 0.45, {}, r"plane-stress 0\.818182"),  # above it
        ("plane_stress", 0.25, {"influence": "quartic"}, "quartic/isotropic"),
        ("plane_stress", 0.25, {"influence_correction": "none"}, "constant/none"),
        ("plane_stress", 0.25, {"partial_volume": "none"}, "m=3/none"),
    ],
)
def test_what_the_table_lacks_is_refused_in_one_line(build, dimension, nu, material, why):
    with pytest.raises(CaseError, match=why) as exc:
        build(_lps(nu, dimension, **material))
    assert exc.value.key == "material.critical_stretch.source"
    message = str(exc.value)
    assert "\n" not in message
    assert f"{DEFAULTS} at plane-stress nu = 0.2, 0.25, " in message
    assert "0.5 (linear between)" in message


def test_3d_is_refused_naming_the_2d_table(build):
    with pytest.raises(CaseError, match="the table is 2D") as exc:
        build(_lps(0.25, "3d"))
    assert exc.value.key == "material.critical_stretch.source"


def test_info_names_the_lps_factor(tmp_path, capsys):
    import yaml

    from perifrac.cli import main

    nu = 1.0 / 3.0
    factor = lps_toughness_factor(
        "plane_stress", nu, "constant", "isotropic", 3.0, "paper-current"
    )
    case = tmp_path / "plate.yaml"
    case.write_text(yaml.safe_dump(_lps(nu)))
    assert main(["info", str(case)]) == 0
    out = capsys.readouterr().out
    assert f"toughness factor {factor:.4g}" in out and "LPS energy integral" in out
    assert math.isfinite(factor)


@pytest.mark.slow
def test_plane_strain_k_field_fails_where_plane_stress_at_the_equivalent_nu_does():
    # the lookup's equivalence on the K-field problem itself (R = 5 delta, 900 particles;
    # some 5 s of CPU each): plane strain at nu = 0.2 against plane stress at 0.25 = 0.2 / 0.8
    from perifrac.calibration.kfield import KFieldProblem, solve

    small = {"radius_horizons": 5.0, "coarse": 0.1, "fine": 0.01, "dx": 0.004, "model": "lps"}
    strain = solve(KFieldProblem(dimension="plane_strain", poissons_ratio=0.2, **small))
    stress = solve(KFieldProblem(dimension="plane_stress", poissons_ratio=0.25, **small))
    assert strain.critical is not None
    assert (strain.critical, strain.first_damage) == (stress.critical, stress.first_damage)
