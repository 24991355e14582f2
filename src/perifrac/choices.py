"""Named choices of the case file whose implementations live above the input layer.

The schema (:mod:`perifrac.schema`) validates these names; the modules that act on them keep
importing them from where they are implemented (:mod:`perifrac.bonds.volumes`,
:mod:`perifrac.material.surface`). The names live here so that the schema imports no layer
above its own (``docs/architecture.md``, ``tests/unit/test_architecture.py``).
"""

from __future__ import annotations

#: the rules of ``material.partial_volume`` (paper Eq. 21; :mod:`perifrac.bonds.volumes`)
PARTIAL_VOLUME_RULES = ("paper-current", "paper-reference", "none")

#: the rules of ``material.surface_correction`` (:mod:`perifrac.material.surface`)
SURFACE_CORRECTIONS = ("none", "energy")

#: the names of ``material.kernel``: the micro-modulus shapes of
#: :mod:`perifrac.material.kernels`, whose ``register_kernel`` adds each name here (the two
#: built in are the paper's, Eq. 7 and 9; ``tests/unit/material`` checks the two registries
#: agree)
KERNEL_NAMES: set[str] = {"constant", "quartic"}


def register_kernel_name(name: str) -> None:
    """Let ``material.kernel`` name ``name`` (:func:`perifrac.material.kernels.register_kernel`
    calls it)."""
    KERNEL_NAMES.add(name)
