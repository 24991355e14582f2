"""Finite-element references with scikit-fem: P2 triangles, plane stress (SPEC section 4).

The FEM is independent of the PD code: its own mesh, its own elasticity. Supports follow the
PD cases: a clamped edge fixes every degree of freedom on it (the PD clamp is a fixed
fictitious layer outside the edge), an end load is a uniform shear traction over the end face
(the PD load is a uniform body force on the end layer). scikit-fem is imported lazily: it is
needed only for references.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class FemSolution:
    """A P2 displacement field and what it is evaluated with.

    Attributes
    ----------
    dofs
        Number of unknowns.
    max_abs
        Largest |ux| and |uy| over the nodes, m.
    """

    basis: object
    u: np.ndarray
    dofs: int
    max_abs: tuple[float, float]

    def at(self, points: np.ndarray) -> np.ndarray:
        """Displacement at points, shape (k, 2) -> (k, 2), m."""
        probes = self.basis.probes(np.asarray(points, dtype=float).T)
        return (probes @ self.u).reshape(2, -1).T


def _plane_stress(youngs_modulus: float, poisson: float):
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(youngs_modulus, poisson)
    return 2.0 * lam * mu / (lam + 2.0 * mu), mu  # plane-stress lambda*


def cantilever(
    length: float,
    height: float,
    force: float,
    youngs_modulus: float,
    poisson: float = 1.0 / 3.0,
    thickness: float = 1.0,
    cells_across: int = 40,
) -> FemSolution:
    """A cantilever clamped on x = 0 with a total transverse end force (N) on x = length.

    Parameters
    ----------
    cells_across
        Mesh cells across the height; the mesh is a structured P2 triangulation with square
        cells of height / cells_across.
    """
    from skfem import (
        Basis,
        ElementTriP2,
        ElementVector,
        FacetBasis,
        LinearForm,
        MeshTri,
        asm,
        condense,
        solve,
    )
    from skfem.models.elasticity import linear_elasticity

    nx = max(1, round(cells_across * length / height))
    mesh = MeshTri.init_tensor(
        np.linspace(0.0, length, nx + 1), np.linspace(0.0, height, cells_across + 1)
    )
    element = ElementVector(ElementTriP2())
    basis = Basis(mesh, element)
    lam, mu = _plane_stress(youngs_modulus, poisson)
    stiffness = thickness * asm(linear_elasticity(lam, mu), basis)
    end = FacetBasis(
        mesh, element, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], length))
    )
    shear = force / (height * thickness)  # uniform shear traction on the end face, Pa

    @LinearForm
    def traction(v, w):
        return thickness * shear * v[1]

    rhs = asm(traction, end)
    clamp = basis.get_dofs(lambda x: np.isclose(x[0], 0.0))
    u = solve(*condense(stiffness, rhs, D=clamp))
    nodal = u[basis.nodal_dofs]
    return FemSolution(
        basis,
        u,
        int(u.size - clamp.all().size),
        (float(np.abs(nodal[0]).max()), float(np.abs(nodal[1]).max())),
    )
