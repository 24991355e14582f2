"""Checks of a rendered figure (issue 21), shared by the figure tests and the fast verify's:
its file at a usable size, no raw float of more than 4 significant digits and no issue number
in any text, and a unit on every axis that has a dimension."""

from __future__ import annotations

import re
from pathlib import Path

from perifrac.output import style

#: a number as it may appear in a title: digits with an optional point and exponent
NUMBER = re.compile(r"\d+(?:\.\d+)?(?:e[+-]?\d+)?")
#: the sizes of a usable PNG (pixels): a slide's half width at least, a page at most
MIN_WIDTH, MAX_SIDE = 500, 2000
#: the docs' budget per PNG (issue 21: "keep each under 200 kB")
MAX_BYTES = 200_000


def significant_digits(token: str) -> int:
    """Significant digits of a number token: "1090000.0" -> 8, "2000" -> 1, "0.0125" -> 3."""
    mantissa = token.lower().split("e")[0]
    if "." not in mantissa:
        mantissa = mantissa.rstrip("0") or "0"
    return len(mantissa.replace(".", "").lstrip("0")) or 1


def recording(seen: dict):
    """A stand-in for :func:`perifrac.output.style.save` that records each figure's (path,
    texts, axes labels) in ``seen`` by file name as it saves it."""
    save = style.save

    def record(fig, path):
        from matplotlib.text import Text

        texts = [t.get_text() for t in fig.findobj(match=Text)]
        labels = []
        for ax in fig.axes:
            if hasattr(ax, "_colorbar") or not ax.get_visible():
                continue
            names = [ax.get_xlabel(), ax.get_ylabel()]
            if hasattr(ax, "get_zlabel"):
                names.append(ax.get_zlabel())
            labels.append(names)
        seen[Path(path).name] = (Path(path), texts, labels)
        save(fig, path)

    return record


#: axis labels of dimensionless quantities, which carry no unit
DIMENSIONLESS = re.compile(r"(horizon factor|load factor|m = |ratio|W\b|damage|cells)", re.I)


def check_figures(seen: dict) -> None:
    """:func:`check` on every recorded figure, allowing axes of dimensionless quantities."""
    check(seen, list(seen), dimensionless=DIMENSIONLESS)


def check(seen, field_figures, curve_figures=(), dimensionless=None):
    for name in (*field_figures, *curve_figures):
        assert name in seen, f"{name} not drawn"
        path, texts, labels = seen[name]
        assert path.is_file() and path.stat().st_size < MAX_BYTES, name
        import matplotlib.image

        height, width = matplotlib.image.imread(path).shape[:2]
        assert MIN_WIDTH <= width <= MAX_SIDE and 200 <= height <= MAX_SIDE, (name, width, height)
        for text in texts:
            assert "issue" not in text.lower(), (name, text)
            long = [t for t in NUMBER.findall(text) if significant_digits(t) > 4]
            assert not long, (name, text)
        for names in labels:
            for label in names:
                if dimensionless is not None and (not label or dimensionless.search(label)):
                    continue
                assert re.search(r"\(\w*(m|N|Pa|s|%)\)$", label), (name, label)
    return seen
