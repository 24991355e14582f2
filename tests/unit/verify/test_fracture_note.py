"""The predictive-fracture study's record note, with and without damage."""

from types import SimpleNamespace

from perifrac.verify.studies.fracture import _note


def _result(first_damage, factor=None):
    summary = {"critical_load": {"first_damage": first_damage, "unit": "Pa"}}
    if factor is not None:
        summary["toughness_factor"] = factor
    return SimpleNamespace(summary=summary)


def test_note_names_the_first_damage_and_the_factor():
    assert _note(_result(6.0e5)) == "first damage at 600000 Pa"
    assert _note(_result(6.0e5, 1.075)).startswith("s0 over the toughness factor 1.075;")


def test_note_of_a_run_that_never_damages():
    # a search that reaches load_control.max intact has first_damage None: no TypeError
    assert _note(_result(None)) == "no damage"
