"""Numba's on-disk cache, in a folder keyed on the sources that its kernels inline.

Numba's cache checks only the source file of the function it cached. A force kernel of
``kernels/`` inlines each material's ``particle_force`` overload (``material/``), and the
helpers of ``bonds/``, from other files, so after an edit there Numba would load the old
compiled law without a word. perifrac therefore points the cache at a folder named by a hash
of every source file under :data:`KEYED` (:func:`source_key`): an edit there selects a new
folder, and the kernels compile anew.

``import perifrac`` imports this module first, before any module with a jitted function, and
:func:`configure` runs once:

- a cache folder the user chose is left as it is, and is not keyed (an edit of the sources
  is then the user's to clear): ``NUMBA_CACHE_DIR``, or Numba's ``.numba_config.yaml``, or
  ``numba.config.CACHE_DIR`` set before ``import perifrac`` (whatever gives
  ``numba.config.CACHE_DIR`` a value);
- otherwise ``numba.config.CACHE_DIR`` becomes ``<root>/perifrac/numba/<key>``, with root
  ``$XDG_CACHE_HOME`` or ``~/.cache``, or, where that cannot be written,
  ``<temporary folder>/perifrac-<uid>/numba/<key>`` (a folder of this user's alone);
- where neither can be written, perifrac's functions compile without a cache (Numba would
  otherwise fall back to the unkeyed ``__pycache__`` folders, or, with none writable, fail
  with "cannot cache function"), and a warning says so.

No environment variable is set (``import perifrac`` leaves the environment as it is): the
setting is ``numba.config``'s, so it holds for every function compiled with ``cache=True`` in
this process from then on, other packages' too. Numba reads its configuration from the
environment again when a ``NUMBA_`` variable changes, which resets the setting for functions
decorated after that; perifrac's are all decorated during ``import perifrac``. Old folders are
not removed: delete ``~/.cache/perifrac/numba`` to reclaim the space.
"""

from __future__ import annotations

import hashlib
import os
import stat
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

#: the package's folder
PACKAGE = Path(__file__).resolve().parent
#: the folders whose source a compiled kernel may inline (``damage/`` may not exist yet)
KEYED = ("material", "damage", "kernels", "bonds")
#: hex digits of the SHA-256 that name the folder: 64 bits, so two trees of the sources
#: collide with odds of about 1e-19 (the birthday bound 2^-64)
KEY_CHARS = 16
#: the folder under the user's cache root, and under this user's temporary one
USER_FOLDER = ("perifrac", "numba")
TEMPORARY_FOLDER = ("numba",)
#: permission bits a shared temporary folder's ``perifrac-<uid>`` may not have: group and
#: others writing (they could plant a cache index, which Numba unpickles)
FOREIGN_WRITE = 0o022


@dataclass(frozen=True)
class CacheChoice:
    """Where Numba caches perifrac's kernels in this process.

    Attributes
    ----------
    folder
        ``numba.config.CACHE_DIR``, or None when perifrac's functions compile without a cache.
    how
        ``user`` (the user's choice, left as it is), ``keyed`` (under the user's cache root),
        ``temporary`` (under the temporary folder) or ``off``.
    """

    folder: str | None
    how: str


def source_key(package: Path = PACKAGE, folders: tuple[str, ...] = KEYED) -> str:
    """The hash that names the cache folder: SHA-256 over the path (relative to
    ``package``), size and bytes of every ``*.py`` file under ``folders``, in sorted order,
    as :data:`KEY_CHARS` hex digits. A folder that does not exist adds nothing. About 2 ms
    for perifrac's 27 files (measured on the 2-core x86_64 test machine)."""
    digest = hashlib.sha256()
    for name in folders:
        folder = package / name
        if not folder.is_dir():
            continue
        for path in sorted(folder.rglob("*.py")):
            data = path.read_bytes()
            digest.update(f"{path.relative_to(package).as_posix()}\0{len(data)}\0".encode())
            digest.update(data)
    return digest.hexdigest()[:KEY_CHARS]


