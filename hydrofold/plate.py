"""A reduced model of thin layered plates: the mid-surface with its stack integrated through
the thickness (Kirchhoff–Love, rotation-free, C0 interior penalty).

The plate is its flat mid-surface (z = h/2 of the stack, h the stack's thickness) meshed with
triangles; the unknowns are the displacement u ∈ [P2]³ of the mid-surface, φ = X + u, and
the transverse stretches. A point at height ζ above the mid-surface goes to x = φ + ζ n (n
the unit normal; Kirchhoff–Love: fibres stay normal and keep their reference length in the
kinematics), so its in-plane metric is, to first order in ζ (the term ζ² B A⁻¹ B is
dropped: it changes the strain at the faces by (ζ κ)²/2, 0.2 % at a fold's κ = 0.6/mm),

    g(ζ) = A − 2ζ B,   A = aᵀa, B_αβ = n · ∂²φ/∂X_α∂X_β, a = ∂φ/∂X (3 × 2),

and the 3D invariants are I1 = tr g + λ3², J = λ3 √det g. The transverse stretch λ3 of each
through-thickness point is an unknown of its own, piecewise constant per cell (a DG0 field
per point): Π is minimised over it too, which is plane stress (σ33 = 0) on the cell's mean
(never the gel's 3D λ: the drained gel is nearly incompressible). The energy per unit area
is Σ_layers ∫ ψ dζ by Gauss–Legendre (``z_points`` per layer), each layer with its own
energy: the gel's at the current mu, the film's, a rim band's.

Across interior facets the slope of a C0 field jumps. The C0 interior penalty terms (as in
dolfinx's biharmonic demo, here for the nonlinear energy) add, per facet,
−{M_νν} θ + ½ (β {D} / h) θ², with θ the rotation of the normal across the facet
(θ = ½ (n⁺ · a⁻ν⁻ + n⁻ · a⁺ν⁺), the jump of ∂w/∂ν for small slopes), M = ∂W/∂B the moment
and D a bending stiffness of each cell's stack.

Π is an energy of (u, λ3): its derivatives give the residual and a symmetric tangent, so the
continuation, inertia and eigen-solves of the solid apply unchanged (the λ3 directions are
stiff and positive, so they add no negative eigenvalue). :class:`PlateSolid` has the
interface of :class:`~hydrofold.model.SwellingSolid` that
:class:`~hydrofold.solver.continuation.Continuation` uses. Known approximation: the
kinematics measure ζ in the reference, so a layer's own thickness change (the gel shrinks as
mu falls) enters its energy through λ3 but not the lever arm of its bending. Lengths mm,
stresses MPa, mu by kT.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import basix.ufl
import dolfinx
import numpy as np
import ufl
from mpi4py import MPI

from hydrofold.energy import (
    ChemicalPotential,
    ElasticConstants,
    GelConstants,
    gel_energy_invariants,
    neo_hookean_invariants,
)
from hydrofold.geometry import REGION_TAG, RIM_TAG, PlateGeometry, points_inside
from hydrofold.materials import ElasticParameters, GelParameters

PlateMaterial = GelParameters | ElasticParameters


@dataclass(frozen=True)
class PlateSettings:
    """Discretisation of the plate model."""

    z_points: int = 2  # Gauss–Legendre points through each layer
    penalty: float = 8.0  # β of the interior-penalty term β {D} / h θ² / 2
    quadrature_degree: int = 4  # in-plane, cells and facets

    def __post_init__(self) -> None:
        for name in ("z_points", "quadrature_degree"):
            if not getattr(self, name) >= 1:
                raise ValueError(f"plate: {name} must be >= 1, got {getattr(self, name)}")
        if not self.penalty > 0:
            raise ValueError(f"plate: penalty must be > 0, got {self.penalty}")


@dataclass(frozen=True)
class Slice:
    """A layer of a cell's stack: its material and heights z0 < z1 (mm, from the bottom)."""

    material: str
    z0: float
    z1: float


