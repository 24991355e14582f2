"""Damage models: how a bond loses its force, and what it remembers of its past.

A damage model (:class:`~perifrac.damage.interface.DamageModel`) is a part of a material
(``material.damage``). It judges every bond entry in the material's own force loop, through
the Numba-level seam of :mod:`perifrac.damage.interface` (:func:`bond_fails`,
:func:`damaged_coef`), declares the per-bond and per-particle history it keeps
(:class:`~perifrac.damage.interface.HistoryField`), which the solvers' states hold, the
checkpoints write and the critical-load search copies and restores, and may run a pass of its
own after each explicit step.

The models: :mod:`~perifrac.damage.critical_stretch` (the paper's Eq. 6, one s0 or one per
bond entry: material blocks' interface rules; no-fail sets and blocks are unbreakable bond
states it never breaks), :mod:`~perifrac.damage.lammps` (LAMMPS ``peri/pmb``'s rule) and
:mod:`~perifrac.damage.softening` (bilinear, trilinear and exponential softening bonds).
"""