def _user_root() -> Path | None:
    """``$XDG_CACHE_HOME`` (when absolute, as the XDG spec asks), else ``~/.cache``; None
    where there is no home."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if xdg and os.path.isabs(xdg):
        return Path(xdg)
    try:
        return Path.home() / ".cache"
    except (RuntimeError, KeyError):  # no HOME and no password entry
        return None


def _temporary_root() -> Path | None:
    """This user's own folder in the temporary folder, ``perifrac-<uid>``; None where there
    is no temporary folder."""
    try:
        base = Path(tempfile.gettempdir())
    except OSError:  # FileNotFoundError: no usable temporary directory
        return None
    user = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    return base / f"perifrac-{user}"


def candidates(key: str) -> list[tuple[Path, Path | None, str]]:
    """The cache folders to try, in order, each as (folder, its private top or None, how)."""
    out = []
    user = _user_root()
    if user is not None:
        out.append((user.joinpath(*USER_FOLDER, key), None, "keyed"))
    temporary = _temporary_root()
    if temporary is not None:
        out.append((temporary.joinpath(*TEMPORARY_FOLDER, key), temporary, "temporary"))
    return out


def _private(top: Path) -> bool:
    """Create ``top`` for this user alone, or check that an existing one is: a folder, not a
    link, owned by this user, which no one else may write into."""
    top.mkdir(mode=0o700, exist_ok=True)  # rwx for the owner alone (chmod(2))
    st = top.lstat()
    if not stat.S_ISDIR(st.st_mode):  # a link or a file
        return False
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return False
    return not st.st_mode & FOREIGN_WRITE


def usable(folder: Path, top: Path | None = None) -> bool:
    """Whether Numba can cache in ``folder``: created if need be (``top``, when given, for this
    user alone, :func:`_private`) and a file written there, as Numba itself checks
    (``numba.core.caching._CacheLocator.ensure_cache_path``)."""
    try:
        if top is not None and not _private(top):
            return False
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _compile_without_cache() -> None:
    """Let perifrac's functions compile without a cache, whatever their ``cache=True``: the
    dispatcher of a function from a ``perifrac`` module keeps Numba's null cache. Other
    packages' functions are left to Numba."""
    from numba.core.dispatcher import Dispatcher

    enable = Dispatcher.enable_caching
    if getattr(enable, "perifrac_off", False):
        return

    def enable_caching(self) -> None:
        if getattr(self.py_func, "__module__", "").partition(".")[0] != "perifrac":
            enable(self)

    enable_caching.perifrac_off = True
    Dispatcher.enable_caching = enable_caching


def _foreign(t) -> bool:
    """Whether the Numba type ``t`` names a class from outside perifrac: a NamedTuple of a
    material, a damage model or a bundle defined elsewhere (a user's script, the tests)."""
    from numba.core import types

    if isinstance(t, types.BaseNamedTuple):
        module = getattr(t.instance_class, "__module__", "") or ""
        return module.partition(".")[0] != "perifrac" or any(_foreign(e) for e in t.types)
    if isinstance(t, types.BaseTuple):
        return any(_foreign(e) for e in t.types)
    return False


def _keep_indexes_loadable() -> None:
    """Keep every process able to read perifrac's cache indexes.

    Numba keeps one index per cached function, a pickle of every signature compiled, and a
    process that cannot import a class named there cannot read the index at all
    (``ModuleNotFoundError`` when it loads the function). A perifrac kernel compiled for a
    material defined outside perifrac (a user's, the tests' spring) is therefore not saved:
    it compiles anew in each process that uses it. An index that still cannot be read (one
    written before this rule, or naming a class since renamed) counts as empty, as an
    obsolete one does, and is rewritten."""
    import pickle

    from numba.core import caching

    save = caching.Cache.save_overload
    if getattr(save, "perifrac_guard", False):
        return

    def save_overload(self, sig, data) -> None:
        module = getattr(self._py_func, "__module__", "") or ""
        args = getattr(sig, "args", sig)
        if module.partition(".")[0] == "perifrac" and any(_foreign(t) for t in args):
            return
        save(self, sig, data)

    load = caching.IndexDataCacheFile._load_index

    def load_index(self) -> dict:
        try:
            return load(self)
        except (ImportError, AttributeError, EOFError, pickle.UnpicklingError):
            if "perifrac" in Path(self._index_path).parts:  # perifrac's folder or sources
                return {}
            raise

    save_overload.perifrac_guard = True
    caching.Cache.save_overload = save_overload
    caching.IndexDataCacheFile._load_index = load_index


def configure(tries: list[tuple[Path, Path | None, str]] | None = None) -> CacheChoice:
    """Point ``numba.config.CACHE_DIR`` at the keyed folder (see the module docstring).

    Parameters
    ----------
    tries
        The folders to try, as :func:`candidates` gives them (its value by default).

    Returns
    -------
    CacheChoice
        Where perifrac's kernels are cached.
    """
    import numba

    if numba.config.CACHE_DIR:
        return CacheChoice(str(numba.config.CACHE_DIR), "user")
    for folder, top, how in candidates(source_key()) if tries is None else tries:
        if usable(folder, top):
            numba.config.CACHE_DIR = str(folder)
            return CacheChoice(str(folder), how)
    _compile_without_cache()
    warnings.warn(
        "perifrac: no folder for Numba's cache can be written (~/.cache, the temporary "
        "folder); the kernels compile in every process (set NUMBA_CACHE_DIR to cache them)",
        RuntimeWarning,
        stacklevel=2,
    )
    return CacheChoice(None, "off")


def compiled(stem: str, choice: CacheChoice | None = None) -> bool:
    """Whether the cache holds a compiled function of the kernel module ``stem`` (a Numba
    index ``<stem>.<function>-<line>.py<ver>.nbi`` in one of the folder's per-package
    folders): False on a first run, when the kernels compile (about a minute on 2 cores).
    A cache the user chose counts as compiled (its layout is Numba's own, and unknown)."""
    choice = CACHE if choice is None else choice
    if choice.folder is None:
        return False
    if choice.how == "user":
        return True
    try:
        return any(Path(choice.folder).glob(f"*/{stem}.*.nbi"))
    except OSError:
        return False


#: where this process caches perifrac's kernels
CACHE = configure()
_keep_indexes_loadable()