def stacks(geometry: PlateGeometry) -> dict[int, list[Slice]]:
    """Cell tag → the stack of those cells: 0 the geometry's layers, REGION_TAG + 10 r the
    layers of region r (its materials replacing the layers it names), RIM_TAG + j a band
    rim's material through the whole thickness."""
    z = geometry.interfaces()
    plain = [Slice(layer.material, z[i], z[i + 1]) for i, layer in enumerate(geometry.layers)]
    result = {0: plain}
    for r, region in enumerate(geometry.regions):
        result[REGION_TAG + 10 * r] = [
            Slice(region.materials.get(layer.name, layer.material), z[i], z[i + 1])
            for i, layer in enumerate(geometry.layers)]
    for j, rim in enumerate(geometry.rims):
        if rim.is_beam:
            raise ValueError(f"rims[{j}]: the plate model has band rims only (width), not "
                             "beams (section)")
        result[RIM_TAG + j] = [Slice(rim.material, 0.0, geometry.thickness)]
    return result


@dataclass
class MidSurface:
    """A plate's meshed mid-surface: the triangle mesh (flat, z = 0), cell tags of
    :func:`stacks` and the stacks."""

    geometry: PlateGeometry
    mesh: dolfinx.mesh.Mesh
    cell_tags: dolfinx.mesh.MeshTags
    stacks: dict[int, list[Slice]]


def mesh_midsurface(geometry: PlateGeometry, comm: MPI.Comm = MPI.COMM_WORLD) -> MidSurface:
    """Mesh ``geometry``'s flat mid-surface with triangles (gmsh on rank 0, the sizes and
    symmetry of its ``mesh`` settings), distributed with shared-facet ghosts (the interior
    penalty integrates over interior facets), and tag each cell by its stack."""
    from hydrofold.mesh import build_triangle_model, distribute_gmsh

    mesh = distribute_gmsh(geometry, build_triangle_model, comm, gdim=2,
                           ghost_mode=dolfinx.mesh.GhostMode.shared_facet).mesh
    return MidSurface(geometry, mesh, _stack_tags(geometry, mesh), stacks(geometry))


def _stack_tags(geometry: PlateGeometry, mesh: dolfinx.mesh.Mesh) -> dolfinx.mesh.MeshTags:
    """Each cell's stack tag (:func:`stacks`) by its midpoint; a rim wins over a region."""
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
    midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)
    values = np.zeros(len(cells), dtype=np.int32)
    for r, region in enumerate(geometry.regions):
        values[points_inside(region.shape.polyline(), midpoints[:, :2])] = REGION_TAG + 10 * r
    for j, rim in enumerate(geometry.rims):
        in_rim = rim.distance(geometry, midpoints) < rim.width
        if mesh.comm.allreduce(int(np.count_nonzero(in_rim[:imap.size_local]))) == 0:
            raise ValueError(f"{geometry.name}: rims[{j}] ({rim.width} mm wide) gets no "
                             "triangle: make the cells next to it smaller than its width")
        values[in_rim] = RIM_TAG + j
    return dolfinx.mesh.meshtags(mesh, tdim, cells, values)


