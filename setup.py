"""perifrac's build: pyproject.toml holds everything but one step, the documentation.

The pages of ``docs/*.md``, the repository's one copy, are copied into the build as
``perifrac/docs/*.md``, so that a wheel (and every ``pip install`` from the sources or an
sdist, which ``MANIFEST.in`` gives the pages) ships them for ``perifrac docs``
(:mod:`perifrac.manual`). An editable install reads ``docs/`` where it is.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

#: the repository's pages, and where the package holds them
DOCS = Path(__file__).resolve().parent / "docs"
PACKAGE_DOCS = Path("perifrac", "docs")


class BuildWithDocs(build_py):
    """``build_py``, then the pages copied beside the package's modules."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):  # the pages are read from docs/ itself
            return
        target = Path(self.build_lib) / PACKAGE_DOCS
        self.mkpath(str(target))
        for page in sorted(DOCS.glob("*.md")):
            self.copy_file(str(page), str(target / page.name))


setup(cmdclass={"build_py": BuildWithDocs})
