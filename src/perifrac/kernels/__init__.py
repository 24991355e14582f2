"""Numba kernels: forces with breaking, time stepping, damage and field estimates.

They take arrays, scalars and named bundles of them (NamedTuples), and call the material's
force through :func:`perifrac.material.interface.particle_force`. Parallel loops run over
particles, and each particle sums its own bonds, so results do not depend on the thread count.
"""
