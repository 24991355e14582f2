"""The documentation pages, as ``perifrac docs`` prints them, for every install.

The pages are the repository's ``docs/*.md``, its one copy. A wheel ships them as
``perifrac/docs/*.md`` (``setup.py`` copies them into the build, ``MANIFEST.in`` into an
sdist); in a checkout, or an editable install, they are read from ``docs/`` itself.

A topic is a page (``case-files``, its file name without ``.md``), a section of a page
(``case-files#gauges``: the heading's GitHub anchor, or its text) or a section's name alone
(``gauges``, ``load_control``) where one page holds it. A section runs from its heading to the
next heading of its level or above.
"""

from __future__ import annotations

import difflib
import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

from perifrac.errors import CaseError

#: the suffix of a page
SUFFIX = ".md"
#: the page that every error about a case-file key points at
KEYS_PAGE = "case-files"
#: the heading levels a topic may name: ``##`` sections and their ``###`` and ``####`` parts
LEVELS = (2, 3, 4)
#: the width of ``perifrac docs``'s list of sections, characters (README's line length)
WIDTH = 99
_FENCE = re.compile(r"^(```|~~~)")
#: a line that is an HTML comment alone: a note to the tests that run the page's code blocks
#: (``<!-- not run: ... -->``), which a rendered page hides and ``perifrac docs`` drops too
_NOTE = re.compile(r"^<!--.*-->\n", re.M)
_HEADING = re.compile(r"^(#{1,6}) +(.*?) *#* *$")


@dataclass(frozen=True)
class Section:
    """One heading of a page and the lines it spans, ``lines[start:end]``."""

    page: str
    level: int
    title: str
    start: int
    end: int

    @property
    def anchor(self) -> str:
        return anchor(self.title)

    @property
    def topic(self) -> str:
        return f"{self.page}#{self.anchor}"


def anchor(title: str) -> str:
    """A heading's anchor as GitHub makes it: lower case, punctuation dropped (``-`` and
    ``_`` kept), each space a ``-``: ``Overriding keys: `--set key.path=value``` is
    ``overriding-keys---set-keypathvalue``."""
    kept = re.sub(r"[^\w\- ]", "", title.lower())
    return kept.replace(" ", "-")


def folder() -> Path:
    """Where the pages are: the installed package's ``perifrac/docs``, else a checkout's
    ``docs/``.

    Raises
    ------
    CaseError
        When neither holds a page (an install from a build that skipped ``setup.py``).
    """
    here = Path(__file__).resolve().parent
    for candidate in (here / "docs", here.parents[1] / "docs"):
        if (candidate / f"{KEYS_PAGE}{SUFFIX}").is_file():
            return candidate
    raise CaseError(
        "docs",
        str(here / "docs"),
        "holds no pages: this install was built without them (pip install perifrac ships them)",
    )


def pages() -> list[str]:
    """The pages' names, sorted."""
    return sorted(p.name.removesuffix(SUFFIX) for p in folder().glob(f"*{SUFFIX}"))


def text(page: str) -> str:
    """A page's whole text, as it reads rendered: without the lines of HTML comments."""
    return _NOTE.sub("", (folder() / f"{page}{SUFFIX}").read_text(encoding="utf-8"))


def sections(page: str) -> list[Section]:
    """The headings of a page at :data:`LEVELS`, in order (those inside code blocks are
    code: a YAML comment is no heading)."""
    lines = text(page).splitlines()
    heads: list[tuple[int, int, str]] = []  # line, level, title
    fenced = False
    for i, line in enumerate(lines):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else _HEADING.match(line)
        if m:
            heads.append((i, len(m.group(1)), m.group(2)))
    out = []
    for k, (i, level, title) in enumerate(heads):
        if level not in LEVELS:
            continue
        end = next((j for j, lv, _ in heads[k + 1 :] if lv <= level), len(lines))
        out.append(Section(page, level, title, i, end))
    return out


def _page_name(name: str) -> str:
    """``docs/case-files.md`` and ``case-files.md`` are ``case-files``, as the old error
    lines and the repository's links name them."""
    return name.removeprefix("docs/").removesuffix(SUFFIX)


def _matches(section: Section, name: str) -> bool:
    """Whether ``name`` names the section: its anchor, its heading's text (any case), or the
    last part of a dotted heading (``load_control`` for ``solver.load_control``, ``cracks``
    for ``geometry.cracks[]``)."""
    name = name.strip()
    title = section.title.lower()
    last = title.rpartition(".")[2].removesuffix("[]") if "." in title else None
    return anchor(name) == section.anchor or name.lower() in (title, last)


def lookup(topic: str) -> str:
    """The text of a topic: a page, ``page#section`` or a section's name.

    Raises
    ------
    CaseError
        When no page or section has that name, or several pages have the section (the
        line names them).
    """
    known = pages()
    page, _, part = topic.strip().partition("#")
    page = _page_name(page)
    if page in known and not part:
        return text(page)
    if page in known:
        found = [s for s in sections(page) if _matches(s, part)]
    else:
        part = topic.strip()
        found = [s for p in known for s in sections(p) if _matches(s, part)]
    if len({s.page for s in found}) > 1:
        where = ", ".join(s.topic for s in found)
        raise CaseError("TOPIC", topic, f"is a section of several pages: give one of {where}")
    if not found:
        topics = known + [s.topic for p in known for s in sections(p)]
        names = topics + [s.anchor for p in known for s in sections(p)]
        close = difflib.get_close_matches(topic.strip().lower(), names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise CaseError(
            "TOPIC",
            topic,
            f"must be a page ({', '.join(known)}) or a section of one; `perifrac docs` "
            f"lists them{hint}",
        )
    lines = text(found[0].page).splitlines()
    return "\n".join(lines[found[0].start : found[0].end]).rstrip() + "\n"


def listing() -> str:
    """What ``perifrac docs`` prints: each page, its title, and its ``##`` sections."""
    out = [
        f"perifrac docs TOPIC prints a page, or a section: PAGE#SECTION, or a SECTION that one "
        f"page has (pages in {folder()})",
        "",
    ]
    for page in pages():
        first = text(page).splitlines()[:1]
        title = first[0].lstrip("# ").strip() if first else ""
        out.append(f"{page}: {title}")
        names = ", ".join(s.anchor for s in sections(page) if s.level == LEVELS[0])
        if names:
            out += textwrap.wrap(
                names, WIDTH, initial_indent="  ", subsequent_indent="  ", break_on_hyphens=False
            )
    return "\n".join(out)
