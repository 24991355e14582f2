"""A softening law of a case (``material.damage.law``: bilinear, trilinear, exponential): its
stretches from ``tensile_strength`` and ``fracture_energy`` on the case's lattice
(:mod:`perifrac.material.softening`), each calibration made once per process."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from perifrac.damage.softening import Softening
from perifrac.errors import CaseError
from perifrac.material.softening import calibrate, family, plane_stretch
from perifrac.schema import Case

#: the calibrations made in this process, by the material's constants and the law's inputs
_MADE: dict[str, Softening] = {}


def _key(material, *inputs) -> str:
    """The constants of ``material`` that a calibration depends on (all its fields but the
    damage model and the per-bond or per-particle arrays), and ``inputs``."""
    own = tuple(
        (f.name, getattr(material, f.name))
        for f in dataclasses.fields(material)
        if f.name != "damage" and not isinstance(getattr(material, f.name), np.ndarray)
    )
    return repr((type(material).__name__, own, inputs))


def softening_damage(
    case: Case, material, energy_stretch: Callable[[object], float] | None = None
) -> Softening:
    """The softening law of ``case`` for ``material`` (its elastic constants final, its damage
    model a placeholder): s_y from ``material.tensile_strength`` on the lattice's uniaxial curve
    and s_c from the brittle s0 of ``fracture_energy``, ``energy_stretch(family)`` (None: the
    bond-based lattice plane's, :func:`perifrac.material.softening.plane_stretch`), each unless
    ``material.damage`` gives it."""
    m = case.material
    d = m.damage
    inputs = (m.tensile_strength, m.fracture_energy, d.elastic_limit, d.critical_stretch)
    key = _key(material, d.law, inputs, d.knee, d.decay, case.discretization.horizon_factor)
    if key in _MADE:
        return _MADE[key]
    fam = family(material, case.dim, case.discretization.horizon_factor)
    s0 = None
    if d.critical_stretch is None:
        if energy_stretch is None:
            s0 = plane_stretch(
                material, fam, case.discretization.horizon_factor, m.fracture_energy
            )
        else:
            s0 = energy_stretch(fam)
    try:
        law = calibrate(
            material,
            fam,
            d.law,
            m.tensile_strength,
            s0,
            elastic_limit=d.elastic_limit,
            critical=d.critical_stretch,
            knee=d.knee,
            decay=d.decay,
        )
    except ValueError as exc:
        raise CaseError("material.damage", d.law, str(exc)) from None
    _MADE[key] = law
    return law
