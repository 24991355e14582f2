"""The example case files, one per example of the paper's section 4, shipped with perifrac.

They are package data: a plain ``pip install`` has them, and ``perifrac verify`` reads them
from here. In a clone of the repository, ``examples/`` at the top level is a link to this
folder, so ``perifrac run examples/cantilever_elastic.yaml`` works there; elsewhere::

    import perifrac.examples
    perifrac.examples.path("cantilever_elastic")  # the installed file's path
"""

from __future__ import annotations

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
        raise CaseError("CASE", name, f"must be one of the examples {known}")
    # a regular package installed as files (perifrac is not zip-safe): a real path
    return Path(str(resources.files(__name__).joinpath(name + SUFFIX)))
