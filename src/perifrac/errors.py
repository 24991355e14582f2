"""Errors that perifrac reports to the user as one line (a case with several problems: one
line each, :class:`CaseErrors`)."""

from __future__ import annotations

import reprlib


class _Missing:
    """The value of a key that was not given."""

    def __repr__(self) -> str:
        return "nothing"


MISSING = _Missing()

#: the longest value an error line shows, characters: long enough for a run directory's path
#: (pytest's temporary ones run to about 120), short enough that a line stays readable
MAX_SHOWN = 200

_SHORT = reprlib.Repr()
# bounds on what reprlib expands at all, so that a value holding a huge (or alias-shared)
# structure costs microseconds to show: a few items of each container, three levels deep
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxtuple, _SHORT.maxdict = 3, 6, 6, 4
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = MAX_SHOWN, MAX_SHOWN, MAX_SHOWN


def shown(value: object) -> str:
    """``repr(value)`` cut to at most :data:`MAX_SHOWN` characters, ending in ``...`` if cut."""
    text = repr(value) if isinstance(value, _Missing) else _SHORT.repr(value)
    return text if len(text) <= MAX_SHOWN else text[: MAX_SHOWN - 3] + "..."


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
        super().__init__(f"{key}: got {shown(value)}; {allowed}")


#: the most problems of one case that one report lists, a line each: enough for a case
#: written from scratch (a few misnamed material keys, a few list items), short enough to
#: read on one screen; the rest are counted in one more line
MAX_PROBLEMS = 10


class CaseErrors(CaseError):
    """Several problems of one case, found together (the schema's checks): a
    :class:`CaseError` whose ``key``, ``value`` and ``allowed`` are the first problem's, so
    that a reader of the first line sees what a single problem would show.

    ``str()`` is one line per problem, at most :data:`MAX_PROBLEMS`, and then one line
    counting those left out.

    Parameters
    ----------
    problems
        Each problem, in the order found; two at least.
    """

    def __init__(self, problems: list[CaseError]):
        first = problems[0]
        super().__init__(first.key, first.value, first.allowed)
        self.problems = list(problems)
        lines = [str(p) for p in problems[:MAX_PROBLEMS]]
        if len(problems) > MAX_PROBLEMS:
            lines.append(f"case: got {len(problems)} problems; the first {MAX_PROBLEMS} are shown")
        self.args = ("\n".join(lines),)


class CaseWarning(UserWarning):
    """A case that is valid but implausible (units, resolution, no load): it still runs."""


class DivergenceError(RuntimeError):
    """A run produced non-finite or runaway displacements."""

    def __init__(self, step: int, particles: list[int], reason: str):
        self.step = step
        self.particles = particles
        self.reason = reason
        shown = ", ".join(str(p) for p in particles[:5])
        where = f" (particles {shown})" if particles else ""  # none: an impactor's
        super().__init__(f"diverged at step {step}: {reason}{where}")


class Interrupted(RuntimeError):
    """A run stopped by SIGINT or SIGTERM after writing a checkpoint (``written``), or with
    none to write, having no run directory."""

    def __init__(self, step: int, written: bool = True):
        self.step = step
        self.written = written
        what = "checkpoint written" if written else "no checkpoint written (no run directory)"
        super().__init__(f"interrupted at step {step}; {what}")


class OutputError(OSError):
    """An output could not be written: the disk is full, a permission is missing, or a symlink
    stands where perifrac writes. The files written before it are kept as they were."""

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"
