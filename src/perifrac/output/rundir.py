"""The run directory: claimed, locked for the run's life, and a manifest of what perifrac wrote.

A run directory holds, beside the outputs, two files of perifrac's own:

``.perifrac.lock``
    An exclusive ``fcntl.flock`` held from the claim to the end of the run (resume included),
    so a second run into the same directory is refused instead of mixing its files in. In an
    MPI run only rank 0 takes it; the ranks share the directory.
``.perifrac-manifest.json``
    Every path perifrac wrote or reserved in the directory, relative to it, rewritten
    atomically each time a name is added (before the file itself is written, so the
    manifest is never short of a file on disk), and each file's fingerprint (its size and
    SHA-256) once it is written through :func:`write_file`. ``--overwrite`` removes exactly
    these files (regular files only: a symlink put in their place is refused), then the empty
    directories perifrac created; a file the manifest does not name is never removed, and
    neither is one whose content no longer matches its fingerprint (the user edited it, or
    an edited manifest names a file of the user's): the claim is refused, naming it. A file
    with no fingerprint (written by another MPI rank, a checkpoint, or by a perifrac before
    the fingerprints) is removed only where its name is one of the run's outputs.

Claiming a directory refuses, with one line and before anything is written:

- a path that is a symlink, not a directory (a file, ``/dev/null``), or whose parent is not a
  directory, or that cannot be created or locked (permissions, a read-only file system, a
  name too long);
- a directory another perifrac run holds locked;
- an earlier run (unless ``overwrite``), and files perifrac did not write (unless ``force``:
  then they are left alone);
- outputs of a perifrac run without a manifest (perifrac before 0.2 wrote none): which files
  are perifrac's cannot be told, so the line asks to remove them by hand;
- a symlink where perifrac writes (``vtk/``, ``vtk/frame_00000.vtu``, ``summary.json`` ...);
- with ``overwrite``, a file of the earlier run that changed since perifrac wrote it.

A folder that perifrac updates in place from one command to the next (``perifrac verify``'s
``--out``) is claimed with ``update``: its manifest is kept and extended as on a resume, and
a file named like its outputs that perifrac did not write, or that changed since, is refused.

Every file goes through :func:`write_file` / :func:`write_via_path`: a temporary file is
created exclusively (``tempfile.mkstemp``: ``O_CREAT | O_EXCL``, never a symlink) beside the
target, filled, and renamed over it with ``os.replace``; a target that is a symlink is
refused, so no write ever goes through a link. A file that grows while a run goes on
(``history.csv``) takes its new lines through :func:`write_at`, opened without following a
link.
"""

from __future__ import annotations

import errno
import fnmatch
import hashlib
import json
import os
import re
import stat
import tempfile
from collections.abc import Callable, Iterable
from contextlib import suppress
from pathlib import Path, PurePosixPath
from typing import BinaryIO

from perifrac.errors import CaseError, OutputError

MANIFEST = ".perifrac-manifest.json"
LOCK = ".perifrac.lock"
#: the manifest's layout; a reader refuses any other
MANIFEST_FORMAT = 2
#: the layouts read: 1 (a list of names, no fingerprints) and 2 (names to fingerprints)
READ_FORMATS = (1, 2)
#: at most this many names are shown in a refusal line
_SHOWN = 3
#: a temporary file of :func:`write_file` for ``<dir>/<name>``: ``<dir>/.<name>.XXXXXXXX.tmp``,
#: the 8 characters of tempfile's random names (CPython's ``tempfile._RandomNameSequence``)
_TEMP = re.compile(r"(?P<dir>(?:.*/)?)\.(?P<name>.+)\.[a-z0-9_]{8}\.tmp")


# -- fingerprints -----------------------------------------------------------------------------
def _digest(f: BinaryIO) -> dict:
    """The fingerprint of the open file ``f``, read from its start: its size in bytes and the
    SHA-256 of its bytes (hex)."""
    f.seek(0)
    digest = hashlib.file_digest(f, "sha256")
    return {"size": f.tell(), "sha256": digest.hexdigest()}


class NotRegularFile(OSError):
    """A path that is there but is not a regular file (a directory, a FIFO, a device)."""


