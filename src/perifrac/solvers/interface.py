"""What every solver supplies: the :class:`Solver` protocol, and :class:`Work`, the unit of
its cost estimate.

A solver is a class registered under its ``solver.type`` (:mod:`perifrac.solvers.registry`).
The run driver (:mod:`perifrac.run`) and the resource guards (:mod:`perifrac.resources`) know
solvers only through this protocol: class attributes and class methods say what a case of the
solver needs before anything is built, and an instance, built from ``(model, state)``, solves.
The quasi-static solvers share their part in :class:`perifrac.solvers.quasi_static.QuasiStatic`
and add ``equilibrate`` and ``increment_bound`` for the loading procedures of
:mod:`perifrac.loading` (see ``docs/solvers.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Protocol

if TYPE_CHECKING:
    import numpy as np
    from pydantic import BaseModel

    from perifrac.model import Model
    from perifrac.solvers.state import State


@dataclass(frozen=True)
class Work:
    """One part of a run's work: the key that asks for it, its value, the bond-entry updates
    and how they were counted (for the error line)."""

    key: str
    value: object
    updates: float
    how: str


class Solver(Protocol):
    """The contract of a solver.

    Attributes
    ----------
    tag
        Its ``solver.type``, the schema's discriminator.
    schema
        The schema class of its ``solver`` mapping (a member of :data:`perifrac.schema.Solver`).
    progress_unit
        What its progress bar counts (``step``, ``load``).
    bytes_per_entry
        Memory it needs beyond the model's, bytes per bond entry (:mod:`perifrac.resources`).
    """

    tag: ClassVar[str]
    schema: ClassVar[type[BaseModel]]
    progress_unit: ClassVar[str]
    bytes_per_entry: ClassVar[int]

    def __init__(self, model: Model, state: State) -> None:
        """Set up for ``model`` (its arrays, factorisations ...), from ``state``."""

    def solve(self, state: State, recorder) -> str:
        """Run the case's whole solve from ``state``, in place; returns the run status
        (``completed``, ``failed`` ...).

        It records through ``recorder`` (:class:`perifrac.run.Recorder`): history rows and
        frames (``sample``), the loop positions a checkpoint resumes from (``loop`` and
        ``take``), and safe points where a checkpoint may be written or the run interrupted
        (``safe_point``)."""

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        """The solver's own arrays a checkpoint must hold to resume it, by name (ADR's
        velocity and previous force; {} for a solver whose state is all in ``State``). The
        arrays are written as they are when a checkpoint is due, so the dict may be built
        once."""

    def restore_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        """Put back the arrays of :meth:`checkpoint_arrays` from a checkpoint (``arrays``
        holds them by name, with their shapes checked; {} when not resuming)."""

    @classmethod
    def check_ranks(cls, spec: BaseModel, ranks: int) -> None:
        """Raise a CaseError if the solver cannot run on ``ranks`` MPI ranks."""

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Raise a CaseError on what the built model shows the case cannot do (checked by
        :func:`perifrac.run.prepare` before anything is written)."""

    @classmethod
    def initial_load_factor(cls, spec: BaseModel) -> float:
        """The load factor of the initial state."""

    @classmethod
    def increments(cls, model: Model, dt: float) -> int | None:
        """The step loading's increments once split as the solver needs (None: it has no
        step loading)."""

    @classmethod
    def step_bound(cls, model: Model, dt: float) -> int:
        """The most steps (``state.step``) a run of the case can take."""

    @classmethod
    def work(
        cls, spec: BaseModel, entries: float, dt: float | None, increments: int | None
    ) -> list[Work]:
        """The bond-entry updates a run asks for, part by part (see
        :func:`perifrac.resources.work_parts` for the arguments)."""
