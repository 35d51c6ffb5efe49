"""Total energy of a solid made of gel and elastic regions, and its boundary conditions.

Π(u; mu) = Σ_regions ∫ ψ_region(F) dX over the reference (gel swollen at mu0) configuration,
F = I + ∇u. Internally Π is divided by a stress scale S (the gel's dry shear modulus N kT,
0.04 MPa with the paper's values; 1 MPa without a gel) so that tangent entries, residual
tolerances and eigenvalues are O(1) numbers; :attr:`SwellingSolid.stress_scale` converts back.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import basix
import dolfinx
import numpy as np
import ufl
from mpi4py import MPI

from hydrofold.bilayer.measure import owned_nodes
from hydrofold.energy import (
    BeamConstants,
    ChemicalPotential,
    EigenstrainConstants,
    ElasticConstants,
    GelConstants,
    beam_energy_density,
    eigenstrain_energy_density,
    gel_energy_density,
    neo_hookean_energy_density,
)
from hydrofold.materials import EigenstrainParameters, ElasticParameters, GelParameters

Material = GelParameters | ElasticParameters | EigenstrainParameters


@dataclass(frozen=True)
class BeamRim:
    """A beam bonded to the solid along a horizontal line of tagged vertical faces (a rim
    with a section, see :func:`hydrofold.energy.beam_energy_density`): boundary faces (an
    outline side, a hole) or, with ``interior``, faces inside the plate (a path). The faces
    (tag 1 of ``facet_tags``) lie between the bond line at ``bond_z`` and the next horizontal
    mesh plane, ``face_height`` away."""

    name: str
    facet_tags: dolfinx.mesh.MeshTags
    interior: bool
    EA: float  # N
    GAs: float  # N, shear
    EI: float  # N mm², bending out of the plate's plane
    GJ: float  # N mm²
    z: float  # centroid height, mm
    bond_z: float  # mm
    face_height: float  # mm


class SwellingSolid(ChemicalPotential):
    """Displacement field, total energy and loading parameter of a swelling solid.

    Parameters
    ----------
    mesh, cell_tags
        Mesh of the reference configuration (mm) and its cell tags.
    regions
        Material name → cell tag values carrying it (ignored without ``cell_tags``: then the
        single material fills the mesh).
    materials
        Material name → parameters. Every gel shares the ambient chemical potential ``mu``.
    degree
        Lagrange degree of the displacement (2: P2 tetrahedra / Q2 hexahedra).
    quadrature_degree
        Explicit quadrature degree of the energy integrals.
    stretch_fields
        Material name → eigenstretch field λs (a Function) for :class:`EigenstrainParameters`
        materials whose swelling is not uniform (e.g. from :mod:`hydrofold.bilayer.diffusion`);
        the others swell uniformly by their ``stretch``, a fem.Constant in
        :attr:`eigenstrain_constants`.
    """

    def __init__(
        self,
        mesh: dolfinx.mesh.Mesh,
        cell_tags: dolfinx.mesh.MeshTags | None,
        regions: Mapping[str, Sequence[int]],
        materials: Mapping[str, Material],
        degree: int = 2,
        quadrature_degree: int = 4,
        stretch_fields: Mapping[str, dolfinx.fem.Function] | None = None,
        beams: Sequence[BeamRim] = (),
    ) -> None:
        missing = sorted(set(regions) - set(materials))
        if missing:
            raise ValueError(f"regions without material parameters: {missing}")
        self.mesh = mesh
        self.V = dolfinx.fem.functionspace(mesh, ("Lagrange", degree, (mesh.geometry.dim,)))
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        self.quadrature_degree = quadrature_degree
        self.dx = ufl.Measure(
            "dx", domain=mesh, subdomain_data=cell_tags,
            metadata={"quadrature_degree": quadrature_degree},
        )
        gels = [m for m in materials.values() if isinstance(m, GelParameters)]
        self.stress_scale = gels[0].shear_modulus_dry if gels else 1.0  # MPa
        self._inverse_scale = dolfinx.fem.Constant(mesh, 1.0 / self.stress_scale)

        self._F = ufl.variable(ufl.Identity(mesh.geometry.dim) + ufl.grad(self.u))
        F = self._F
        self.gel_constants: dict[str, GelConstants] = {}
        self.elastic_constants: dict[str, ElasticConstants] = {}
        self.eigenstrain_constants: dict[str, EigenstrainConstants] = {}
        stretch_fields = stretch_fields or {}
        self.densities: dict[str, ufl.core.expr.Expr] = {}
        #: Region name → its integration measure (the whole mesh without cell tags).
        self.measures: dict[str, ufl.Measure] = {}
        self.regions = {name: tuple(int(t) for t in tags) for name, tags in regions.items()}
        energy = 0
        for name, tags in regions.items():
            material = materials[name]
            if isinstance(material, GelParameters):
                constants = self.gel_constants[name] = GelConstants(mesh, material)
                density = gel_energy_density(F, constants)
            elif isinstance(material, EigenstrainParameters):
                constants = self.eigenstrain_constants[name] = EigenstrainConstants(
                    mesh, material, stretch_fields.get(name))
                density = eigenstrain_energy_density(F, constants)
            else:
                constants = self.elastic_constants[name] = ElasticConstants(mesh, material)
                density = neo_hookean_energy_density(F, constants)
            self.densities[name] = density
            measure = self.dx(tuple(int(t) for t in tags)) if cell_tags is not None else self.dx
            self.measures[name] = measure
            energy += density * measure
        #: Π / S of the solid without its beams, the scaled energy the solvers work with.
        self.energy = self._inverse_scale * energy
        #: Beam name → its constants (section stiffnesses).
        self.beam_constants: dict[str, BeamConstants] = {}
        #: Π / S of the beams (None without beams): an ``extra_energy`` of
        #: :class:`~hydrofold.solver.snes.EnergyMinimiser` (compiled apart, unoptimised).
        self.beam_energy = None
        for beam in beams:
            term = self._inverse_scale * self._beam_energy(beam)
            self.beam_energy = term if self.beam_energy is None else self.beam_energy + term

    def _beam_energy(self, beam: BeamRim) -> ufl.Form:
        """The beam's energy ∫ ψ_beam ds along its bond line: a face integral with a
        Gauss–Lobatto rule (points on the faces' edges) that keeps only the points on the
        bond line, weighted by 1 / (w_end h) (w_end the rule's end weight on [0, 1], h the
        faces' height), so the beam sees the solid on that one line."""
        mesh = self.mesh
        constants = self.beam_constants[beam.name] = BeamConstants(
            mesh, beam.EA, beam.GAs, beam.EI, beam.GJ, beam.z)
        degree = max(self.quadrature_degree, 4)
        points, weights = basix.make_quadrature(basix.CellType.interval, degree,
                                                rule=basix.QuadratureType.gll)
        end_weight = float(weights[np.argmin(points[:, 0])])
        n = ufl.FacetNormal(mesh)
        tangent = ufl.as_vector((-n[1], n[0], 0.0))
        F = ufl.Identity(mesh.geometry.dim) + ufl.grad(self.u)
        z = ufl.SpatialCoordinate(mesh)[2]
        # Heights as constants too: a literal would compile a new kernel per geometry.
        bond_z = dolfinx.fem.Constant(mesh, beam.bond_z)
        tolerance = dolfinx.fem.Constant(mesh, 1e-6 * beam.face_height)
        on_line = ufl.conditional(ufl.lt(abs(z - bond_z), tolerance), 1.0, 0.0)
        density = on_line * beam_energy_density(F, tangent, z, constants) / (
            dolfinx.fem.Constant(mesh, end_weight * beam.face_height))
        measure = ufl.Measure("dS" if beam.interior else "ds", domain=mesh,
                              subdomain_data=beam.facet_tags,
                              metadata={"quadrature_degree": degree,
                                        "quadrature_rule": "GLL"})
        if beam.interior:
            density = density("+")
        return density * measure(1)

    def deformation_gradient(self) -> ufl.core.expr.Expr:
        return self._F

    def cauchy_stress(self, name: str) -> ufl.core.expr.Expr:
        """Cauchy stress (MPa) in region ``name``: σ = P Fᵀ / det F, P = ∂ψ/∂F."""
        P = ufl.diff(self.densities[name], self._F)
        return P * self._F.T / ufl.det(self._F)

    def swelling_ratio(self, name: str) -> ufl.core.expr.Expr:
        """Volume relative to the dry polymer, J = λ0³ det F = 1 + vC (gel regions)."""
        return self.gel_constants[name].lam0 ** 3 * ufl.det(self._F)

    @property
    def load(self) -> float:
        """The continuation parameter: the gels' chemical potential :attr:`mu` or, in a
        solid without gel, the eigenstretch λs shared by its uniformly swelling
        eigenstrain materials (free-swelling PEGDA/PPGDMA plates)."""
        if self.gel_constants:
            return self.mu
        values = {float(c.stretch.value) for c in self._uniform_eigenstrains()}
        return values.pop() if len(values) == 1 else float("nan")

    @load.setter
    def load(self, value: float) -> None:
        if self.gel_constants:
            self.mu = value
            return
        for c in self._uniform_eigenstrains():
            c.stretch.value = value

    def _uniform_eigenstrains(self) -> list[EigenstrainConstants]:
        uniform = [c for c in self.eigenstrain_constants.values()
                   if isinstance(c.stretch, dolfinx.fem.Constant)]
        if not uniform:
            raise ValueError("no load parameter: the solid has neither a gel nor an "
                             "eigenstrain material with a uniform stretch")
        return uniform

    def load_derivative_energy(self) -> ufl.Form:
        """∂(Π/S)/∂load as a form. Gels: −Σ_gels ∫ kT/v (J_dry − 1)/λ0³ dX / S (linear in
        mu); otherwise Σ ∫ ∂(λs³ ψ(F/λs))/∂λs dX / S over the uniform eigenstrains."""
        F = self.deformation_gradient()
        total = 0
        for name, c in self.gel_constants.items():
            J_dry = ufl.det(c.lam0 * F)
            total += -c.kT_over_v * (J_dry - 1) / c.lam0**3 * self.measures[name]
        if not self.gel_constants:
            for name, c in self.eigenstrain_constants.items():
                if c in self._uniform_eigenstrains():
                    stretch = ufl.variable(c.stretch)
                    density = eigenstrain_energy_density(F, c, stretch)
                    total += ufl.diff(density, stretch) * self.measures[name]
        return self._inverse_scale * total


#: Nodes whose distances to a point differ by less than this (relative) are equally near.
NEAREST_TIE = 1e-9


def nearest_node(V: dolfinx.fem.FunctionSpace, point: Sequence[float]) -> np.ndarray:
    """Coordinates of the displacement node nearest to ``point``, identical on every rank and
    for every partition (``V`` may be a subspace: the plate's displacement in its mixed
    space). Of equally near nodes (``NEAREST_TIE``; a point inside a hole of a mirrored mesh
    has two) the one with the smallest (x, y, z) to 1e-9 mm wins: the order of ranks or cells
    would hold another node, and so fix another rigid motion, on another number of ranks."""
    comm = V.mesh.comm
    if V.component():
        V, _ = V.collapse()
    coords, _ = owned_nodes(V)
    distances = np.linalg.norm(coords - np.asarray(point, dtype=float), axis=1)
    nearest = comm.allreduce(float(np.min(distances, initial=np.inf)), op=MPI.MIN)
    tie = NEAREST_TIE * max(nearest, 1.0)
    candidates = [tuple(map(float, c)) for c in coords[distances <= nearest + tie]]
    # Coordinates to 1e-9 mm: a node's x may differ from its mirror image's in round-off.
    return np.array(min(sum(comm.allgather(candidates), []),
                        key=lambda c: tuple(round(v, 9) for v in c)))


def owned_node(V: dolfinx.fem.FunctionSpace, point: Sequence[float]
               ) -> tuple[np.ndarray, int | None]:
    """The node of (collapsed) ``V`` nearest to ``point`` (:func:`nearest_node`, the same on
    every rank) and its index among this rank's owned nodes, None where another rank owns
    it."""
    node = nearest_node(V, point)
    coords, _ = owned_nodes(V)
    hits = np.flatnonzero(np.linalg.norm(coords - node, axis=1) < 1e-10)
    return node, int(hits[0]) if len(hits) else None


def point_constraints(
    V: dolfinx.fem.FunctionSpace, point: Sequence[float], components: Sequence[int]
) -> list[dolfinx.fem.DirichletBC]:
    """u_c = 0 at the node nearest to ``point`` for each component c (on owner and ghosts)."""
    node = nearest_node(V, point)
    bcs = []
    for c in components:
        sub = V.sub(c)
        collapsed, _ = sub.collapse()
        dofs = dolfinx.fem.locate_dofs_geometrical(
            (sub, collapsed),
            lambda x, node=node: np.linalg.norm(x.T - node, axis=1) < 1e-10,
        )[0]
        bcs.append(dolfinx.fem.dirichletbc(np.float64(0.0), dofs, sub))
    return bcs


def rigid_support(
    V: dolfinx.fem.FunctionSpace, centre: Sequence[float], arm: float, along: str = "x"
) -> list[dolfinx.fem.DirichletBC]:
    """The 3-2-1 support: removes the six rigid motions and nothing else (reactions vanish
    for a self-equilibrated load such as swelling).

    Node A nearest ``centre``: u = 0. Node B nearest ``centre + arm·e_x``: u_y = u_z = 0.
    Node C nearest ``centre + arm·e_y``: u_z = 0. ``along = "y"``: B and C swap axes
    (B at ``centre + arm·e_y`` with u_x = u_z = 0, C at ``centre + arm·e_x``).
    """
    centre = np.asarray(centre, dtype=float)
    if along not in ("x", "y"):
        raise ValueError(f"rigid_support: along must be 'x' or 'y', got {along!r}")
    b, c, across = ((0, 1, 1) if along == "x" else (1, 0, 0))
    return (
        point_constraints(V, centre, (0, 1, 2))
        + point_constraints(V, centre + arm * np.eye(3)[b], (across, 2))
        + point_constraints(V, centre + arm * np.eye(3)[c], (2,))
    )


def rigid_motions(V: dolfinx.fem.FunctionSpace, u: dolfinx.fem.Function
                  ) -> list[dolfinx.fem.Function]:
    """The six infinitesimal rigid motions of the current configuration X + u (mm) as
    Functions on u's space, nonzero on the displacement ``V`` only (a subspace of it for the
    plate): the translations e_x, e_y, e_z, then the rotations e_i × (X + u), i = x, y, z."""
    W = u.function_space
    if V.component():
        collapsed, dofs = V.collapse()
    else:
        collapsed, dofs = V, np.arange(len(u.x.array))
    nodes = collapsed.tabulate_dof_coordinates()
    n = len(dofs) // 3
    position = nodes[:n] + u.x.array[dofs].reshape(n, 3)
    axes = np.eye(3)
    fields = [np.broadcast_to(e, (n, 3)) for e in axes]
    fields += [np.cross(e, position) for e in axes]
    motions = []
    for field in fields:
        r = dolfinx.fem.Function(W)
        r.x.array[dofs] = field.ravel()
        motions.append(r)
    return motions


def clamp(V: dolfinx.fem.FunctionSpace, facets: np.ndarray) -> dolfinx.fem.DirichletBC:
    """u = 0 on the given boundary facets."""
    fdim = V.mesh.topology.dim - 1
    dofs = dolfinx.fem.locate_dofs_topological(V, fdim, facets)
    return dolfinx.fem.dirichletbc(np.zeros(V.mesh.geometry.dim), dofs, V)
