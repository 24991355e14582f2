"""What every study gets: the example case files, the resolution, run and figure folders."""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np

from perifrac import examples
from perifrac.case import from_mapping, read_yaml, resolve_files
from perifrac.errors import CaseError
from perifrac.output.rundir import RunDir, write_file
from perifrac.output.writers import jsonable
from perifrac.run import RunResult, run_case
from perifrac.schema import Case
from perifrac.solvers.state import State, kept_arrays, kept_scalars, put_kept


def _assign(data: dict, key: str, value) -> None:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


@dataclass
class Context:
    """The run of one ``perifrac verify``: fast or full, and where its outputs go.

    ``folder`` is ``out`` claimed by :func:`perifrac.verify.runner.run_verify` (its manifest
    names every figure and state written); without it (a study run on its own) the files are
    written into ``out`` as they are.
    """

    out: Path
    fast: bool
    quiet: bool = True
    reuse: bool = False
    dx: float | None = None
    timings: dict[str, float] = field(default_factory=dict)
    folder: RunDir | None = None

    def resolution(self, fast: float, full: float) -> float:
        """A study's grid spacing, m: ``fast`` or ``full`` by mode, unless ``--dx`` set one."""
        if self.dx is not None:
            return self.dx
        return fast if self.fast else full

    @property
    def figures(self) -> Path:
        if self.folder is not None:
            return self.folder.subdir("figures")
        path = self.out / "figures"
        path.mkdir(parents=True, exist_ok=True)
        return path

    def figure(self, name: str) -> Path:
        """The path of the figure ``name`` (a PNG) in ``out/figures``, named in the folder's
        manifest."""
        folder = self.figures
        return folder / name if self.folder is None else self.folder.path(f"figures/{name}")

    def case(self, name: str, changes: dict | None = None) -> Case:
        """The example ``name`` with dotted-key ``changes`` (e.g. {"discretization.dx": 0.01});
        in fast mode with ``output.plots`` off."""
        path = examples.path(name)
        data = read_yaml(path)  # package data (perifrac.examples)
        resolve_files(data, path.parent)  # its files (a mesh, a reference curve) beside it
        if self.fast:  # no PNGs of each run, about half the time: the report draws its own
            _assign(data, "output.plots", False)
        for key, value in (changes or {}).items():
            _assign(data, key, value)
        return from_mapping(data)

    def run(self, case: Case, tag: str) -> tuple[RunResult, float]:
        """Run a case into ``out/runs/tag``; returns the result and its wall time (s).

        The final state (displacements, bond states,
        counters) is kept in
        ``out/states/tag.npz``. With ``reuse``, a completed run of the same case already in
        that folder is read back instead, its state from that file: an interrupted verify goes
        on where it stopped.
        """
        run_dir = self.out / "runs" / tag
        saved = self.states / f"{tag}.npz"
        if self.folder is not None:
            self.folder.subdir("runs")
            saved = self.folder.path(f"states/{tag}.npz")
        if self.reuse:
            earlier = _completed(run_dir, saved, case)
            if earlier is not None:
                self.timings[tag] = earlier[1]
                return earlier
        saved.unlink(missing_ok=True)  # verify's own file, of an earlier run of this tag
        t0 = time.perf_counter()
        result = run_case(case, run_dir, quiet=self.quiet, overwrite=True)
        wall = time.perf_counter() - t0
        self.timings[tag] = wall
        save_state(saved, case, result.state)
        return result, wall

    @property
    def states(self) -> Path:
        """``out/states``: the final state of each run, for ``reuse``."""
        if self.folder is not None:
            return self.folder.subdir("states")
        path = self.out / "states"
        if path.is_symlink():
            raise CaseError("--out", str(path), "must be a folder of its own, not a symlink")
        path.mkdir(parents=True, exist_ok=True)
        return path


def _case_key(case: Case) -> str:
    """A hash of the resolved case: a saved state is read back for this case only."""
    text = json.dumps(case.model_dump(), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def save_state(path: Path, case: Case, state: State) -> None:
    """Write ``state`` (the kept fields of its dataclass, as a checkpoint holds them:
    :func:`perifrac.solvers.state.kept_arrays`) and the case's hash to ``path`` (.npz),
    through a new temporary file beside it (:func:`perifrac.output.rundir.write_file`: never
    through a symlink)."""
    meta = jsonable(
        {"case": _case_key(case), "dt": state.dt, **kept_scalars(state)}, finite_only=False
    )
    arrays = kept_arrays(state)
    write_file(path, lambda f: np.savez(f, meta=np.array(json.dumps(meta)), **arrays))


def load_state(path: Path, case: Case, model) -> State | None:
    """The state ``save_state`` wrote for ``case``, or None when the file is missing, is of
    another case, or does not fit ``model`` (shapes, dtypes)."""
    from perifrac.solvers.registry import solver_class

    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k != "meta"}
    except (OSError, ValueError, KeyError):
        return None
    if meta.get("case") != _case_key(case):
        return None
    state = solver_class(case.solver).init(model, meta["dt"])
    for key, target in kept_arrays(state).items():
        value = arrays.get(key)
        if value is None or value.shape != target.shape or value.dtype != target.dtype:
            return None
    try:
        put_kept(state, arrays, meta)
    except KeyError:
        return None
    return state


def _completed(run_dir: Path, saved: Path, case: Case) -> tuple[RunResult, float] | None:
    """The run in ``run_dir`` if it completed the same ``case`` and its final state was saved
    to ``saved``, with its wall time (s)."""
    from perifrac.build import build_model

    try:
        done = summary(run_dir)
        same = read_yaml(run_dir / "case.yaml") == case.model_dump(exclude_defaults=True)
    except (OSError, ValueError):
        return None
    if not same or done.get("status") != "completed" or not saved.is_file():
        return None
    model = build_model(case)
    state = load_state(saved, case, model)
    if state is None:
        return None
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
