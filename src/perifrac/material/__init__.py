"""Micro-modulus kernels, calibration constants and critical stretch."""

from perifrac.material.constants import (
    POISSON,
    critical_stretch,
    micromodulus_constant,
)
from perifrac.material.kernels import KERNELS, Kernel, register_kernel

__all__ = [
    "KERNELS",
    "POISSON",
    "Kernel",
    "critical_stretch",
    "micromodulus_constant",
    "register_kernel",
]
