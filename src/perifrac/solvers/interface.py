"""What every solver supplies: the :class:`Solver` protocol, its two kinds
:class:`TimeStepping` and :class:`Equilibrium`, and :class:`Work`, the unit of its cost
estimate.

A solver is a class registered under its ``solver.type`` (:mod:`perifrac.solvers.registry`).
The run driver (:mod:`perifrac.run`) and the resource guards (:mod:`perifrac.resources`) know
solvers only through this protocol: class attributes and class methods say what a case of the
solver needs before anything is built, ``init`` builds the solver's own state dataclass (a
:class:`~perifrac.solvers.state.State`), which is all a checkpoint holds of it, and an
instance, built from the model, solves. The quasi-static solvers share their part in
:class:`perifrac.solvers.quasi_static.QuasiStaticSolver` and keep :class:`Equilibrium` for the
loading procedures of :mod:`perifrac.loading` (see ``docs/solvers.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Protocol

if TYPE_CHECKING:
    from pydantic import BaseModel

    from perifrac.model import Model
    from perifrac.solvers.forcing import Outcome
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
    pseudo_period
        None for a solver that steps in physical time and integrates a velocity condition
        (explicit dynamics); for a quasi-static one, the pseudo-time of its loading per unit
        load factor (s), over which a velocity condition is a displacement rate: u = v lambda
        pseudo_period (:meth:`perifrac.conditions.Conditions.fold_rates`).
    takes_contact
        Whether it moves indenters and short-range contact in time (:mod:`perifrac.contact`);
        a case with them and another solver is refused.
    takes_platens
        Whether it takes impactors of prescribed velocity as platens in pseudo-time
        (:class:`perifrac.contact.Platens`, the static solver), though not ``takes_contact``.
    """

    tag: ClassVar[str]
    schema: ClassVar[type[BaseModel]]
    progress_unit: ClassVar[str]
    bytes_per_entry: ClassVar[int]
    pseudo_period: ClassVar[float | None]
    takes_contact: ClassVar[bool]
    takes_platens: ClassVar[bool]

    @classmethod
    def init(cls, model: Model, dt: float) -> State:
        """The run's initial state, of the solver's own state dataclass (a subclass of
        :class:`~perifrac.solvers.state.State`: central differences add u^{n-1}, ADR its
        velocity and previous force), at time step ``dt`` (s) and the initial load factor.

        A checkpoint holds exactly the state's kept fields (:func:`perifrac.solvers.state.kept`)
        and the loop positions, so resuming puts them back into a fresh ``init`` state."""

    def __init__(self, model: Model) -> None:
        """Set up for ``model`` (its arrays, factorisations ...); nothing a checkpoint must
        hold lives here."""

    def solve(self, state: State, recorder) -> str:
        """Run the case's whole solve from ``state`` (of :meth:`init`, or put back from a
        checkpoint), in place; returns the run status (``completed``, ``failed`` ...).

        It records through ``recorder`` (:class:`perifrac.run.Recorder`): history rows and
        frames (``sample``), the loop positions a checkpoint resumes from (``loop`` and
        ``take``), and safe points where a checkpoint may be written or the run interrupted
        (``safe_point``)."""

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

    @classmethod
    def matrix_reach(cls, spec: BaseModel, tangent_reach: float) -> float:
        """How far apart, in horizons, the particles its matrix couples lie, for a case's
        ``solver`` mapping ``spec`` and a material whose assembled tangent couples particles
        ``tangent_reach`` horizons apart (its factory's,
        :attr:`perifrac.build.materials.base.MaterialFactory.tangent_reach`): 1 where the
        matrix has the bonds' own pattern. :func:`perifrac.resources.estimate` counts the
        entries that ``bytes_per_entry`` applies to over a family of that reach."""


class TimeStepping(Solver, Protocol):
    """An explicit solver: ``solve`` advances the state in time."""

    def advance(self, state: State, nsteps: int, recorder) -> None:
        """``nsteps`` time steps in place (``state.step`` grows by ``nsteps``), the load
        factor following the case's schedule, with safe points between calls of bounded wall
        time (never after the last step: the caller decides there)."""


class Equilibrium(Solver, Protocol):
    """A quasi-static solver: :mod:`perifrac.loading` drives ``equilibrate`` load by load."""

    def equilibrate(self, state: State, lam: float, recorder, cap: int | None) -> Outcome:
        """Bring ``state`` to equilibrium (paper Eq. 19) at load factor ``lam``, in place,
        bonds breaking as they will; more than ``cap`` bonds broken counts as failure (None:
        no cap). Publishes its loop position (``recorder.loop["equilibrate"]``) before each
        safe point."""

    def increment_bound(self, state: State) -> float:
        """The largest load-factor increment one ``equilibrate`` may take (inf: any);
        :mod:`perifrac.loading` splits larger ones."""


class SolverBase:
    """The defaults a solver class may keep: a case of it runs on any number of ranks, and the
    built model shows nothing it cannot do. A solver with a limit overrides these."""

    @classmethod
    def check_ranks(cls, spec: BaseModel, ranks: int) -> None:
        """Accept every rank count."""

    takes_contact = False
    takes_platens = False

    @classmethod
    def check(cls, model: Model, dt: float) -> None:
        """Accept every model."""

    @classmethod
    def matrix_reach(cls, spec: BaseModel, tangent_reach: float) -> float:
        """The bonds' own pattern."""
        return 1.0
