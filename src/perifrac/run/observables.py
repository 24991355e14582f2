"""Whole-body readings of a model that may be split over MPI ranks: the total load, probe
means, support reactions, and the owned rows gathered on rank 0."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from perifrac.geometry.lattice import integrate
from perifrac.solvers.forcing import current_force

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.solvers.state import State

COMPONENTS = "xyz"


def total_load(model: Model) -> np.ndarray:
    """Sum of the scaled external forces over the whole body at lambda = 1, shape (d,), N."""
    return model.comm.sum(model.conditions.total_load(model.weights))


def whole_body(model: Model, *arrays: np.ndarray) -> list:
    """The owned rows of each array from every rank, in global order, on rank 0; None
    elsewhere. A serial run returns the arrays as they are."""
    return [model.gather_owned(a) for a in arrays]


def probes(model: Model, u: np.ndarray) -> dict[str, dict[str, float]]:
    """Mean displacement of each probe's particles, m."""
    if model.distributed:
        comm = model.comm
        counts = model.partition.probe_counts
        return {
            name: {
                f"u{COMPONENTS[a]}": comm.sum(float(u[idx, a].sum())) / counts[name]
                for a in range(u.shape[1])
            }
            for name, idx in model.probes.items()
        }
    return {
        name: {f"u{COMPONENTS[a]}": float(u[idx, a].mean()) for a in range(u.shape[1])}
        for name, idx in model.probes.items()
    }


def reactions(
    model: Model, state: State, force: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """Force the supports exert on the body, per constrained set, shape (d,), N; ``force``
    is L u at the state (:func:`~perifrac.solvers.forcing.current_force`), evaluated here
    where None."""
    m = model
    f = current_force(m, state) if force is None else force
    c = m.conditions
    b = state.load_factor * c.b_load + c.b_const
    out = {}
    for name, dof in m.conditions.supports.items():
        if m.lattice.volumes is None:  # a lattice: the sum times V, its bits kept
            out[name] = -m.comm.sum(np.where(dof, f + b, 0.0).sum(axis=0)) * m.volume
        else:
            out[name] = -m.comm.sum(integrate(np.where(dof, f + b, 0.0), m.weights))
    return out
