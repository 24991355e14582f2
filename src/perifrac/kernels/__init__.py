"""Numba kernels: bond forces with breaking, time stepping, damage and field estimates.

They take flat arrays and scalars only. Parallel loops run over particles, and each
particle sums its own bonds, so results do not depend on the thread count.
"""
