"""The user documentation matches the code: the annotated example, the top-level keys, the
summary's keys and the error line it quotes; and it points to nothing a user lacks."""

import re
from pathlib import Path

import pytest

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from perifrac.schema import Case
from tests.conftest import plate_case
from tests.robustness.conftest import SEARCH, notched_bar

ROOT = Path(__file__).resolve().parents[2]
CASE_FILES = (ROOT / "docs" / "case-files.md").read_text()


def _section(title: str) -> str:
    start = CASE_FILES.index(f"\n## {title}\n")
    end = CASE_FILES.find("\n## ", start + 1)
    return CASE_FILES[start : end if end > 0 else None]


def test_annotated_example_is_the_example_file():
    (block,) = re.findall(r"```yaml\n(.*?)```", _section("Annotated example"), flags=re.S)
    example = ROOT / "src" / "perifrac" / "examples" / "cantilever_elastic.yaml"
    assert block == example.read_text()


def test_top_level_table_lists_every_top_level_key():
    documented = re.findall(r"^\| `(\w+)` \|", _section("Top level"), flags=re.M)
    assert documented == list(Case.model_fields)


def test_every_critical_load_key_is_documented():
    data = notched_bar(SEARCH, dx=0.004)  # the displacement-controlled search, 125 particles
    data["output"] = {"vtk": False, "plots": False}
    found = run_case(from_mapping(data)).summary["critical_load"]
    (row,) = [r for r in _section("Outputs").splitlines() if r.startswith("| `critical_load` |")]
    missing = [key for key in found if f"`{key}`" not in row]
    assert not missing


def test_quoted_missing_key_error_is_the_real_one():
    data = plate_case()
    del data["material"]["youngs_modulus"]
    with pytest.raises(CaseError) as info:
        from_mapping(data)
    assert f"perifrac: error: {info.value}\n" in _section("Error messages")


def test_docs_point_to_nothing_outside_the_repository():
    texts = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "src").rglob("*.py")]
    offenders = [str(p.relative_to(ROOT)) for p in texts if "../shared" in p.read_text()]
    assert not offenders
