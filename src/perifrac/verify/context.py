"""What every study gets: the example case files, the resolution, run and figure folders."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np

from perifrac import examples
from perifrac.case import from_mapping, read_yaml
from perifrac.run import RunResult, run_case
from perifrac.schema import Case


def _assign(data: dict, key: str, value) -> None:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


@dataclass
class Context:
    """The run of one ``perifrac verify``: fast or full, and where its outputs go."""

    out: Path
    fast: bool
    quiet: bool = True
    reuse: bool = False
    dx: float | None = None
    timings: dict[str, float] = field(default_factory=dict)

    def resolution(self, fast: float, full: float) -> float:
        """A study's grid spacing, m: ``fast`` or ``full`` by mode, unless ``--dx`` set one."""
        if self.dx is not None:
            return self.dx
        return fast if self.fast else full

    @property
    def figures(self) -> Path:
        path = self.out / "figures"
        path.mkdir(parents=True, exist_ok=True)
        return path

    def case(self, name: str, changes: dict | None = None) -> Case:
        """The example ``name`` with dotted-key ``changes`` (e.g. {"discretization.dx": 0.01})."""
        data = read_yaml(examples.path(name))  # package data (perifrac.examples)
        for key, value in (changes or {}).items():
            _assign(data, key, value)
        return from_mapping(data)

    def run(self, case: Case, tag: str) -> tuple[RunResult, float]:
        """Run a case into ``out/runs/tag``; returns the result and its wall time (s).

        With ``reuse``, a completed run of the same case already in that folder is read back
        instead (its final frame holds the final displacements): an interrupted verify goes on
        where it stopped.
        """
        run_dir = self.out / "runs" / tag
        if self.reuse:
            earlier = _completed(run_dir, case)
            if earlier is not None:
                self.timings[tag] = earlier[1]
                return earlier
        t0 = time.perf_counter()
        result = run_case(case, run_dir, quiet=self.quiet, overwrite=True)
        wall = time.perf_counter() - t0
        self.timings[tag] = wall
        return result, wall


def _completed(run_dir: Path, case: Case) -> tuple[RunResult, float] | None:
    """The run in ``run_dir`` if it completed the same ``case``, with its wall time (s)."""
    from perifrac.model import build_model
    from perifrac.solvers.state import initial_state

    try:
        done = summary(run_dir)
        same = read_yaml(run_dir / "case.yaml") == case.model_dump(exclude_defaults=True)
    except (OSError, ValueError):
        return None
    if not same or done.get("status") != "completed":
        return None
    model = build_model(case)
    state = initial_state(model, done["dt"])
    last = read_frames(run_dir)[-1][2]
    state.u[:] = np.asarray(last["displacement"])[:, : model.dim]
    state.step, state.load_factor = done["steps"], done["load_factor"]
    return RunResult(done, model, state, run_dir, read_history(run_dir)), done["wall_time_s"]


def read_frames(run_dir: Path) -> list[tuple[float, np.ndarray, dict[str, np.ndarray]]]:
    """The VTK frames of a run: (time, points (n, d), point data), in time order."""
    import xml.etree.ElementTree as ET

    frames = []
    for ds in ET.parse(run_dir / "series.pvd").getroot().iter("DataSet"):
        mesh = meshio.read(run_dir / ds.get("file"))
        frames.append((float(ds.get("timestep")), mesh.points, mesh.point_data))
    return frames


def read_history(run_dir: Path) -> dict[str, np.ndarray]:
    """history.csv as columns."""
    import csv

    with open(run_dir / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def summary(run_dir: Path) -> dict:
    return json.loads((run_dir / "summary.json").read_text())
