"""A run's history: one row of readings per sample (``history.csv``), kept on disk while the
run goes on.

``history.csv`` grows by appending the rows not yet on disk (:meth:`History.flush`), never by
rewriting the whole file, so that a long run's streaming and checkpoints cost what the new rows
cost. A checkpoint records how much of the file it stands for (:meth:`History.record`: rows,
bytes and their sha256); a resume reads those rows back (:func:`read_history`) and the first
flush after it cuts what a killed run wrote past them.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from perifrac.contact import Contact, platen_rows
from perifrac.contact import columns as impactor_columns
from perifrac.errors import CaseError
from perifrac.gauges import Gauges
from perifrac.gauges import columns as gauge_columns
from perifrac.geometry.lattice import integrate
from perifrac.loading import (
    drive_force,
    drive_top,
    load_reference,
    platen_drive,
    platen_drive_force,
)
from perifrac.output import writers
from perifrac.output.rundir import NotRegularFile, open_regular, write_at
from perifrac.run.observables import COMPONENTS, probes, reactions, total_load
from perifrac.solvers.forcing import (
    count_broken,
    current_force,
    dissipated_energy,
    softening_count,
)
from perifrac.solvers.registry import solver_class

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.output.rundir import RunDir
    from perifrac.solvers.state import State

#: shortest wall time between two updates of history.csv and series.pvd during a run, s
STREAM_EVERY = 2.0
#: the file of the history rows, in the run directory
HISTORY = "history.csv"


@dataclass
class HistoryFile:
    """How much of the history is on disk in ``history.csv``: its first ``rows`` rows, in
    ``size`` bytes (header included) whose running sha256 is ``sha``."""

    rows: int = 0
    size: int = 0
    sha: hashlib._Hash = field(default_factory=hashlib.sha256)

    def add(self, rows: int, data: bytes) -> None:
        """``data`` appended, holding the lines of rows up to ``rows``."""
        self.rows = rows
        self.size += len(data)
        self.sha.update(data)

    def record(self) -> dict:
        """What a checkpoint keeps of it: ``{"rows", "bytes", "sha256"}``."""
        return {"rows": self.rows, "bytes": self.size, "sha256": self.sha.hexdigest()}


def _refuse(key: str, value, why: str) -> CaseError:
    return CaseError(f"checkpoint.meta.history{key}", value, why)


def read_history(run_dir: Path, record: object) -> tuple[list[dict], HistoryFile]:
    """The rows a checkpoint's ``record`` (:meth:`HistoryFile.record`) stands for, read back
    from ``run_dir/history.csv`` to the same values and bits, and the file's state after them.

    Raises
    ------
    CaseError
        In one line, when the record is malformed, or the file is shorter than it, holds
        other bytes (sha256) or another number of rows.
    """
    keys = ("rows", "bytes", "sha256")

    def count(v) -> bool:
        return isinstance(v, int) and not isinstance(v, bool) and v >= 0

    if (
        not isinstance(record, dict)
        or set(record) != set(keys)
        or not (count(record["rows"]) and count(record["bytes"]))
        or not isinstance(record["sha256"], str)
    ):
        raise _refuse("", record, f"must be {{{', '.join(keys)}}} of the rows in {HISTORY}")
    n, size = record["rows"], record["bytes"]
    if n == 0:
        # every run samples its initial state before its first checkpoint
        raise _refuse(".rows", n, "must be at least 1: the initial state's row comes first")
    path = Path(run_dir) / HISTORY
    try:
        f, info = open_regular(path)
    except NotRegularFile:
        raise _refuse(".bytes", size, f"{path} is not a regular file") from None
    except OSError as exc:
        raise _refuse(".bytes", size, f"{path} cannot be read ({exc.strerror})") from None
    with f:
        if info.st_size < size:
            raise _refuse(
                ".bytes", size, f"{path} holds {info.st_size} bytes, fewer than the checkpoint's"
            )
        data = f.read(size)
    sha = hashlib.sha256(data)
    if sha.hexdigest() != record["sha256"]:
        raise _refuse(
            ".sha256",
            record["sha256"],
            f"must be the sha256 of the first {size} bytes of {path}: the file changed since "
            "the checkpoint",
        )
    lines = list(csv.reader(io.StringIO(data.decode("utf-8", "replace"), newline="")))
    width = len(lines[0]) if lines else 0
    if len(lines) != n + 1 or any(len(line) != width for line in lines):
        rows = max(len(lines) - 1, 0)
        raise _refuse(".rows", n, f"must be the {rows} rows in the first {size} bytes of {path}")
    try:
        rows = [dict(zip(lines[0], map(_value, line), strict=True)) for line in lines[1:]]
    except ValueError as exc:
        why = f"{path} holds a value that is not a number ({str(exc)[:80]})"
        raise _refuse("", record, why) from None
    return rows, HistoryFile(n, size, sha)


def _value(text: str) -> int | float | None:
    """A history.csv field as :func:`writers.history_bytes` wrote it: empty for None, an
    int's digits, or a float's ``repr``, which always holds a ``.``, an ``e`` or an ``n``
    (``nan``, ``inf``)."""
    if not text:
        return None
    if "." in text or "e" in text or "n" in text:
        return float(text)
    if not text.lstrip("-").isascii() or not text.lstrip("-").isdigit():
        raise ValueError(f"{text[:20]!r} is no number perifrac wrote")
    return int(text)


def history_columns(rows: list[dict]) -> dict[str, np.ndarray]:
    """History rows as columns, named by the first row as in ``history.csv``; a value a row
    lacks is NaN."""
    if not rows:
        return {}
    return {key: np.asarray([row.get(key, math.nan) for row in rows]) for key in rows[0]}


def column_names(model: Model) -> list[str]:
    """The columns of the model's ``history.csv``, in the order :meth:`History.add` writes
    them."""
    comps = COMPONENTS[: model.dim]
    names = ["step", "time", "load_factor", "load"]
    names += [f"applied_load_{c}" for c in comps]
    names += ["residual", "broken_bonds", "max_damage", "strain_energy", "kinetic_energy"]
    names += softening_columns(model)
    names += work_columns(model)
    names += drive_columns(model)
    names += [f"{p}_u{c}" for p in model.probes for c in comps]
    names += [f"reaction_{s}_{c}" for s in model.conditions.supports for c in comps]
    names += [col for g in model.settings.gauges for col in gauge_columns(g, model.dim)]
    return names + [
        col for s in model.settings.impactors for col in impactor_columns(s, model.dim)
    ]


def softening_columns(model: Model) -> list[str]:
    """The columns of a damage model with partial damage (a softening law): the bonds
    softening, and the energy dissipated where the material is pairwise."""
    damage = model.material.damage
    if getattr(damage, "bond_damage", None) is None:
        return []
    names = ["softening_bonds"]
    if getattr(model.material, "bond_moduli", None) is not None:
        names.append("dissipated_energy")
    return names


def drive_columns(model: Model) -> list[str]:
    """``drive_force`` (N) where lambda scales a prescribed displacement: the force of the
    drive along it (:func:`perifrac.loading.drive_force`, positive where the body resists),
    which a displacement-controlled test reports as its load (collective); or, where a
    platen is a quasi-static run's only drive, its force along its motion
    (:func:`perifrac.loading.platen_drive`)."""
    driven = drive_top(model) > 0.0 or platen_drive(model) is not None
    return ["drive_force"] if driven else []


def work_columns(model: Model) -> list[str]:
    """``external_work`` (J) where the loads follow a path (``solver.control``): the work of
    the external forces along it, summed by :func:`perifrac.loading.gauge_following`."""
    return ["external_work"] if getattr(model.settings.solver, "control", None) else []


class History:
    """The rows of ``history.csv``: step, time, loads, residual, broken bonds, damage,
    energies, the probes' displacements, the supports' reactions, the gauges
    (:mod:`perifrac.gauges`) and the impactors (:mod:`perifrac.contact`)."""

    def __init__(self, model: Model):
        self.model = model
        self.rows: list[dict] = []
        self.last_tick = 0  # the step of the last row ``output.history_every`` asked for
        self.load_ref, self.load_unit = load_reference(model)
        self.gauges = Gauges(model)
        self.softening = softening_columns(model)
        self.drive = bool(drive_columns(model))
        self.contact = Contact(model, short_range=False) if model.settings.impactors else None
        self.platen = platen_drive(model)  # the impactor that is the only drive, or None
        self._streamed = -math.inf
        #: what of ``rows`` is on disk (rank 0 writes it)
        self.file = HistoryFile()

    def due(self, state: State) -> bool:
        """Whether ``output.history_every`` asks for a row at this step (and if so, it is
        counted as taken)."""
        every = self.model.settings.output.history_every
        if every and state.step - self.last_tick >= every:
            self.last_tick = state.step
            return True
        return False

    def add(self, state: State, dmg: np.ndarray) -> None:
        """A row for ``state``, whose damage field is ``dmg`` (collective)."""
        m = self.model
        row = {
            "step": state.step,
            "time": state.time,
            "load_factor": state.load_factor,
            "load": state.load_factor * self.load_ref,
        }
        load = state.load_factor * total_load(m)
        for a in range(m.dim):
            row[f"applied_load_{COMPONENTS[a]}"] = float(load[a])
        row["residual"] = state.extra.get("residual", math.nan)
        row["broken_bonds"] = count_broken(m, state)
        row["max_damage"] = m.comm.max(float(dmg.max()) if dmg.size else 0.0)
        w = np.empty(m.n)
        m.material.strain_energy_density(
            m.lattice.points, state.u, m.bonds.arrays, state.bond_state, w, state.history
        )
        v = state.velocity[: m.n_owned]
        if m.lattice.volumes is None:  # a lattice: sums times V, their bits kept
            row["strain_energy"] = m.comm.sum(float(w.sum() * m.volume))
            row["kinetic_energy"] = m.comm.sum(float(0.5 * m.density * m.volume * np.sum(v * v)))
        else:
            row["strain_energy"] = m.comm.sum(float(integrate(w[: m.n_owned], m.weights)))
            vv = np.sum(v * v, axis=1)
            row["kinetic_energy"] = m.comm.sum(float(0.5 * m.density * integrate(vv, m.weights)))
        for name in self.softening:
            if name == "softening_bonds":
                row[name] = softening_count(m, state)
            else:
                row[name] = dissipated_energy(m, state)
        for name in work_columns(m):
            row[name] = state.extra.get("external_work", 0.0)
        force = current_force(m, state)
        if self.drive and self.platen is None:
            row["drive_force"] = drive_force(m, state, force)
        for name, comps in probes(m, state.u).items():
            for comp, val in comps.items():
                row[f"{name}_{comp}"] = val
        for name, r in reactions(m, state, force).items():
            for a in range(m.dim):
                row[f"reaction_{name}_{COMPONENTS[a]}"] = float(r[a])
        row.update(self.gauges.read(state.u, force, dmg))
        if self.contact is not None:
            row.update(self._impactors(state, row))
        self.rows.append(row)

    def _impactors(self, state: State, row: dict) -> dict[str, float]:
        """Each indenter's columns at the state: position, velocity, the force on it at the
        state's u and position (collective), and the work done; under a quasi-static solver
        the platens' rows at the load factor (:func:`perifrac.contact.platen_rows`), and
        ``row``'s ``drive_force`` the driving platen's (:func:`~perifrac.loading.platen_drive`)."""
        m = self.model
        d = m.dim
        rows = getattr(state, "impactors", None)
        if rows is None:  # a quasi-static state: the platens where the load factor puts them
            period = solver_class(m.settings.solver).pseudo_period
            rows = platen_rows(m.settings.impactors, d, state.load_factor, period)
        forces = self.contact.forces(state.u, rows)
        if self.platen is not None:
            row["drive_force"] = platen_drive_force(m, forces)
        out = {}
        for k, spec in enumerate(self.model.settings.impactors):
            values = [*rows[k, : 2 * d], *forces[k], rows[k, 2 * d]]
            out.update(zip(impactor_columns(spec, d), map(float, values), strict=True))
        return out

    def stream(
        self, run_dir: RunDir | None, frames: list[tuple[float, str]], now: bool = False
    ) -> None:
        """Bring ``history.csv`` (:meth:`flush`) and ``series.pvd`` (of ``frames``, an
        atomic rewrite) up to date on disk while the run goes on, at most every
        :data:`STREAM_EVERY` seconds unless ``now`` (rank 0), so a running job can be
        watched."""
        if run_dir is None or self.model.comm.rank != 0:
            return
        clock = time.monotonic()
        if not now and clock - self._streamed < STREAM_EVERY:
            return
        self._streamed = clock
        self.flush(run_dir)
        if frames:
            writers.write_pvd(run_dir.path("series.pvd"), frames)

    def flush(self, run_dir: RunDir) -> None:
        """Append the rows not yet in ``history.csv`` to it (rank 0), cutting whatever the
        file holds past the rows already written (a killed run's rows past its checkpoint);
        a file shorter than those is written anew."""
        if not self.rows or (self.file.rows == len(self.rows) and self.file.size):
            return
        path = run_dir.path(HISTORY)
        fields = list(self.rows[0])
        start = self.file.rows
        data = writers.history_bytes(self.rows[start:], fields, header=start == 0)
        grown = HistoryFile(self.file.rows, self.file.size, self.file.sha.copy())
        grown.add(len(self.rows), data)
        if not write_at(path, data, self.file.size, _fingerprint(grown)):
            data = writers.history_bytes(self.rows, fields)
            grown = HistoryFile()
            grown.add(len(self.rows), data)
            write_at(path, data, 0, _fingerprint(grown))
        self.file = grown

    def record(self, run_dir: RunDir) -> dict:
        """What a checkpoint keeps of the history (:meth:`HistoryFile.record`), once
        ``history.csv`` holds every row (collective: rank 0 writes the file and tells the
        others)."""
        comm = self.model.comm
        if comm.rank == 0:
            self.flush(run_dir)
        return comm.bcast(self.file.record() if comm.rank == 0 else None)


def _fingerprint(file: HistoryFile) -> dict:
    """The run directory manifest's fingerprint of a history.csv in state ``file``."""
    return {"size": file.size, "sha256": file.sha.hexdigest()}
