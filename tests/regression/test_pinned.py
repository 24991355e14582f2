"""Every example at a coarse dx gives today's numbers (``pinned.json``, see ``pin.py``).

The summary's numbers must match exactly. The sha256 of the final fields and of the history
columns must match too where the CPU is the one the pin was made on: bitwise results are a
property of the compiled code, and another CPU may vectorise a sum in another order.
"""

import json

import pytest

from tests.regression.pin import CASES, PINNED, fingerprint, host_cpu

PIN = json.loads(PINNED.read_text())
#: on another CPU, the absolute bound on a summary's ``residual``: the static solver's Eq. (19)
#: residual relative to the load is round-off of the last Newton iterate (1e-7 to 1e-9 here),
#: and float64 sums in another order move it by 3e-14 (measured: the five static pins made on
#: znver3, run on an Intel Xeon), far below any solver tolerance
RESIDUAL_ABS = 1.0e-12
#: on another CPU, a probe's displacement is compared to 1e-9 of the run's largest
#: displacement as well as to 1e-9 of itself: a component that is zero by symmetry is
#: round-off of the solve (the 3D bar's tip uz: 5.4e-20 m on znver3, -8.0e-21 m on znver5,
#: against a 6.9e-4 m deflection)
PROBE_REL_TO_LARGEST = 1.0e-9


def _close(got, want, path="summary", largest=0.0):
    """Assert nested summaries agree: strings and integers exactly, floats to 1e-9 (the
    residual, round-off, to :data:`RESIDUAL_ABS`; a probe's displacement to
    :data:`PROBE_REL_TO_LARGEST` of ``largest``, the run's largest displacement, too)."""
    if isinstance(want, dict):
        assert sorted(got) == sorted(want), path
        for key in want:
            _close(got[key], want[key], f"{path}.{key}", largest)
    elif isinstance(want, list):
        assert len(got) == len(want), path
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _close(g, w, f"{path}[{i}]", largest)
    elif isinstance(want, float) and path == "summary.residual":
        assert got == pytest.approx(want, rel=0.0, abs=RESIDUAL_ABS), path
    elif isinstance(want, float) and path.startswith("summary.probes."):
        floor = PROBE_REL_TO_LARGEST * largest
        assert got == pytest.approx(want, rel=1e-9, abs=max(floor, 1e-300)), path
    elif isinstance(want, float):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-300), path
    else:
        assert got == want, path


def test_pin_covers_every_case():
    assert sorted(PIN["cases"]) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_example_matches_its_pin(name):
    got = fingerprint(name)
    want = PIN["cases"][name]
    same_cpu = host_cpu() == PIN.get("cpu_of", {}).get(name, PIN["cpu"])
    if same_cpu:
        assert got == want
    else:
        moved = want["summary"].get("max_abs_displacement") or {}
        largest = max((abs(v) for v in moved.values() if isinstance(v, float)), default=0.0)
        _close(got["summary"], want["summary"], largest=largest)


def test_bilinear_softening_at_s_y_equal_to_s_c_is_the_brittle_pin():
    """The bilinear law with s_y = s_c = the brittle case's s0 (its pin's critical stretch)
    gives the brittle run's fields bit for bit (issue 29): every bond not broken has g = 1
    exactly (perifrac.damage.softening). The explicit branching plate breaks some 1e3
    bonds in its window, so the breaking and the forces after it are compared."""
    name = "dynamic_branching-explicit"
    want = PIN["cases"][name]
    s0 = want["summary"]["critical_stretch"]
    example, overrides = CASES[name]
    law = f"{{law: bilinear, elastic_limit: {s0!r}, critical_stretch: {s0!r}}}"
    from perifrac.case import load_case
    from perifrac.run import run_case

    case = load_case(
        f"examples/{example}.yaml",
        [*overrides, "material.critical_stretch={source: energy}", f"material.damage={law}"],
    )
    result = run_case(case, None)
    assert result.model.material.damage.name == "softening-bilinear"
    got = _fields_digest(result)
    assert result.summary["broken_bonds"] == want["summary"]["broken_bonds"] > 0
    if host_cpu() == PIN["cpu"]:
        assert got == want["fields"]


def _fields_digest(result) -> str:
    from tests.regression.pin import _digest

    return _digest(result.state.u, result.state.bond_state)