def open_regular(path: Path) -> tuple[BinaryIO, os.stat_result]:
    """The regular file ``path`` opened for binary reading, and its stat: never through a
    symlink (``O_NOFOLLOW``: a link is an OSError, ELOOP) and never blocking on a FIFO
    (``O_NONBLOCK``). Raises OSError where it cannot be opened, and :class:`NotRegularFile`
    (closed again) where it is not a regular file."""
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    fd = os.open(path, flags)
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise NotRegularFile(errno.EINVAL, "not a regular file", str(path))
    return os.fdopen(fd, "rb"), info


def fingerprint(path: Path) -> dict | None:
    """The fingerprint of the regular file ``path`` (:func:`_digest`), never through a
    symlink; None where it cannot be read."""
    try:
        f, _ = open_regular(path)
    except OSError:  # NotRegularFile too
        return None
    with f:
        try:
            return _digest(f)
        except OSError:
            return None


def _is_fingerprint(value: object) -> bool:
    if value is None:
        return True
    if not isinstance(value, dict) or set(value) != {"size", "sha256"}:
        return False
    size, digest = value["size"], value["sha256"]
    if not isinstance(size, int) or isinstance(size, bool) or size < 0:
        return False
    return isinstance(digest, str) and re.fullmatch(r"[0-9a-f]{64}", digest) is not None


#: the claimed run directories of this process whose manifest this process keeps (rank 0's),
#: until closed: a file written through :func:`write_file` into one of them has its
#: fingerprint recorded in the manifest that names it
_OPEN: list[RunDir] = []


def _written(path: Path, print_: dict) -> None:
    for run in _OPEN:
        try:
            rel = Path(path).relative_to(run.root).as_posix()
        except ValueError:
            continue
        if rel in run.files:
            run.prints[rel] = print_
            run._write_manifest()


# -- safe writes ------------------------------------------------------------------------------
def _refuse_link(path: Path) -> None:
    if path.is_symlink():
        raise OutputError(errno.ELOOP, "is a symlink; perifrac never writes through one", path)


def _file_mode() -> int:
    """rw for whom the umask allows, as ``open`` would give (mkstemp gives 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _replace_into(path: Path, fill: Callable[[BinaryIO, str], None]) -> None:
    path = Path(path)
    _refuse_link(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(exc.errno, exc.strerror, path) from None
    try:
        with os.fdopen(fd, "w+b") as f:
            os.fchmod(f.fileno(), _file_mode())
            fill(f, tmp)
            f.flush()
            made = os.fstat(f.fileno())
            written = _digest(f) if _OPEN else None
        now = os.lstat(tmp)
        if (now.st_dev, now.st_ino) != (made.st_dev, made.st_ino):
            raise OutputError(errno.EEXIST, "its temporary file was replaced meanwhile", path)
        _refuse_link(path)
        os.replace(tmp, path)
        if written is not None:
            _written(path, written)
    except BaseException as exc:
        with suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(exc.errno, exc.strerror or str(exc), path) from exc
        raise


def write_file(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """Atomically write ``path`` by calling ``write`` on a binary file object.

    Raises
    ------
    OutputError
        When ``path`` is a symlink, or the write fails (the old file is kept as it was).
    """
    _replace_into(path, lambda f, _tmp: write(f))


def write_via_path(path: Path, write: Callable[[str], None]) -> None:
    """Atomically write ``path`` with a writer that only takes a file name (meshio): it is
    given the exclusively created temporary file's name. Raises as :func:`write_file`."""
    _replace_into(path, lambda _f, tmp: write(tmp))


def write_text(path: Path, text: str) -> None:
    """Atomically write ``text`` (UTF-8) to ``path``. Raises as :func:`write_file`."""
    write_file(path, lambda f: f.write(text.encode()))


def write_at(path: Path, data: bytes, offset: int, print_: dict) -> bool:
    """Write ``data`` into the regular file ``path`` at byte ``offset``, cutting what followed
    (the file is made where missing): how a file that grows while a run goes on
    (``history.csv``) takes its new lines without being rewritten, so not atomically.
    ``print_`` is the file's fingerprint after the write (its writer keeps a running one),
    recorded in the manifest that names it. Returns False, writing nothing, where the file
    holds fewer than ``offset`` bytes.

    Raises
    ------
    OutputError
        When ``path`` is a symlink or not a regular file, or the write fails.
    """
    path = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags, _file_mode())
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            _refuse_link(path)
        raise OutputError(exc.errno, exc.strerror, path) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise OutputError(errno.EINVAL, "is not a regular file", path)
        if info.st_size < offset:
            return False
        os.ftruncate(fd, offset)
        view = memoryview(data)
        while view:
            view = view[os.pwrite(fd, view, offset + len(data) - len(view)) :]
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(exc.errno, exc.strerror or str(exc), path) from None
    finally:
        os.close(fd)
    _written(path, print_)
    return True


