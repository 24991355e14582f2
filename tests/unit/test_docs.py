"""The user documentation matches the code: the annotated example, the top-level keys, the
summary's keys and the error lines it quotes; it points to nothing a user lacks; and every
code block of README.md and docs/*.md runs (:func:`test_code_blocks_run`).

How a page's blocks run: top to bottom, in one fresh folder holding ``examples/`` (a link to
the package's examples, as a checkout has). A ``python`` block is executed; a ``sh`` block
holds only ``perifrac`` commands, each run as :func:`perifrac.cli.main` and expected to exit
0; a ``yaml`` block is a whole case file that ``perifrac validate`` accepts. A comment on the
line before a block changes that:

- ``<!-- not run: REASON -->``: the block is not run, for the reason given (a synopsis with
  placeholders, an install, an MPI launch, a second long run);
- ``<!-- validate only: REASON -->``: a ``sh`` block whose ``perifrac run`` lines are checked
  by ``perifrac validate`` (same case and ``--set``), where a run would take too long;
- ``<!-- case fragment -->``: a ``yaml`` block of some top-level keys, which replace those of
  :data:`FRAGMENT_BASE` before it is validated;
- ``<!-- edit FILE -->``: a ``yaml`` block that a user writes into ``FILE`` of the folder by
  hand (the tutorial's step): merged into it, key by key.
"""

import json
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from perifrac import examples
from perifrac.case import from_mapping, read_yaml
from perifrac.cli import main
from perifrac.errors import CaseError
from perifrac.run import run_case
from perifrac.schema import Case
from tests.conftest import plate_case
from tests.robustness.conftest import SEARCH, notched_bar

ROOT = Path(__file__).resolve().parents[2]
CASE_FILES = (ROOT / "docs" / "case-files.md").read_text()
#: the pages whose code blocks run
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: the languages a block may have: those that run, and ``text`` (output, a layout); a block
#: without a language is text
LANGUAGES = {"python", "sh", "yaml", "text", ""}
_BLOCK = re.compile(
    r"(?:^<!-- (?P<mark>[^\n]*?) -->\n)?^```(?P<lang>\w*)\n(?P<body>.*?)^```$", re.S | re.M
)
#: the case a ``case fragment`` completes: the cantilever, coarse (530 particles), without
#: its probe and comparison (a fragment's body is another shape)
FRAGMENT_BASE = {"probes": [], "compare": []}
#: the comments before a block that the tests read (the module's docstring)
MARKS = ("not run:", "validate only:", "case fragment", "edit ")
#: run-only options dropped where a ``perifrac run`` line is validated, and the values each
#: takes
RUN_OPTIONS = {"--out": 1, "--quiet": 0, "--overwrite": 0, "--force": 0}


@dataclass(frozen=True)
class Block:
    page: str
    line: int
    lang: str
    body: str
    mark: str

    def __str__(self) -> str:
        return f"{self.page}:{self.line} ({self.lang})"


def blocks(page: Path) -> list[Block]:
    """The fenced code blocks of a page, with the comment on the line before each."""
    text = page.read_text()
    return [
        Block(
            page.name,
            text.count("\n", 0, m.start("lang")) + 1,
            m["lang"],
            m["body"],
            m["mark"] or "",
        )
        for m in _BLOCK.finditer(text)
    ]


def _commands(body: str) -> list[list[str]]:
    """The commands of a ``sh`` block, split as the shell does (comments dropped, lines
    joined at a trailing backslash)."""
    return [shlex.split(line, comments=True) for line in body.replace("\\\n", " ").splitlines()
            if shlex.split(line, comments=True)]  # fmt: skip


def _as_validate(argv: list[str]) -> list[str]:
    out, skip = [], 0
    for arg in argv:
        if skip:
            skip -= 1
        elif arg in RUN_OPTIONS:
            skip = RUN_OPTIONS[arg]
        else:
            out.append(arg)
    return ["validate", *out[1:]] if out[:1] == ["run"] else out


def _merge(into: dict, edit: dict) -> dict:
    for key, value in edit.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value
    return into


def _validate(data: dict, path: Path, block: Block, capsys) -> None:
    path.write_text(yaml.safe_dump(data))
    rc = main(["validate", str(path)])
    assert rc == 0, f"{block}: {capsys.readouterr().err}"


