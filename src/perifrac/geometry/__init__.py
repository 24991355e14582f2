"""Particles on a uniform lattice, named particle sets, pre-cracks and holes."""