# -- checks -----------------------------------------------------------------------------------
def check_out(path: Path, *, key: str = "--out", parents: bool = False) -> None:
    """Refuse a run directory path that cannot be one; writes nothing.

    Parameters
    ----------
    key
        The name the error line gives the path (``--out``, ``RUN_DIR``).
    parents
        Allow missing parent directories (``runs/`` of the default ``runs/<name>``); otherwise
        the parent must be an existing directory.

    Raises
    ------
    CaseError
        When ``path`` is a symlink, exists and is not a directory, or has a parent that is not
        a directory.
    """
    path = Path(path)
    try:
        if path.is_symlink():
            raise CaseError(
                key,
                str(path),
                "is a symlink; give the directory itself (perifrac never writes "
                "through a symlink)",
            )
        if path.exists() and not path.is_dir():
            raise CaseError(key, str(path), f"must be a directory, not {_kind(path)}")
        parent = path.parent
        while parents and not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            what = _kind(parent) if parent.exists() else "missing"
            raise CaseError(
                key, str(path), f"must be a directory in an existing one; {parent} is {what}"
            )
    except OSError as exc:  # a name too long, a loop of links ...
        raise CaseError(key, str(path), f"cannot be a run directory: {exc.strerror}") from None


def _kind(path: Path) -> str:
    mode = path.stat().st_mode
    if stat.S_ISREG(mode):
        return "a file"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a directory" if not stat.S_ISDIR(mode) else "a directory"


def _safe_rel(rel: object) -> bool:
    """Whether ``rel`` is a plain relative path inside a directory: no '..', not absolute."""
    if not isinstance(rel, str) or not rel or "\0" in rel or "\\" in rel:
        return False
    p = PurePosixPath(rel)
    plain = all(part not in ("..", ".") for part in p.parts)
    return plain and not p.is_absolute() and str(p) == rel


def _scan(root: Path, nested: tuple[str, ...] = ()) -> tuple[list[str], list[str]]:
    """Every non-directory entry and every symlink under ``root`` (relative, no links
    followed), without perifrac's lock and manifest, and without what lies in a directory
    named like ``nested`` that holds a manifest of its own (a run directory inside: its own
    claim checks it)."""
    files, links = [], []

    def walk(d: Path, prefix: str) -> None:
        with os.scandir(d) as it:
            for e in it:
                rel = prefix + e.name
                if rel in (LOCK, MANIFEST):
                    continue
                if e.is_symlink():
                    files.append(rel)
                    links.append(rel)
                elif e.is_dir(follow_symlinks=False):
                    inner = any(fnmatch.fnmatchcase(rel, p) for p in nested)
                    if inner and os.path.lexists(os.path.join(e.path, MANIFEST)):
                        continue
                    walk(Path(e.path), rel + "/")
                else:
                    files.append(rel)

    walk(root, "")
    return sorted(files), sorted(links)


def _temp_of(rel: str) -> str | None:
    """The file a temporary file of :func:`write_file` was for, or None."""
    m = _TEMP.fullmatch(rel)
    return None if m is None else m["dir"] + m["name"]


def _named(rel: str, patterns: Iterable[str]) -> bool:
    """Whether ``rel`` is named by one of the glob ``patterns``."""
    return any(fnmatch.fnmatchcase(rel, p) for p in patterns)


def _shown(names: list[str]) -> str:
    more = f" and {len(names) - _SHOWN} more" if len(names) > _SHOWN else ""
    return ", ".join(names[:_SHOWN]) + more


