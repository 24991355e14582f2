"""Numba's cache keyed on the kernels' sources (perifrac/numba_cache.py): the key follows an
edit of any file a kernel may inline, the process caches in the keyed folder unless the user
chose one, and with no folder to write it compiles without a cache instead of failing."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import pytest

from perifrac import numba_cache
from perifrac.numba_cache import CacheChoice, configure, source_key, usable

ROOT = Path(__file__).resolve().parents[2]


def _copy_sources(to: Path) -> Path:
    """The keyed folders of the package, and solvers/ beside them, copied under ``to``."""
    for name in (*numba_cache.KEYED, "solvers"):
        folder = numba_cache.PACKAGE / name
        if folder.is_dir():
            shutil.copytree(folder, to / name, ignore=shutil.ignore_patterns("__pycache__"))
    return to


def test_the_key_follows_the_sources_a_kernel_inlines(tmp_path):
    copy = _copy_sources(tmp_path / "perifrac")
    key = source_key(copy)
    assert key == source_key()  # the same files at another place: the same key
    assert len(key) == numba_cache.KEY_CHARS and int(key, 16) >= 0

    law = copy / "material" / "bond_based.py"
    text = law.read_text()
    law.write_text(text.replace("return", "return  ", 1))  # an edit of a material's file
    assert source_key(copy) != key
    law.write_text(text)
    assert source_key(copy) == key

    (copy / "solvers" / "planted.py").write_text("X = 1\n")  # solvers/ is not inlined
    assert source_key(copy) == key
    (copy / "kernels" / "planted.py").write_text("X = 1\n")  # a new kernel file is
    assert source_key(copy) != key


def test_the_damage_folder_counts_once_it_exists(tmp_path):
    copy = _copy_sources(tmp_path / "perifrac")
    shutil.rmtree(copy / "damage", ignore_errors=True)
    key = source_key(copy)
    (copy / "damage").mkdir()
    assert source_key(copy) == key  # an empty folder adds nothing
    (copy / "damage" / "rule.py").write_text("X = 1\n")
    assert source_key(copy) != key


def test_an_unwritable_root_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    blocked = tmp_path / "a file"
    blocked.write_text("")  # no folder can be made under a file, whoever runs the test
    top = tmp_path / "tmp" / "perifrac-me"
    top.parent.mkdir()
    tries = [
        (blocked / "perifrac" / "numba" / "k", None, "keyed"),
        (top / "numba" / "k", top, "temporary"),
    ]
    got = configure(tries)
    assert got == CacheChoice(str(top / "numba" / "k"), "temporary")
    assert numba.config.CACHE_DIR == got.folder
    assert top.stat().st_mode & 0o777 == 0o700  # this user's alone (chmod(2))


def test_a_temporary_folder_others_may_write_is_refused(tmp_path):
    top = tmp_path / "perifrac-me"
    top.mkdir()
    top.chmod(0o777)  # rwx for all (chmod(2)): someone else could plant a cache index
    assert not usable(top / "numba" / "k", top)
    top.chmod(0o700)  # rwx for the owner alone
    assert usable(top / "numba" / "k", top)


def test_a_folder_the_user_chose_is_left_alone(monkeypatch, tmp_path):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "mine"))
    got = configure([(tmp_path / "keyed", None, "keyed")])
    assert got == CacheChoice(str(tmp_path / "mine"), "user")
    assert numba.config.CACHE_DIR == str(tmp_path / "mine")


def _python(code: str, tmp_path: Path, **env: str) -> dict:
    base = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "XDG_"))}
    base["PYTHONPATH"] = str(ROOT / "src")
    done = subprocess.run(
        [sys.executable, "-c", code],
        env={**base, **env},
        cwd=tmp_path,  # no .numba_config.yaml here
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


#: what a process reports of its cache: the setting, the choice, and the folder where Numba
#: put the cache of one of perifrac's kernels (its locator, fixed when the kernel was defined)
REPORT = (
    "import json, os, numba, perifrac\n"
    "from perifrac.kernels import sums\n"
    "print(json.dumps({'config': numba.config.CACHE_DIR,\n"
    "    'how': perifrac.numba_cache.CACHE.how,\n"
    "    'kernel': sums.acc_value._cache._impl.locator.get_cache_path(),\n"
    "    'env': os.environ.get('NUMBA_CACHE_DIR')}))\n"
)


def test_a_process_caches_in_the_keyed_folder(tmp_path):
    got = _python(REPORT, tmp_path, XDG_CACHE_HOME=str(tmp_path / "cache"))
    keyed = tmp_path / "cache" / "perifrac" / "numba" / source_key()
    assert got["config"] == str(keyed) and got["how"] == "keyed"
    assert Path(got["kernel"]).parent == keyed
    assert got["env"] is None  # the environment is left as it is


def test_a_process_keeps_the_numba_cache_dir_it_was_given(tmp_path):
    mine = tmp_path / "mine"
    got = _python(
        REPORT, tmp_path, XDG_CACHE_HOME=str(tmp_path / "cache"), NUMBA_CACHE_DIR=str(mine)
    )
    assert got["config"] == str(mine) and got["how"] == "user"
    assert Path(got["kernel"]).parent == mine
    assert not (tmp_path / "cache").exists()


def test_with_no_folder_to_write_perifrac_compiles_without_a_cache(tmp_path):
    """A function of a perifrac module keeps Numba's null cache (and is not refused with
    "cannot cache function"); another package's keeps Numba's own."""
    (tmp_path / "other.py").write_text(
        "import numba\n\n\n@numba.njit(cache=True)\ndef twice(x):\n    return 2 * x\n"
    )
    code = (
        "import json, sys, warnings, numba\n"
        "from pathlib import Path\n"
        "from perifrac import numba_cache\n"
        "numba.config.CACHE_DIR = ''\n"
        "blocked = Path('a file')\n"
        "blocked.write_text('')\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    choice = numba_cache.configure([(blocked / 'k', None, 'keyed')])\n"
        "def f(x):\n"
        "    return x + 1\n"
        "f.__module__ = 'perifrac.planted'\n"
        "mine = numba.njit(cache=True)(f)\n"
        "sys.path.insert(0, '.')\n"
        "import other\n"
        "print(json.dumps({'how': choice.how, 'folder': choice.folder,\n"
        "    'mine': type(mine._cache).__name__, 'value': mine(1),\n"
        "    'other': type(other.twice._cache).__name__,\n"
        "    'warned': [str(w.message) for w in caught]}))\n"
    )
    got = _python(code, tmp_path, XDG_CACHE_HOME=str(tmp_path / "cache"))
    assert got["how"] == "off" and got["folder"] is None
    assert got["mine"] == "NullCache" and got["value"] == 2
    assert got["other"] == "FunctionCache"
    assert len(got["warned"]) == 1 and "NUMBA_CACHE_DIR" in got["warned"][0]


@pytest.mark.parametrize("value", ["", "relative/path"])
def test_only_an_absolute_xdg_cache_home_counts(monkeypatch, value):
    monkeypatch.setenv("XDG_CACHE_HOME", value)
    monkeypatch.setenv("HOME", "/home/someone")
    assert numba_cache._user_root() == Path("/home/someone/.cache")
