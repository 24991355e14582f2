"""Finite-element references: scikit-fem, P2 triangles, plane stress (docs/theory.md section 4).

The FEM is independent of the PD code: its own mesh, its own elasticity. Supports follow the
PD cases: a clamped edge fixes every degree of freedom on it (the PD clamp is a fixed
fictitious layer outside the edge), an end load is a uniform shear traction over the end face
(the PD load is a uniform body force on the end layer). scikit-fem is imported lazily: it is
needed only for references.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

#: points per call of the element finder: candidate cells grow with a chunk's extent, and the
#: finder holds (points x candidates) coordinates; 256 lattice points keep it to megabytes
PROBE_CHUNK = 256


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
        """Displacement at points, shape (k, 2) -> (k, 2), m.

        In chunks of ``PROBE_CHUNK`` points: scikit-fem's element finder tests every point
        against every candidate cell of the whole batch, memory (points x cells).
        """
        pts = np.asarray(points, dtype=float)
        out = np.empty((pts.shape[0], 2))
        for lo in range(0, pts.shape[0], PROBE_CHUNK):
            chunk = pts[lo : lo + PROBE_CHUNK]
            out[lo : lo + chunk.shape[0]] = (self.basis.probes(chunk.T) @ self.u).reshape(2, -1).T
        return out


def _plane_stress(youngs_modulus: float, poisson: float):
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(youngs_modulus, poisson)
    return 2.0 * lam * mu / (lam + 2.0 * mu), mu  # plane-stress lambda*


def _plate(length: float, height: float, youngs_modulus: float, poisson: float, thickness, cells):
    """A structured P2 mesh of [0, length] x [0, height], its basis and stiffness matrix."""
    from skfem import Basis, ElementTriP2, ElementVector, MeshTri, asm
    from skfem.models.elasticity import linear_elasticity

    nx = max(1, round(cells * length / height))
    mesh = MeshTri.init_tensor(
        np.linspace(0.0, length, nx + 1), np.linspace(0.0, height, cells + 1)
    )
    basis = Basis(mesh, ElementVector(ElementTriP2()))
    lam, mu = _plane_stress(youngs_modulus, poisson)
    return mesh, basis, thickness * asm(linear_elasticity(lam, mu), basis)


def _solution(basis, u: np.ndarray, fixed: np.ndarray) -> FemSolution:
    nodal = u[basis.nodal_dofs]
    return FemSolution(
        basis,
        u,
        int(u.size - fixed.size),
        (float(np.abs(nodal[0]).max()), float(np.abs(nodal[1]).max())),
    )


@lru_cache(maxsize=4)  # verify asks for the same reference in several studies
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
    from skfem import FacetBasis, LinearForm, asm, condense, solve

    mesh, basis, stiffness = _plate(
        length, height, youngs_modulus, poisson, thickness, cells_across
    )
    end = FacetBasis(
        mesh, basis.elem, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], length))
    )
    shear = force / (height * thickness)  # uniform shear traction on the end face, Pa

    @LinearForm
    def traction(v, w):
        return thickness * shear * v[1]

    rhs = asm(traction, end)
    clamp = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    u = solve(*condense(stiffness, rhs, D=clamp))
    return _solution(basis, u, clamp)


@lru_cache(maxsize=4)
def slab(
    length: float,
    height: float,
    displacement: float,
    youngs_modulus: float,
    poisson: float = 1.0 / 3.0,
    thickness: float = 1.0,
    cells_across: int = 40,
) -> FemSolution:
    """A slab clamped on x = 0 whose end x = length is moved by ``displacement`` (m) along x,
    free to move along y (paper section 4.1, Fig. 4: tension for d > 0, compression d < 0)."""
    from skfem import condense, solve

    _, basis, stiffness = _plate(length, height, youngs_modulus, poisson, thickness, cells_across)
    clamp = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    end = basis.get_dofs(lambda x: np.isclose(x[0], length)).all("u^1")
    fixed = np.concatenate([clamp, end])
    prescribed = np.zeros(basis.N)
    prescribed[end] = displacement
    u = solve(*condense(stiffness, np.zeros(basis.N), x=prescribed, D=fixed))
    return _solution(basis, u, fixed)


def _spd_solve(a, b, **_):
    """A x = b for a symmetric positive definite condensed stiffness, by the static solver's
    sparse Cholesky (:mod:`perifrac.solvers.linear`, PARDISO where installed): SuperLU,
    scikit-fem's default, takes minutes at the 200 cells the plate's W needs."""
    from perifrac.solvers.linear import choose, factor

    return factor(choose("auto", a.shape[0]), a.tocsr()).solve(b)


@lru_cache(maxsize=4)
def edge_crack_energy_release(
    width: float,
    height: float,
    crack: float,
    youngs_modulus: float,
    poisson: float = 1.0 / 3.0,
    thickness: float = 1.0,
    cells_across: int = 100,
) -> float:
    """Mode I energy release rate of an edge crack per unit remote stress squared, m^3/N.

    The plate ``width`` x ``height`` has a crack of length ``crack`` from the middle of its
    left edge, along the mid-line, and a uniform normal traction sigma on its top and bottom
    edges (the paper's mode I plate, Fig. 12a). By symmetry the upper half is meshed:
    uy = 0 on the ligament (y = 0, x > crack), the crack face is free, ux is held at the
    ligament's far end against rigid sliding. For a dead load the energy release rate is
    G = (1/t) d(f.u)/da (f.u is twice the strain energy of a half, which is half of the
    plate's), here by central differences over one cell, a +- h; G = g sigma^2 returns g.
    Then K_I = sqrt(E G) in plane stress, and the geometry factor of Eq. (29) is
    W = sqrt(E g / (pi a)).

    Parameters
    ----------
    cells_across
        Square cells across the half height; the crack length must be a whole number of
        cells, and so must the width.
    """
    from skfem import FacetBasis, LinearForm, asm

    half = 0.5 * height
    mesh, basis, stiffness = _plate(width, half, youngs_modulus, poisson, thickness, cells_across)
    h = half / cells_across
    if abs(crack / h - round(crack / h)) > 1e-9 or round(crack / h) < 2:
        raise ValueError(f"crack {crack} m is not a whole number (>= 2) of cells of {h} m")
    top = FacetBasis(
        mesh, basis.elem, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], half))
    )

    @LinearForm
    def unit_traction(v, w):
        return thickness * v[1]  # sigma = 1 Pa normal to the top edge

    load = asm(unit_traction, top)
    corner = int(np.argmin((mesh.p[0] - width) ** 2 + mesh.p[1] ** 2))
    slide = np.array([basis.nodal_dofs[0, corner]])

    def work(a: float) -> float:
        ligament = mesh.facets_satisfying(
            lambda x: np.isclose(x[1], 0.0) & (x[0] > a), boundaries_only=True
        )
        held = np.unique(np.concatenate([basis.get_dofs(ligament).all("u^2"), slide]))
        return _held_work(stiffness, load, held)

    return _by_compliance(work, crack, h, thickness)


@lru_cache(maxsize=4)
def senb_energy_release(
    half_length: float,
    depth: float,
    crack: float,
    support: tuple[float, float],
    load_half_width: float,
    youngs_modulus: float,
    poisson: float = 1.0 / 3.0,
    thickness: float = 1.0,
    cells_across: int = 100,
) -> float:
    """Mode I energy release rate of a single-edge-notched beam in three-point bending per
    unit load squared, 1/(N m) (G = g P^2, P the total load).

    The beam of ``depth`` runs from -half_length to half_length with a notch of length
    ``crack`` up from the middle of its bottom edge. Its supports hold uy = 0 on the bottom
    edge over x in ``support`` (lower, upper; m) and its mirror image, and the load P is a
    uniform downward traction on the top edge over |x| <= ``load_half_width``: the PD
    example's support and load boxes (examples/senb.yaml), not points. By symmetry the half
    x >= 0 is meshed: ux = 0 on the ligament (x = 0, y > crack), the notch face is free.
    f.u of the half under half the load is the whole beam's strain energy, so
    G = (1/t) d(f.u)/da (a dead load), by central differences over one cell. Then
    P_c = sqrt(G0 / g) and K_I = P sqrt(E g) in plane stress.

    Parameters
    ----------
    cells_across
        Square cells across the depth; the crack, the half length, the support's ends and
        the load's half width must be whole numbers of cells.
    """
    from skfem import FacetBasis, LinearForm, asm

    mesh, basis, stiffness = _plate(
        half_length, depth, youngs_modulus, poisson, thickness, cells_across
    )
    h = depth / cells_across
    for name, v in (("crack", crack), ("support", support[0]), ("support", support[1])):
        if abs(v / h - round(v / h)) > 1e-9:
            raise ValueError(f"{name} {v} m is not a whole number of cells of {h} m")
    eps = 1e-9 * depth
    top = FacetBasis(
        mesh,
        basis.elem,
        facets=mesh.facets_satisfying(
            lambda x: np.isclose(x[1], depth) & (x[0] < load_half_width + eps)
        ),
    )

    @LinearForm
    def half_load(v, w):
        return -0.5 / load_half_width * v[1]  # P = 1 N over |x| <= the half width, half here

    load = asm(half_load, top)
    seat = mesh.facets_satisfying(
        lambda x: np.isclose(x[1], 0.0) & (x[0] > support[0] - eps) & (x[0] < support[1] + eps),
        boundaries_only=True,
    )
    seated = basis.get_dofs(seat).all("u^2")

    def work(a: float) -> float:
        ligament = mesh.facets_satisfying(
            lambda x: np.isclose(x[0], 0.0) & (x[1] > a - eps), boundaries_only=True
        )
        held = np.unique(np.concatenate([basis.get_dofs(ligament).all("u^1"), seated]))
        return _held_work(stiffness, load, held)

    return _by_compliance(work, crack, h, thickness)


def _held_work(stiffness, load: np.ndarray, held: np.ndarray) -> float:
    """f.u of ``load`` with the unknowns ``held`` at zero: twice the strain energy."""
    from skfem import condense, solve

    return float(load @ solve(*condense(stiffness, load, D=held), solver=_spd_solve))


def _by_compliance(work, crack: float, h: float, thickness: float) -> float:
    """G = (1/t) d(f.u)/da of a dead load, by central differences over one cell h."""
    return (work(crack + h) - work(crack - h)) / (2.0 * h * thickness)


@lru_cache(maxsize=4)
def l_bracket(
    width: float,
    height: float,
    arm: float,
    force: float,
    youngs_modulus: float,
    poisson: float = 1.0 / 3.0,
    thickness: float = 1.0,
    cells_across: int = 40,
) -> FemSolution:
    """An L-shaped bracket: the arm [0, width] x [0, arm] and the post [0, arm] x [0, height],
    clamped on the post's top edge y = height, with a total transverse force (N, along y) as
    a uniform shear traction on the arm's end face x = width.

    Parameters
    ----------
    cells_across
        Square cells across an arm; the mesh is the structured P2 triangulation of the
        bounding box with the cells of the notch [arm, width] x [arm, height] removed.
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

    h = arm / cells_across
    nx, ny = round(width / h), round(height / h)
    box = MeshTri.init_tensor(np.linspace(0.0, width, nx + 1), np.linspace(0.0, height, ny + 1))
    centre = box.p[:, box.t].mean(axis=1)
    mesh = box.remove_elements(np.flatnonzero((centre[0] > arm) & (centre[1] > arm)))
    basis = Basis(mesh, ElementVector(ElementTriP2()))
    lam, mu = _plane_stress(youngs_modulus, poisson)
    stiffness = thickness * asm(linear_elasticity(lam, mu), basis)
    end = FacetBasis(
        mesh, basis.elem, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], width))
    )
    shear = force / (arm * thickness)  # uniform shear traction on the end face, Pa

    @LinearForm
    def traction(v, w):
        return thickness * shear * v[1]

    clamp = basis.get_dofs(lambda x: np.isclose(x[1], height)).all()
    u = solve(*condense(stiffness, asm(traction, end), D=clamp), solver=_spd_solve)
    return _solution(basis, u, clamp)