class PlateSolid(ChemicalPotential):
    """Mid-surface displacement and transverse stretches, total energy and load (mu) of a
    layered plate.

    Parameters
    ----------
    surface
        The meshed mid-surface with its stacks (:func:`mesh_midsurface`).
    materials
        Material name → parameters (gels and neo-Hookean solids); every gel sees ``mu``.
    settings
        Through-thickness points, penalty, quadrature.

    ``u`` is the unknown, a Function on the mixed space ``W`` = [P2]³ × [DG0]^k (k the
    through-thickness points of the thickest stack; in cells of a stack with fewer, the
    spare stretches are held at 1 by ½ (λ3 − 1)²); ``V`` = W.sub(0) is the displacement.
    """

    def __init__(self, surface: MidSurface, materials: Mapping[str, PlateMaterial],
                 settings: PlateSettings = PlateSettings()) -> None:
        used = sorted({s.material for stack in surface.stacks.values() for s in stack})
        missing = sorted(set(used) - set(materials))
        if missing:
            raise ValueError(f"plate: no parameters for materials {missing}")
        mesh = surface.mesh
        self.mesh = mesh
        self.settings = settings
        self.thickness = surface.geometry.thickness
        self.points = max(len(stack) for stack in surface.stacks.values()) * settings.z_points
        cell = mesh.basix_cell()
        self.W = dolfinx.fem.functionspace(mesh, basix.ufl.mixed_element([
            basix.ufl.element("Lagrange", cell, 2, shape=(3,)),
            basix.ufl.element("DG", cell, 0, shape=(self.points,))]))
        self.V = self.W.sub(0)
        self.u = dolfinx.fem.Function(self.W, name="plate_state")
        self.u.sub(1).interpolate(lambda x: np.ones((self.points, x.shape[1])))
        self.u.x.scatter_forward()
        self.dx = ufl.Measure("dx", domain=mesh, subdomain_data=surface.cell_tags,
                              metadata={"quadrature_degree": settings.quadrature_degree})
        self.dS = ufl.Measure("dS", domain=mesh,
                              metadata={"quadrature_degree": settings.quadrature_degree})
        gels = {n: m for n, m in materials.items() if n in used and isinstance(m, GelParameters)}
        self.stress_scale = next(iter(gels.values())).shear_modulus_dry if gels else 1.0
        self.gel_constants = {n: GelConstants(mesh, m) for n, m in gels.items()}
        self.elastic_constants = {n: ElasticConstants(mesh, m) for n, m in materials.items()
                                  if n in used and isinstance(m, ElasticParameters)}
        self._mu = {n: ufl.variable(c.mu) for n, c in self.gel_constants.items()}

        displacement, stretches = ufl.split(self.u)
        a = ufl.as_matrix([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]) + ufl.grad(displacement)
        normal = ufl.cross(a[:, 0], a[:, 1])
        n = normal / ufl.sqrt(ufl.dot(normal, normal))
        H = ufl.grad(ufl.grad(displacement))
        B = ufl.variable(ufl.as_matrix([[ufl.dot(n, H[:, i, j]) for j in range(2)]
                                        for i in range(2)]))
        A = a.T * a
        scale = dolfinx.fem.Constant(mesh, 1.0 / self.stress_scale)

        # Cells: Σ over stacks of their energy per area; facets: the interior penalty.
        densities = {tag: self._area_energy(stack, A, B, stretches)
                     for tag, stack in surface.stacks.items()}
        tags = surface.cell_tags
        DG0 = dolfinx.fem.functionspace(mesh, ("DG", 0))
        indicators = {}  # the cells of each stack, for the moment of either side of a facet
        for tag in surface.stacks:
            indicators[tag] = dolfinx.fem.Function(DG0)
            indicators[tag].x.array[tags.indices[tags.values == tag]] = 1.0
        #: A bending stiffness per cell (MPa mm³), the scale of the penalty.
        self.bending_stiffness = dolfinx.fem.Function(DG0, name="bending_stiffness")
        for tag, stack in surface.stacks.items():
            self.bending_stiffness.x.array[:] += (_bending_stiffness(stack, materials,
                                                                     self.thickness)
                                                  * indicators[tag].x.array)
        M = ufl.diff(sum(indicators[tag] * W for tag, W in densities.items()), B)
        nu = ufl.FacetNormal(mesh)
        theta = 0.5 * (ufl.dot(n("+"), a("-") * nu("-")) + ufl.dot(n("-"), a("+") * nu("+")))
        moment = ufl.avg(ufl.dot(nu, M * nu))  # {ν·Mν}, the same with either side's ν
        h = ufl.avg(ufl.CellDiameter(mesh))
        beta = dolfinx.fem.Constant(mesh, settings.penalty)
        facet = -moment * theta + 0.5 * beta * ufl.avg(self.bending_stiffness) / h * theta**2
        #: Π / S of the cells, the scaled energy the solvers work with, and of the facets
        #: (an ``extra_energy`` of :class:`~hydrofold.solver.snes.EnergyMinimiser`: its
        #: large kernels are compiled with less C optimisation).
        self.energy = scale * sum(W * self.dx(tag) for tag, W in densities.items())
        self.facet_energy = scale * facet * self.dS
        #: ∂(Π/S)/∂mu (None without a gel).
        self._load_form = None
        if self._mu:
            self._load_form = scale * sum(
                sum(ufl.diff(W, mu) * self.dx(tag) for tag, W in densities.items())
                + ufl.diff(facet, mu) * self.dS for mu in self._mu.values())

    def displacement(self) -> dolfinx.fem.Function:
        """The mid-surface displacement (mm) as a Function of its own ([P2]³)."""
        return self.u.sub(0).collapse()

    def _area_energy(self, stack: Sequence[Slice], A, B, stretches) -> ufl.core.expr.Expr:
        """Σ_slices ∫ ψ dζ of ``stack`` per unit area (MPa mm), Gauss–Legendre in ζ, at the
        transverse ``stretches`` (one per point; the spare ones held at 1)."""
        points, weights = np.polynomial.legendre.leggauss(self.settings.z_points)
        mid = 0.5 * self.thickness
        total = 0
        k = 0
        for piece in stack:
            energy = self._invariant_energy(piece.material)
            half = 0.5 * (piece.z1 - piece.z0)
            for point, weight in zip(points, weights):
                zeta = dolfinx.fem.Constant(self.mesh, piece.z0 + half * (1 + point) - mid)
                g = A - 2 * zeta * B
                lam = stretches[k]
                psi = energy(ufl.tr(g) + lam**2, ufl.sqrt(ufl.det(g)) * lam)
                total += dolfinx.fem.Constant(self.mesh, float(weight * half)) * psi
                k += 1
        hold = dolfinx.fem.Constant(self.mesh, 0.5 * self.stress_scale)
        for spare in range(k, self.points):
            total += hold * (stretches[spare] - 1) ** 2
        return total

    def _invariant_energy(self, material: str):
        """ψ(I1, J) per reference volume (MPa) of the named material."""
        if material in self.gel_constants:
            c, mu = self.gel_constants[material], self._mu[material]
            return lambda I1, J: gel_energy_invariants(I1, J, c, mu)
        c = self.elastic_constants[material]
        return lambda I1, J: neo_hookean_invariants(I1, J, c)

    @property
    def load(self) -> float:
        """The continuation parameter: the gels' chemical potential mu."""
        return self.mu

    @load.setter
    def load(self, value: float) -> None:
        self.mu = value

    def load_derivative_energy(self) -> ufl.Form:
        """∂(Π/S)/∂mu as a form (through the plane-stress λ3 and the facet moments)."""
        if self._load_form is None:
            raise ValueError("no load parameter: the plate has no gel")
        return self._load_form


def _bending_stiffness(stack: Sequence[Slice], materials: Mapping[str, PlateMaterial],
                       thickness: float) -> float:
    """A bending stiffness of the stack about its mid-plane (MPa mm³) for the penalty:
    Σ E/(1 − ν²) ∫ ζ² dζ, the gel by its swollen shear modulus N kT / λ0 (E ≈ 3 G)."""
    mid = 0.5 * thickness
    total = 0.0
    for piece in stack:
        material = materials[piece.material]
        if isinstance(material, GelParameters):
            modulus = 4.0 * material.shear_modulus_dry / material.reference_stretch
        else:
            modulus = material.E / (1 - material.nu**2)
        total += modulus * ((piece.z1 - mid) ** 3 - (piece.z0 - mid) ** 3) / 3.0
    return total
