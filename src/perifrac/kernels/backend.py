"""The kernels the solvers call, gathered in one object: a backend.

The solvers never import a kernel module; they call the kernels of the model's backend
(:attr:`perifrac.model.Model.kernels`). :data:`NUMBA` is the CPU backend, the Numba kernels
of :mod:`perifrac.kernels.forces` and :mod:`perifrac.kernels.adr`. Another backend (a GPU,
say) is a :class:`Backend` of functions with the same signatures, taking the same bundles
and giving the same results, and a model built with it (``dataclasses.replace(model,
kernels=...)``) runs every solver on it. The output fields (damage, strain, stress) are
computed once per frame and stay on the CPU.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from perifrac.kernels import adr, forces


class Backend(NamedTuple):
    """The kernels of one backend, each with the signature of the Numba kernel of the same
    name.

    Attributes
    ----------
    name
        What ``info`` and the summary call it.
    central_difference_steps, internal_force, break_bonds, rows_force
        The explicit step loop, L u without breaking, breaking at a displacement, and L u
        on some particles alone (:mod:`perifrac.kernels.forces`).
    adr_steps, adr_forces, adr_update
        The ADR step loop and the two halves of one step (:mod:`perifrac.kernels.adr`).
    material_first_pass
        The material's first pass alone, which a rank of a parallel run calls before it
        exchanges the pass's output (:mod:`perifrac.kernels.forces`).
    """

    name: str
    central_difference_steps: Callable
    internal_force: Callable
    break_bonds: Callable
    rows_force: Callable
    adr_steps: Callable
    adr_forces: Callable
    adr_update: Callable
    material_first_pass: Callable


#: the CPU backend: the Numba kernels
NUMBA = Backend(
    name="numba",
    central_difference_steps=forces.central_difference_steps,
    internal_force=forces.internal_force,
    break_bonds=forces.break_bonds,
    rows_force=forces.rows_force,
    adr_steps=adr.adr_steps,
    adr_forces=adr.adr_forces,
    adr_update=adr.adr_update,
    material_first_pass=forces.material_first_pass,
)