def run_block(block: Block, folder: Path, capsys) -> None:
    """Run one block in ``folder`` (the working directory), as the module's docstring says."""
    mark = block.mark
    if block.lang == "python":
        exec(compile(block.body, str(block), "exec"), {"__name__": "__docs__"})
    elif block.lang == "sh":
        for argv in _commands(block.body):
            assert argv[0] == "perifrac", f"{block}: {argv[0]} is no perifrac command"
            args = _as_validate(argv[1:]) if mark.startswith("validate only:") else argv[1:]
            rc = main(args)
            assert rc == 0, f"{block}: {shlex.join(argv)}: {capsys.readouterr().err}"
    elif block.lang == "yaml":
        (folder / "block.yaml").write_text(block.body)
        data = read_yaml(folder / "block.yaml")  # as perifrac reads a case file
        if mark.startswith("edit "):
            target = folder / mark.removeprefix("edit ").strip()
            target.write_text(yaml.safe_dump(_merge(read_yaml(target), data)))
            rc = main(["validate", str(target)])
            assert rc == 0, f"{block}: {capsys.readouterr().err}"
        elif mark == "case fragment":
            base = read_yaml(examples.path("cantilever_elastic")) | FRAGMENT_BASE
            base["discretization"] = {"dx": 0.02}  # 530 particles (1 m x 0.2 m at 20 mm)
            _validate(base | data, folder / "fragment.yaml", block, capsys)
        else:
            _validate(data, folder / "block.yaml", block, capsys)


def run_page(page: Path, folder: Path, monkeypatch, capsys) -> list[Block]:
    """Run every block of a page, top to bottom, in ``folder``; the blocks not run."""
    monkeypatch.chdir(folder)
    (folder / "examples").symlink_to(examples.folder())
    skipped = []
    for block in blocks(page):
        assert block.lang in LANGUAGES, f"{block}: a language the tests do not run"
        assert not block.mark or block.mark.startswith(MARKS), f"{block}: {block.mark}"
        if block.mark.startswith("not run:") or block.lang in ("text", ""):
            skipped.append(block)
            continue
        run_block(block, folder, capsys)
    return skipped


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


@pytest.mark.parametrize("page", [p for p in PAGES if p.name != "tutorial.md"], ids=str)
def test_code_blocks_run(page, tmp_path, monkeypatch, capsys):
    """Each page's code blocks run as written (the tutorial has its own test, below)."""
    skipped = run_page(page, tmp_path, monkeypatch, capsys)
    for block in skipped:  # a block not run says why, in words
        reason = block.mark.removeprefix("not run:").strip()
        assert block.lang in ("text", "") or len(reason.split()) >= 3, block


def test_tutorial_runs_as_written_and_quotes_its_run(tmp_path, monkeypatch, capsys):
    """docs/tutorial.md from an empty folder: copy the SENB, edit it, validate, info, run
    (2800 particles, a critical-load search: about 4 s of this test's 5), read summary.json;
    the critical load the page quotes is the run's."""
    page = ROOT / "docs" / "tutorial.md"
    skipped = run_page(page, tmp_path, monkeypatch, capsys)
    assert [b.mark.split(":")[0] for b in skipped] == ["not run"]  # the calibrated rerun
    summary = json.loads((tmp_path / "runs" / "senb" / "summary.json").read_text())
    for name in ("damage.png", "load_curve.png", "displacement.png", "series.pvd"):
        assert (tmp_path / "runs" / "senb" / name).is_file(), name
    load = summary["critical_load"]
    assert load["unit"] == "kN"
    text = page.read_text()
    for key in ("value", "last_stable", "first_damage"):
        assert f"{load[key]:g} kN" in text, key
    assert f"{load['value']:g} kN {load['failure_rule']}" in text  # the python block's comment


def test_the_python_equivalence_snippet_is_not_pyyaml_s():
    """The snippet once passed ``yaml.safe_load`` output to ``perifrac.Case``, which reads
    ``22.0e9`` as a string (issue 32); it reads the file as perifrac does."""
    (block,) = [b for b in blocks(ROOT / "docs" / "case-files.md") if b.lang == "python"]
    assert "safe_load" not in block.body and "read_yaml" in block.body
    with open(examples.path("cantilever_elastic")) as f:
        assert yaml.safe_load(f)["material"]["youngs_modulus"] == "22.0e9"  # PyYAML's reading


def test_quoted_unknown_key_errors_are_the_real_ones():
    data = plate_case()
    data["solver"]["foo"] = 1
    with pytest.raises(CaseError) as info:
        from_mapping(data)
    assert f"perifrac: error: {info.value}\n" in _section("Error messages")
    data = read_yaml(examples.path("cantilever_elastic"))
    data["material"]["E"] = data["material"].pop("youngs_modulus")
    with pytest.raises(CaseError) as info:
        from_mapping(data)
    assert f"perifrac: error: {info.value}\n" in _section("Error messages")
