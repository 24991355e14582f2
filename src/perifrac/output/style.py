"""The look of every perifrac figure: colormaps, SI labels, number formats, panel grids, saving.

Run plots (:mod:`perifrac.output.plots`) and verify's figures (:mod:`perifrac.verify.figures`)
take all of it from here, so that a run's PNG and the report's read alike:

- fields on ``viridis`` (perceptually uniform, readable in grey and by most colour-blind
  readers); damage on :func:`damage_cmap`, white at zero, so undamaged material is paper;
- quantities in SI units with an engineering prefix (:func:`si`, :func:`axis_unit`):
  "1.09 MPa", "x (mm)", never "1090000.0 Pa";
- panel grids sized to the panel count (:func:`panel_grid`), compared panels on one colour
  scale (the callers pass one norm);
- PNGs at :data:`DPI`, written atomically (:func:`save`).

matplotlib is imported inside the functions (:func:`pyplot`), with the Agg backend.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from perifrac.output.rundir import write_file

#: colormap of a field (displacement, stress): perceptually uniform (matplotlib's viridis)
FIELD_CMAP = "viridis"
#: resolution of every PNG: a 6.4 in wide figure is 700 px, enough for a slide, and a
#: report's PNG stays near 100 kB
DPI = 110
#: font sizes (pt): panel titles, tick labels, the figure's title
TITLE_SIZE = 9
TICK_SIZE = 7
SUPTITLE_SIZE = 10
#: significant digits of a number in a title or legend (1.09 MPa, 23.8 um)
DIGITS = 3
#: engineering prefixes by power of ten (SI brochure, 9th ed., Table 7); "u" for micro keeps
#: labels ASCII
PREFIXES = {-9: "n", -6: "u", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}
#: widest panel of a grid, and the most columns one figure gets (inches; a slide is ~13 in)
PANEL_WIDTH = 4.2
MAX_COLUMNS = 4
#: what an empty cell of a panel grid costs, against log(shape / 3:2): half a factor e off the
#: page's shape (a judgement: one blank cell beats a 5 x 1 column of square panels)
EMPTY_COST = 0.5


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (imported here, lazily)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path) -> None:
    """Write ``fig`` as a PNG at :data:`DPI`, atomically and never through a symlink, and
    close it."""
    plt = pyplot()
    try:
        write_file(path, lambda f: fig.savefig(f, format="png", dpi=DPI))
    finally:
        plt.close(fig)


def damage_cmap():
    """The damage colormap: white at 0, through orange and red to near-black at 1 (matplotlib's
    ``inferno_r`` above its pale end, blended to white at zero), monotonic in lightness."""
    from matplotlib.colors import LinearSegmentedColormap, to_rgb

    plt = pyplot()
    inferno = plt.get_cmap("inferno_r")
    # the blend: white at 0, inferno_r from 0.15 on (its first 15 % is pale yellow, too close
    # to white to read a faint band)
    nodes = [(0.0, to_rgb("white"))] + [
        (t, inferno(0.15 + 0.85 * t)[:3]) for t in np.linspace(0.08, 1.0, 12)
    ]
    return LinearSegmentedColormap.from_list("perifrac_damage", nodes)


def prefix(value: float) -> tuple[float, str]:
    """The engineering prefix for ``value``: (factor to multiply by, prefix), 1.09e6 ->
    (1e-6, "M"); 0 and non-finite values get no prefix."""
    if not np.isfinite(value) or value == 0.0:
        return 1.0, ""
    power = 3 * math.floor(math.log10(abs(value)) / 3)
    power = min(max(power, min(PREFIXES)), max(PREFIXES))
    return 10.0**-power, PREFIXES[power]


def number(value: float, digits: int = DIGITS) -> str:
    """``value`` at ``digits`` significant digits, without an exponent below 10^6:
    0.0123 -> "0.0123", 2000.0 -> "2000", 1090000.0 -> "1.09e+06"."""
    return f"{float(f'{value:.{digits}g}'):g}"


def si(value: float | None, unit: str, digits: int = DIGITS, fixed: str | None = None) -> str:
    """``value`` with an engineering prefix on ``unit``: si(1.09e6, "Pa") -> "1.09 MPa",
    si(-2.376e-5, "m") -> "-23.8 um"; None or NaN -> "n/a". A unit of "1" (dimensionless)
    or "" takes no prefix. ``fixed`` names the prefix instead, so that compared numbers
    share one: si(0.76e6, "Pa", fixed="M") -> "0.76 MPa"."""
    if value is None or not np.isfinite(value):
        return "n/a"
    if unit in ("", "1"):
        return number(value, digits)
    if fixed is not None:
        power = {p: k for k, p in PREFIXES.items()}[fixed]
        return f"{number(value * 10.0**-power, digits)} {fixed}{unit}"
    factor, p = prefix(value)
    return f"{number(value * factor, digits)} {p}{unit}"


def axis_unit(values: np.ndarray, unit: str) -> tuple[float, str]:
    """The factor and prefixed unit for an axis or colour bar that spans ``values``: by their
    largest magnitude (displacements of 2e-5 m -> (1e6, "um"))."""
    values = np.asarray(values, dtype=float)
    finite = np.abs(values[np.isfinite(values)])
    top = float(finite.max()) if finite.size else 0.0
    if unit in ("", "1"):
        return 1.0, unit
    factor, p = prefix(top)
    return factor, p + unit


def run_label(name: str, dx: float, m: float) -> str:
    """What names a run in a title: its case name, grid spacing and horizon factor."""
    return f"{name}, dx = {si(dx, 'm')}, m = {number(m)}"


def panel_grid(n: int, aspect: float) -> tuple[int, int]:
    """Rows and columns for ``n`` panels of height/width ``aspect``: no more than
    :data:`MAX_COLUMNS` columns, the layout nearest a 3:2 landscape page, each empty cell
    counted as :data:`EMPTY_COST` of that distance (5 wide panels: 5 x 1; 5 square ones:
    2 x 3; never 2 x 4 with three blank)."""
    best = None
    for ncol in range(1, min(n, MAX_COLUMNS) + 1):
        nrow = -(-n // ncol)
        empty = nrow * ncol - n
        cost = EMPTY_COST * empty + abs(math.log((nrow * aspect) / ncol / (2.0 / 3.0)))
        if best is None or cost < best[0]:
            best = (cost, (nrow, ncol))
    return best[1]


def panel_size(aspect: float, ncol: int) -> tuple[float, float]:
    """Width and height (inches) of one panel of height/width ``aspect`` in a grid of
    ``ncol`` columns: a single column gets a wider panel."""
    width = PANEL_WIDTH * (1.6 if ncol == 1 else 1.0)
    return width, max(1.0, width * aspect)


def tidy(ax) -> None:
    """Small ticks and a light grid-free frame on a field panel."""
    ax.tick_params(labelsize=TICK_SIZE)
