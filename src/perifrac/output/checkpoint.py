"""Checkpoints: the full state of a run in one ``.npz`` file, written atomically.

Format (numpy ``.npz``, stored uncompressed, no pickle): the kept arrays of the solver's state
dataclass (:func:`perifrac.solvers.state.kept_arrays`: ``u``, ``bond_state``, and ``u_prev``
for central differences, ``adr_v`` and ``adr_f_prev`` for ADR), the critical-load search's
last stable state (the same, prefixed ``saved_``) while it runs, plus ``meta``, a JSON string
holding the state's kept scalars (step, load factor, bond-break count, ``extra``), the
solver's loop position, how much of ``history.csv`` it stands for (rows, bytes and their
sha256: the rows stay in that file, :mod:`perifrac.run.history`), the VTK frames written so
far, the perifrac version, the rank count and rank, the particle and bond-entry counts,
:func:`case_hash` of the resolved case and :func:`input_hashes` of the files it reads. The
file is written to a fresh
temporary file in the run directory (created exclusively, never through a symlink) and renamed
over ``checkpoint.npz``, so a failed write leaves the previous checkpoint intact and no
temporary file behind.

A run on P > 1 MPI ranks writes one file per rank, ``checkpoint_rank0003_of_0008.npz``, each
holding that rank's rows; it resumes on the same P only, since the decomposition depends on P.

A checkpoint is read back only after :func:`load` has checked that it is a regular file made
of stored ``.npy`` members and a JSON ``meta``; :func:`check_arrays` and the run driver check
every array and value against the case before a run resumes from it.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import re
import stat
import tempfile
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from perifrac.errors import MISSING, CaseError
from perifrac.output.rundir import NotRegularFile, open_regular

NAME = "checkpoint.npz"
_RANK_NAME = re.compile(r"checkpoint_rank\d{4}_of_\d{4}\.npz")
#: prefix and suffix of the temporary file a checkpoint is written to before its rename
TMP_PREFIX, TMP_SUFFIX = ".checkpoint", ".tmp"
#: bond states a checkpoint may hold: 0 broken, or the bond's initial state (1 intact,
#: 2 unbreakable; :class:`perifrac.solvers.state.State`): a bond never heals
BROKEN = 0


def name(rank: int = 0, size: int = 1) -> str:
    """The checkpoint file of ``rank`` in a run on ``size`` ranks."""
    return NAME if size == 1 else f"checkpoint_rank{rank:04d}_of_{size:04d}.npz"


def is_checkpoint(filename: str) -> bool:
    """Whether a file name is a checkpoint, serial or per rank."""
    return filename == NAME or _RANK_NAME.fullmatch(filename) is not None


def case_hash(case) -> str:
    """sha256 of the resolved case (every key, defaults included), as hex.

    ``model_dump`` may hold infinite floats (``load_factor.max``): ``json.dumps`` writes them
    as ``Infinity``, and anything it cannot write (paths) by its ``str``.
    """
    text = json.dumps(case.model_dump(mode="python"), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def input_files(geometry, output) -> dict[str, str]:
    """The files a case reads, by key: its body's mesh or point file and its reference curve
    (the paths :func:`perifrac.case.resolve_files` resolves), from its ``geometry`` and
    ``output`` sections. Load tables are given inline, in the case."""
    files = {}
    for key in ("mesh", "points"):
        path = getattr(geometry, key, None)
        if path is not None:
            files[f"geometry.{key}"] = str(path)
    reference = getattr(output, "reference_curve", None)
    if reference is not None:
        files["output.reference_curve.file"] = str(reference.file)
    return files


def file_hash(path: str) -> str | None:
    """sha256 of a file's bytes, as hex; None where it cannot be read as a regular file."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                return None
            return hashlib.file_digest(f, "sha256").hexdigest()
        except OSError:
            return None


def input_hashes(geometry, output) -> dict[str, dict]:
    """``{key: {"file": path, "sha256": hex}}`` of every file the case reads
    (:func:`input_files`): a checkpoint holds them, and a resume is refused where one
    changed, since the case's hash covers the paths, not what the files hold (the same
    particles in another order would take the saved u to other particles)."""
    return {
        key: {"file": path, "sha256": file_hash(path)}
        for key, path in input_files(geometry, output).items()
    }


@dataclass
class Checkpoint:
    """A loaded checkpoint; ``path`` names it in error messages. ``history``: the history
    rows it stands for and the state of ``history.csv`` after them
    (:func:`perifrac.run.history.read_history`), read once the checkpoint is found to be the
    run's (:func:`perifrac.run.checks.check_checkpoint`)."""

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)
    path: str = ""
    history: tuple | None = None


