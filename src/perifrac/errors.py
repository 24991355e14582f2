"""Errors that perifrac reports to the user as one line."""

from __future__ import annotations


class _Missing:
    """The value of a key that was not given."""

    def __repr__(self) -> str:
        return "nothing"


MISSING = _Missing()


class CaseError(ValueError):
    """Bad input: names the key, the value and what is allowed.

    Parameters
    ----------
    key
        Dotted path of the offending key, e.g. ``discretization.dx``.
    value
        The value that was given.
    allowed
        What would have been accepted.
    """

    def __init__(self, key: str, value: object, allowed: str):
        self.key = key
        self.value = value
        self.allowed = allowed
        super().__init__(f"{key}: got {value!r}; {allowed}")


class DivergenceError(RuntimeError):
    """A run produced non-finite or runaway displacements."""

    def __init__(self, step: int, particles: list[int], reason: str):
        self.step = step
        self.particles = particles
        self.reason = reason
        shown = ", ".join(str(p) for p in particles[:5])
        super().__init__(f"diverged at step {step}: {reason} (particles {shown})")


class Interrupted(RuntimeError):
    """A run stopped by SIGINT or SIGTERM after writing a checkpoint."""

    def __init__(self, step: int):
        self.step = step
        super().__init__(f"interrupted at step {step}; checkpoint written")


class OutputError(OSError):
    """A run could not write an output (a full disk while checkpointing ...); the previous
    checkpoint is kept. Reported as one line; the run stops."""

    def __init__(self, path: str, exc: OSError, kept: str):
        self.path = path
        super().__init__(exc.errno, f"cannot write {path}: {exc.strerror or exc}; {kept}")

    def __str__(self) -> str:
        return self.strerror
