"""Micro-modulus shape functions g(xi/delta), registered by name.

A kernel is the dimensionless shape g(x), x = |xi| / delta in [0, 1], of the micro-modulus
c(xi) = c0 * g(xi / delta) (paper Eq. 7 and 9). New kernels are added with
:func:`register_kernel`; their c0 and energy-based s0 follow from the integrals in
:mod:`perifrac.material.constants`, so nothing else has to change.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from perifrac.choices import register_kernel_name


@dataclass(frozen=True)
class Kernel:
    """A named micro-modulus shape.

    Parameters
    ----------
    name
        Registry name, used in case files (``material.kernel``).
    shape
        Vectorised g(x) for x = |xi| / delta, shape (n,) -> (n,), dimensionless.
    paper_c0
        Closed-form c0 of the paper in plane stress, as c0 * delta^3 / E, or None.
    """

    name: str
    shape: Callable[[np.ndarray], np.ndarray]
    paper_c0: float | None = None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.where(x <= 1.0, self.shape(x), 0.0)


KERNELS: dict[str, Kernel] = {}


def register_kernel(kernel: Kernel) -> Kernel:
    """Add a kernel to the registry under its name, and its name to those ``material.kernel``
    takes (:data:`perifrac.choices.KERNEL_NAMES`), and return it."""
    KERNELS[kernel.name] = kernel
    register_kernel_name(kernel.name)
    return kernel


# paper Eq. (7): g = 1 inside the horizon; c0 = 9E / (pi delta^3), Eq. (10)
register_kernel(Kernel("constant", lambda x: np.ones_like(x), paper_c0=9.0 / np.pi))
# paper Eq. (9): g = (1 - (xi/delta)^2)^2; c0 = 315E / (8 pi delta^3), Eq. (11)
register_kernel(Kernel("quartic", lambda x: (1.0 - x * x) ** 2, paper_c0=315.0 / (8.0 * np.pi)))


def get_kernel(name: str) -> Kernel:
    """Look a kernel up by name; raises KeyError listing the known names."""
    try:
        return KERNELS[name]
    except KeyError:
        raise KeyError(f"unknown kernel {name!r}; known: {sorted(KERNELS)}") from None
