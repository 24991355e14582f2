"""The README: its code blocks run (tests/unit/test_docs.py runs every page's, the README's
among them); its documentation list names every page, and its command synopsis every
subcommand."""

import re
from pathlib import Path

from perifrac.cli import _parser

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def test_readme_python_block_is_run_by_the_docs_test():
    from tests.unit.test_docs import PAGES, blocks

    assert ROOT / "README.md" in PAGES
    assert [b.lang for b in blocks(ROOT / "README.md") if not b.mark].count("python") == 1


def test_documentation_list_names_every_page():
    listed = README[README.index("## Documentation") :].split("\n## ")[0]
    named = set(re.findall(r"^- `docs/([\w-]+)\.md`", listed, flags=re.M))
    assert named == {p.stem for p in (ROOT / "docs").glob("*.md")}


def test_command_synopsis_names_every_subcommand():
    (sub,) = [a for a in _parser()._actions if a.dest == "command"]
    synopsis = README[README.index("## Command line") :].split("```")[1]
    listed = set(re.findall(r"^perifrac (\w+)", synopsis, flags=re.M))
    assert listed == set(sub.choices)
