"""The lattice's own properties at a case's horizon factor, as records: its moduli against the
isotropic continuum, and the fracture energy its bonds hold across a lattice line against G0.

They take no run (perifrac.material.calibration computes them from the kernel and m), and they
are records so that REPORT.md can quote them like any other number of the run.
"""

from __future__ import annotations

from perifrac.material.calibration import (
    axial_modulus,
    continuum_moduli,
    discrete_fracture_energy,
    discrete_moduli,
)
from perifrac.material.constants import critical_stretch
from perifrac.material.kernels import get_kernel
from perifrac.schema import Case
from perifrac.verify.records import Record

#: the source the lattice records name
SOURCE = "isotropic continuum, plane stress, nu = 1/3"
#: the s0 sources of the fracture-energy records: the paper's Eq. 14 and the exact Eq. 13
S0_SOURCES = {"paper": "the paper's s0", "energy": "the exact Eq. 13 s0"}


def _suffix(case: Case) -> str:
    m = case.discretization.horizon_factor
    return case.material.kernel + (f", m = {m:g}" if m != 3 else "")


def moduli(name: str, case: Case) -> list[Record]:
    """E_x / E, G / G and C12 / C11 of an interior particle of ``case``'s lattice (c0 from the
    continuum energy match), beside the continuum's 1, 1 and 1/3, as records of ``name``."""
    mat = case.material
    d = discrete_moduli(
        get_kernel(mat.kernel), case.dimension, case.discretization.horizon_factor,
        mat.partial_volume,
    )  # fmt: skip
    c = continuum_moduli(case.dimension, 1.0)
    common = dict(
        case=name, paper=None, reference_source=SOURCE, dx=case.discretization.dx, solver="-",
        wall_time_s=0.0, unit="1", note="perifrac.material.calibration, no run",
    )  # fmt: skip
    tag = _suffix(case)
    return [
        Record(quantity=f"lattice E_x / E ({tag})", ours=axial_modulus(d, case.dim),
               reference=1.0, **common),
        Record(quantity=f"lattice G / G ({tag})", ours=d["C66"] / c["C66"], reference=1.0,
               **common),
        Record(quantity=f"lattice Poisson's ratio C12 / C11 ({tag})", ours=d["C12"] / d["C11"],
               reference=c["C12"] / c["C11"], **common),
    ]  # fmt: skip


def fracture_energy(name: str, case: Case) -> list[Record]:
    """The energy of the bonds across a lattice line, each at s0, over G0, for each of
    :data:`S0_SOURCES` (the continuum's is G0 itself), as records of ``name``."""
    mat = case.material
    kernel = get_kernel(mat.kernel)
    m = case.discretization.horizon_factor
    dx = case.discretization.dx
    records = []
    for src, label in S0_SOURCES.items():
        s0 = critical_stretch(
            src, kernel=kernel, dimension=case.dimension, youngs_modulus=mat.youngs_modulus,
            horizon=m * dx, fracture_energy=mat.fracture_energy, tensile_strength=None,
            value=None,
        )  # fmt: skip
        g = discrete_fracture_energy(
            kernel, case.dimension, m, s0, mat.partial_volume, mat.youngs_modulus, dx
        )
        records.append(
            Record(
                case=name,
                quantity=f"lattice G across a lattice line / G0 ({_suffix(case)}, {label})",
                ours=g / mat.fracture_energy,
                paper=None,
                reference=1.0,
                reference_source="G0 (the continuum's Eq. 13)",
                dx=dx,
                solver="-",
                wall_time_s=0.0,
                unit="1",
                note="perifrac.material.calibration, no run",
            )  # fmt: skip
        )
    return records
