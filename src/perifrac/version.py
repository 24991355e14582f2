"""The package version (pyproject.toml's ``version``; tests/unit/test_packaging.py checks they
agree). A module of its own, so that every layer can name it without importing the package's
top-level API."""

__version__ = "0.1.0"