def save(
    run_dir: Path,
    arrays: dict[str, np.ndarray],
    meta: dict,
    filename: str = NAME,
    *,
    agree: Callable[[bool], bool] = bool,
) -> Path:
    """Write ``run_dir/filename`` atomically and return its path.

    The data go to a temporary file created exclusively in ``run_dir`` (``tempfile.mkstemp``:
    ``O_CREAT | O_EXCL``, a fresh name, so no planted file or symlink is ever written to),
    which is renamed over ``filename`` only when ``agree(this write succeeded)`` is true: a
    parallel run passes a reduction over its ranks, so that either every rank's checkpoint is
    replaced or none is. On any failure, or an exception raised while writing (a second
    SIGINT), the temporary file is removed and the previous checkpoint is left as it was.

    Raises
    ------
    OSError
        When this write failed (``ENOSPC`` ...), or when another rank's did.
    """
    path = Path(run_dir) / filename
    tmp = None
    try:
        failure = None
        try:
            fd, tmp = tempfile.mkstemp(dir=run_dir, prefix=TMP_PREFIX, suffix=TMP_SUFFIX)
            with os.fdopen(fd, "wb") as f:
                np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            failure = exc
        if not agree(failure is None):
            raise failure or OSError(errno.EIO, "another rank could not write its checkpoint")
        os.replace(tmp, path)
        tmp = None
        _sync_dir(Path(run_dir))
    finally:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
    return path


def _sync_dir(directory: Path) -> None:
    """fsync a directory, so that a rename in it survives a crash (where the OS allows)."""
    with contextlib.suppress(OSError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def load(run_dir: Path, filename: str = NAME, *, max_bytes: int | None = None) -> Checkpoint:
    """Read ``run_dir/filename``: a regular file (not a symlink, FIFO or device) of at most
    ``max_bytes``, whose members are stored (uncompressed) ``.npy`` arrays without pickles and
    a JSON object ``meta``.

    Raises
    ------
    CaseError
        In one line, when the file cannot be read or is not such a checkpoint (truncated,
        corrupt, random bytes).
    """
    path = Path(run_dir) / filename
    key = "checkpoint"

    def refuse(why: str) -> CaseError:
        return CaseError(key, str(path), f"must be a checkpoint written by perifrac: {why}")

    try:
        f, info = open_regular(path)
    except NotRegularFile:
        raise refuse("it is not a regular file") from None
    except OSError as exc:
        raise refuse(f"cannot open it ({exc.strerror})") from None
    with f:
        if max_bytes is not None and info.st_size > max_bytes:
            raise refuse(f"{info.st_size} bytes, more than the {max_bytes} this case can fill")
        try:
            with zipfile.ZipFile(f) as zf:
                members = zf.infolist()
                for m in members:
                    if m.compress_type != zipfile.ZIP_STORED or not m.filename.endswith(".npy"):
                        raise refuse(f"member {m.filename[:40]!r} is not a stored .npy array")
                f.seek(0)
                with np.load(f, allow_pickle=False) as data:
                    if "meta" not in data.files:
                        raise refuse("it has no meta record")
                    arrays = {k: data[k] for k in data.files if k != "meta"}
                    meta = json.loads(str(data["meta"][()]))
        except CaseError:
            raise
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
            why = str(exc).splitlines()[0][:120] if str(exc) else ""
            raise refuse(f"truncated or corrupt ({type(exc).__name__}: {why})") from None
    if not isinstance(meta, dict):
        raise refuse("its meta record is not a JSON object")
    return Checkpoint(arrays, meta, str(path))


def check_arrays(
    ck: Checkpoint,
    *,
    floats: tuple[int, ...],
    bond_state0: np.ndarray,
    required: tuple[str, ...],
    shapes: dict[str, tuple[int, ...]] | None = None,
) -> None:
    """Every array of ``ck`` against the run it should resume.

    An array is either a float64 field of shape ``floats`` (u, u^{n-1}, solver arrays), or of
    its own shape in ``shapes`` (the indenters' state), with finite values, or a uint8
    bond-state array shaped like ``bond_state0`` whose every entry is 0 (broken) or its
    initial state: a bond never heals nor changes kind. The ``required`` names must all be
    present.

    Raises
    ------
    CaseError
        Naming the first array that does not fit.
    """
    for key in required:
        if key not in ck.arrays:
            raise CaseError(f"checkpoint.{key}", MISSING, f"{ck.path} must hold array {key}")
    for key, a in ck.arrays.items():
        where = f"checkpoint.{key}"
        if a.dtype == np.float64:
            want = (shapes or {}).get(key, floats)
            if a.shape != want:
                raise CaseError(where, f"shape {a.shape}", f"must have shape {want} (the case)")
            if not np.isfinite(a).all():
                raise CaseError(where, "non-finite values", "must be finite")
        elif a.dtype == bond_state0.dtype:
            if a.shape != bond_state0.shape:
                raise CaseError(
                    where, f"shape {a.shape}", f"must have shape {bond_state0.shape} (the case)"
                )
            bad = (a != BROKEN) & (a != bond_state0)
            if bad.any():
                value = int(a[np.flatnonzero(bad)[0]])
                raise CaseError(
                    where, value, "bond states must be 0 (broken) or the bond's initial state"
                )
        else:
            raise CaseError(
                where, f"dtype {a.dtype}", f"must be float64 or {bond_state0.dtype} bond states"
            )
