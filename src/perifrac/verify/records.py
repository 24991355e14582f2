"""One verified quantity: ours beside the paper's value and an independent reference."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass


@dataclass
class Record:
    """A row of ``verify.json`` and of the table in ``REPORT.md``.

    ``reference`` is the independent value (FEM, a closed form) that ``rel_error`` is taken
    against; ``paper`` is the number the paper reports. Either may be None where none exists.
    Where the paper states something without a number (where damage starts, that a crack runs
    straight), ``paper`` is None and ``paper_statement`` says it in words.
    """

    case: str
    quantity: str
    ours: float | None
    paper: float | None
    reference: float | None
    reference_source: str | None
    dx: float
    solver: str
    wall_time_s: float
    unit: str = ""
    note: str = ""
    paper_statement: str = ""

    @property
    def rel_error(self) -> float | None:
        """ours / reference - 1: positive when ours is larger in magnitude; None without both
        (or with reference 0)."""
        if self.ours is None or self.reference is None or self.reference == 0.0:
            return None
        if not (math.isfinite(self.ours) and math.isfinite(self.reference)):
            return None
        return self.ours / self.reference - 1.0

    @property
    def abs_error(self) -> float | None:
        """ours - reference (angles and positions, where a relative error means nothing)."""
        if self.ours is None or self.reference is None:
            return None
        return self.ours - self.reference

    @property
    def paper_error(self) -> float | None:
        """ours / paper - 1, or None."""
        if self.ours is None or self.paper is None or self.paper == 0.0:
            return None
        return self.ours / self.paper - 1.0

    def as_dict(self) -> dict:
        d = asdict(self)
        d["rel_error"] = self.rel_error
        d["abs_error"] = self.abs_error
        d["paper_rel_error"] = self.paper_error
        return d
