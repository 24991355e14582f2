"""The example case files, one per example of the paper's section 4, shipped with perifrac.

They are package data: a plain ``pip install`` has them, and ``perifrac verify`` reads them
from here. In a clone of the repository, ``examples/`` at the top level is a link to this
folder, so ``perifrac run examples/cantilever_elastic.yaml`` works there; elsewhere::

    import perifrac.examples
    perifrac.examples.path("cantilever_elastic")  # the installed file's path

``perifrac examples`` lists them (:func:`summary`), and ``perifrac examples --copy DIR
[NAME]`` copies one, or all, into a folder of the user's (:func:`copy`), with the files a
case reads beside it (:func:`companions`).
"""

from __future__ import annotations

import difflib
import os
import re
from importlib import resources
from pathlib import Path

from perifrac.errors import CaseError

#: the suffix of a case file
SUFFIX = ".yaml"


def names() -> list[str]:
    """The examples' names (their file names without ``.yaml``), sorted."""
    found = resources.files(__name__).iterdir()
    return sorted(p.name.removesuffix(SUFFIX) for p in found if p.name.endswith(SUFFIX))


def path(name: str) -> Path:
    """The installed case file of the example ``name``, e.g. ``"mode1_plate"``.

    Raises
    ------
    CaseError
        When no example has that name.
    """
    known = names()
    if name not in known:
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise CaseError("CASE", name, f"must be one of the examples {known}{hint}")
    # a regular package installed as files (perifrac is not zip-safe): a real path
    return Path(str(resources.files(__name__).joinpath(name + SUFFIX)))


def folder() -> Path:
    """The installed examples' folder."""
    return Path(str(resources.files(__name__)))


def description(name: str) -> str:
    """The first line of the example's opening comment, without its ``#``."""
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            return line.lstrip("#").strip()
        if line.strip():
            return ""
    return ""


#: the keys of a case that name a file read from the case file's folder (the ``file:`` of
#: ``output.reference_curve``, ``geometry.mesh`` and ``geometry.points``)
_FILE_KEY = re.compile(r"^\s*(?:mesh|points|file):\s*([\w.\-]+)\s*(?:#.*)?$", re.M)


def companions(name: str) -> list[str]:
    """The other files of an example, sorted: those its keys read (a mesh, a point file, a
    reference curve) and those of its stem (``bar_mesh_3d.py``, the script that writes its
    mesh)."""
    here = folder()
    named = set(_FILE_KEY.findall(path(name).read_text(encoding="utf-8")))
    same = {p.name for p in here.glob(f"{name}.*") if p.suffix != SUFFIX}
    return sorted(n for n in named | same if (here / n).is_file() and n != "__init__.py")


def summary() -> str:
    """What ``perifrac examples`` prints: each example's name and description."""
    known = names()
    width = max(len(n) for n in known)
    lines = [f"{len(known)} examples shipped with perifrac, in {folder()}:"]
    lines += [f"  {n:<{width}}  {description(n)}" for n in known]
    lines.append(
        "`perifrac examples --copy DIR [NAME]` copies one (or all) into DIR; "
        "`perifrac examples NAME` prints one"
    )
    return "\n".join(lines)


def copy(target: str | Path, name: str | None = None) -> list[Path]:
    """Copy the example ``name`` (all of them when None) and its :func:`companions` into
    the folder ``target`` (made if missing); the files written.

    Nothing is overwritten and nothing is written through a symlink: a file (or a link) of
    the same name in ``target`` refuses the whole copy before anything is written.

    Raises
    ------
    CaseError
        For an unknown ``name``, a ``target`` that is a symlink or not a folder, or a file
        that is already there.
    """
    chosen = names() if name is None else [name]
    files = sorted({f for n in chosen for f in [n + SUFFIX, *companions(path(n).stem)]})
    target = Path(target)
    if target.is_symlink():
        raise CaseError(
            "--copy",
            str(target),
            "is a symlink; give the folder itself (perifrac never writes through a symlink)",
        )
    if os.path.lexists(target) and not target.is_dir():
        raise CaseError("--copy", str(target), "must be a folder")
    there = [f for f in files if os.path.lexists(target / f)]
    if there:
        raise CaseError(
            "--copy",
            str(target / there[0]),
            f"already exists{f' (and {len(there) - 1} more)' if len(there) > 1 else ''}; "
            "perifrac never overwrites a file: remove it, or copy into another folder",
        )
    written: list[Path] = []
    try:
        target.mkdir(parents=True, exist_ok=True)
        for f in files:
            data = (folder() / f).read_bytes()
            # O_EXCL: refuse a file or link that appeared since the check, never follow it
            flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
            fd = os.open(target / f, flags, 0o644)
            written.append(target / f)
            with os.fdopen(fd, "wb") as out:
                out.write(data)
    except OSError as exc:  # a full disk, a permission: the files copied so far removed
        for done in written:
            done.unlink(missing_ok=True)
        where = str(exc.filename or target)
        raise CaseError("--copy", where, f"cannot write: {exc.strerror}") from None
    return written