# -- the run directory ------------------------------------------------------------------------
class RunDir:
    """A claimed run directory: the root, the manifest it keeps and the lock it holds.

    Use :meth:`claim`; :meth:`path` gives the path of an output to write (checked, and named in
    the manifest), :meth:`subdir` a directory; :meth:`close` releases the lock.
    """

    def __init__(self, root: Path, lead: bool = True):
        self.root = Path(root)
        self.lead = lead  # the rank that locks and keeps the manifest
        self.files: set[str] = set()
        #: the fingerprint of each file written through write_file (output/rundir.py)
        self.prints: dict[str, dict] = {}
        self.dirs: set[str] = set()
        self._leftovers: list[str] = []
        self._lock_fd: int | None = None
        self._update = False  # claim's update: a folder updated in place (verify's)
        self._nested: tuple[str, ...] = ()  # claim's nested: run directories inside
        self._unprinted: tuple[str, ...] = ()  # claim's unprinted
        self._legacy = False  # the earlier manifest is of format 1: no fingerprints

    # -- claim --------------------------------------------------------------------------------
    @classmethod
    def claim(
        cls,
        root: Path | str,
        *,
        overwrite: bool = False,
        force: bool = False,
        resume: bool = False,
        update: bool = False,
        outputs: Iterable[str] = (),
        nested: Iterable[str] = (),
        unprinted: Iterable[str] = (),
        comm=None,
    ) -> RunDir:
        """Lock ``root`` for this run, after the checks in the module docstring.

        Parameters
        ----------
        overwrite
            Remove the earlier run's files (those its manifest names) first.
        force
            Write beside files perifrac did not write (they are left alone).
        resume
            Continue the run already in ``root``: its manifest is kept and extended.
        update
            Update, in a new or an earlier folder of the same command, the files that
            perifrac wrote there (``perifrac verify``'s folder): its manifest is kept and
            extended, nothing is removed but perifrac's temporary files, and a file named like
            ``outputs`` that perifrac did not write, or that changed since, is refused.
        outputs
            Glob patterns (relative paths) of what a run writes: a directory holding such a
            name without a manifest is refused, and so is a symlink at such a name.
        nested
            Glob patterns of directories that are run directories of their own (verify's
            ``runs/*``): what a manifest of theirs names is theirs to check.
        unprinted
            Glob patterns of the outputs that may have no fingerprint in the manifest
            (written by other MPI ranks, or by a writer of their own: the checkpoints); any
            other file the manifest names without one is not removed (a manifest edited to
            name a file of the user's). Under a manifest of format 1 (no fingerprints) every
            name of ``outputs`` may.
        comm
            The run's communicator: rank 0 claims, every rank gets its verdict.

        Raises
        ------
        CaseError
            With key ``--out`` (``RUN_DIR`` when resuming), before anything is written.
        """
        root = Path(root)
        key = "RUN_DIR" if resume else "--out"
        lead = comm is None or comm.rank == 0
        run = cls(root, lead)
        run._update, run._nested, run._unprinted = update, tuple(nested), tuple(unprinted)
        verdict = None
        if lead:
            try:
                run._claim(key, overwrite, force, resume, tuple(outputs))
            except CaseError as exc:
                verdict = (exc.key, exc.value, exc.allowed)
            else:
                _OPEN.append(run)
        if comm is not None and comm.size > 1:
            verdict = comm.bcast(verdict)
        if verdict is not None:
            raise CaseError(*verdict)
        return run

    def _claim(
        self, key: str, overwrite: bool, force: bool, resume: bool, outputs: tuple[str, ...]
    ) -> None:
        root = self.root
        check_out(root, key=key, parents=True)
        if resume and not root.is_dir():
            raise CaseError(key, str(root), "must be the directory of an earlier run")
        try:
            if root.is_dir() and os.path.lexists(root / LOCK):
                self._lock(key, create=False)
            self._decide(key, overwrite, force, resume, outputs)
            if self._lock_fd is None:
                try:
                    root.mkdir(parents=True)
                    made = True
                except FileExistsError:
                    made = False
                try:
                    self._lock(key, create=True)
                    self._decide(key, overwrite, force, resume, outputs)  # a run that just left
                except CaseError:
                    self.close()
                    if made:  # ours and empty but for the lock: leave nothing behind
                        with suppress(OSError):
                            os.unlink(root / LOCK)
                            root.rmdir()
                    raise
            if self._update:
                self._clear_leftovers()
            elif not resume:
                self._clear()
            self._write_manifest()
        except CaseError:
            self.close()
            raise
        except OSError as exc:
            self.close()
            why = f"cannot be used as a run directory: {exc.strerror}"
            raise CaseError(key, str(root), why) from None

    def _lock(self, key: str, create: bool) -> None:
        import fcntl

        flags = os.O_RDWR | os.O_NOFOLLOW | (os.O_CREAT if create else 0)
        try:
            fd = os.open(self.root / LOCK, flags, _file_mode())
        except OSError as exc:
            raise CaseError(key, str(self.root), f"cannot lock {LOCK}: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise CaseError(
                key,
                str(self.root),
                "is in use by another perifrac run (it holds the lock on "
                f"{LOCK}); wait for it to end, or choose another --out",
            ) from None
        self._lock_fd = fd

    def _decide(
        self, key: str, overwrite: bool, force: bool, resume: bool, outputs: tuple[str, ...]
    ) -> None:
        """Refuse the directory as it is now, or note the earlier run's files to remove."""
        root = self.root
        if not root.is_dir():
            return
        manifest = self._read_manifest(key)
        files, links = _scan(root, self._nested)
        known = [f for f in files if _named(f, outputs)]
        ours, prints, dirs = manifest or (set(), {}, set())
        in_way = [f for f in links if f in ours or f in known]
        if in_way:
            raise CaseError(
                key,
                str(root),
                f"holds a symlink where perifrac writes ({_shown(in_way)}); "
                "perifrac never writes through a symlink: remove it",
            )
        if manifest is None and known and not resume:
            raise CaseError(
                key,
                str(root),
                f"holds files named like perifrac's outputs ({_shown(known)}) "
                f"but no {MANIFEST}, so which are perifrac's cannot be told: remove them by hand, "
                "or choose another --out",
            )
        self.files, self.prints, self.dirs = ours, prints, dirs
        if resume:
            return
        mine = sorted(ours & set(files))
        if mine and not overwrite and not self._update:
            raise CaseError(
                key,
                str(root),
                "holds a run already; pass --overwrite to replace it, or "
                "`perifrac resume` to continue it",
            )
        self._check_prints(key, mine, outputs)
        # temporary files of the earlier run's own writes, left by a killed process
        self._leftovers = [f for f in files if _temp_of(f) in ours]
        others = [f for f in files if f not in ours and f not in self._leftovers]
        if self._update:
            # files perifrac did not write are left alone, unless where it writes
            others = [f for f in others if _named(f, outputs)]
            if others:
                raise CaseError(
                    key,
                    str(root),
                    f"holds files perifrac did not write where it writes ({_shown(others)}); "
                    "move them away, or choose another folder",
                )
            return
        if others and not force:
            raise CaseError(
                key,
                str(root),
                f"holds files perifrac did not write ({_shown(others)}); choose "
                "a new or empty directory, or pass --force to write beside them (they are "
                "left alone)",
            )

    def _check_prints(self, key: str, mine: list[str], outputs: tuple[str, ...]) -> None:
        """Refuse when a file of ``mine`` (named in the manifest, on disk) is no longer what
        perifrac wrote: its content differs from its fingerprint, or it has none and its name
        is not one that may have none (claim's ``unprinted``; a manifest edited to name a
        file of the user's)."""
        changed = []
        for rel in mine:
            p = self._real(rel)
            if p is None or p.is_symlink() or not p.is_file():
                continue  # not removed, not written through
            recorded = self.prints.get(rel)
            if recorded is None:
                if not _named(rel, outputs if self._legacy else self._unprinted):
                    changed.append(rel)
            elif os.path.getsize(p) != recorded["size"] or fingerprint(p) != recorded:
                changed.append(rel)
        if changed:
            raise CaseError(
                key,
                str(self.root),
                f"holds files its {MANIFEST} names that are not as perifrac wrote them "
                f"({_shown(changed)}: changed since, or never perifrac's); perifrac neither "
                "removes nor replaces them: move them away, or choose another --out",
            )

    def _read_manifest(self, key: str) -> tuple[set[str], dict[str, dict], set[str]] | None:
        path = self.root / MANIFEST
        if not os.path.lexists(path):
            return None
        bad = CaseError(
            key, str(self.root), f"has an unreadable or foreign {MANIFEST}: remove the run by hand"
        )
        if path.is_symlink() or not path.is_file():
            raise bad
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            raise bad from None
        if not isinstance(data, dict) or data.get("format") not in READ_FORMATS:
            raise bad
        files, dirs = data.get("files"), data.get("dirs")
        if data["format"] == 1 and isinstance(files, list):  # names alone
            files = dict.fromkeys(files)
        if not isinstance(files, dict) or not isinstance(dirs, list):
            raise bad
        if not all(_safe_rel(p) for p in list(files) + dirs):
            raise bad
        if not all(_is_fingerprint(v) for v in files.values()):
            raise bad
        prints = {k: v for k, v in files.items() if v is not None}
        self._legacy = data["format"] == 1
        return set(files), prints, set(dirs)

    def _real(self, rel: str) -> Path | None:
        """``root/rel`` when every directory on the way is a real directory inside root."""
        path = self.root
        for part in PurePosixPath(rel).parts[:-1]:
            path = path / part
            if path.is_symlink() or not path.is_dir():
                return None
        return path / PurePosixPath(rel).name

    def _clear(self) -> None:
        """Remove the earlier run's regular files (and its temporary files left by a killed
        process), then its directories that are now empty."""
        for rel in sorted(self.files):
            p = self._real(rel)
            if p is not None and p.is_file() and not p.is_symlink():
                p.unlink()
        self._clear_leftovers()
        for rel in sorted(self.dirs, key=lambda r: -len(PurePosixPath(r).parts)):
            p = self._real(rel)
            if p is not None and p.is_dir() and not p.is_symlink():
                with suppress(OSError):  # holds a file of the user's: kept
                    p.rmdir()
        self.files, self.prints, self.dirs = set(), {}, set()

    def _clear_leftovers(self) -> None:
        """Remove the temporary files of perifrac's own writes that a killed process left."""
        for rel in self._leftovers:
            p = self._real(rel)
            if p is not None and p.is_file() and not p.is_symlink():
                p.unlink()
        self._leftovers = []

    # -- while running ------------------------------------------------------------------------
    def _write_manifest(self) -> None:
        if not self.lead:
            return
        from perifrac.version import __version__

        data = {
            "format": MANIFEST_FORMAT,
            "written_by": f"perifrac {__version__}",
            "files": {rel: self.prints.get(rel) for rel in sorted(self.files)},
            "dirs": sorted(self.dirs),
        }
        write_text(self.root / MANIFEST, json.dumps(data, indent=1) + "\n")

    def register(self, *rels: str) -> None:
        """Name files in the manifest (rank 0; other ranks keep none)."""
        new = set(rels) - self.files
        if not new:
            return
        for rel in new:
            if not _safe_rel(rel) or rel in (LOCK, MANIFEST):
                raise ValueError(f"not a run directory path: {rel!r}")
        self.files |= new
        self._write_manifest()

    def path(self, rel: str) -> Path:
        """The path of the output ``rel`` (a relative POSIX path), named in the manifest.

        Raises
        ------
        OutputError
            When a directory on the way is a symlink or missing.
        """
        p = self._real(rel)
        if p is None:
            raise OutputError(
                errno.ENOTDIR, "a directory on the way is a symlink or missing", self.root / rel
            )
        self.register(rel)
        return p

    def subdir(self, rel: str) -> Path:
        """Create the directory ``rel`` (named in the manifest); a symlink there is refused.

        Only the lead rank creates it (so that it alone can tell that it did): the other ranks
        get its path and must wait on a barrier before writing into it."""
        p = self._real(rel)
        if p is None or p.is_symlink():
            raise OutputError(errno.ELOOP, "is a symlink or under one", self.root / rel)
        if not self.lead:
            return p
        if rel not in self.dirs and not p.exists():
            self.dirs.add(rel)
            self._write_manifest()
        try:
            p.mkdir(exist_ok=True)
        except OSError as exc:
            raise OutputError(exc.errno, exc.strerror, p) from None
        if p.is_symlink() or not p.is_dir():
            raise OutputError(errno.ENOTDIR, "is not a directory", p)
        return p

    def close(self) -> None:
        """Release the lock (the lock file stays: removing it would race a waiting run)."""
        if self in _OPEN:
            _OPEN.remove(self)
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing the descriptor releases the flock
            self._lock_fd = None

    def __enter__(self) -> RunDir:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
