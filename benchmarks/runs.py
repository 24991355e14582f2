"""A perifrac case run in a fresh process in a temporary directory, for the benchmarks."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def summary_of(case: Path, sets: list[str], force: bool = False) -> dict:
    """``summary.json`` of ``perifrac run case --quiet`` with each of ``sets`` as a ``--set``
    and VTK and plots off (``--force``: past the resource guard)."""
    with tempfile.TemporaryDirectory() as tmp:
        args = [sys.executable, "-m", "perifrac.cli", "run", str(case), "--quiet", "--out", tmp]
        args += ["--force"] if force else []
        for s in [*sets, "output={vtk: false, plots: false}"]:
            args += ["--set", s]
        subprocess.run(args, check=False, cwd=ROOT, env=dict(os.environ))
        return json.loads((Path(tmp) / "summary.json").read_text())
