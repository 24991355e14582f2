"""``perifrac verify``: the paper's section 4 examples, rerun and set beside FEM, the closed
forms (Eq. 26, 27, 30, 31) and the paper's own numbers.

Writes ``verify.json`` (one record per quantity), ``REPORT.md`` and the PNG figures that
reproduce the paper's Figs. 5, 6, 8, 9, 10, 11, 13, 14 and 15.
"""

from __future__ import annotations

from perifrac.verify.runner import CASES, run_verify

__all__ = ["CASES", "run_verify"]
