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
energy: the gel's at the current mu, the film's, a rim band's, an eigenstrain layer's
λs³ ψ(F/λs) with λs given at each point (:meth:`PlateSolid.retarget`: the PEGDA's water,
:mod:`hydrofold.bilayer.plate_water`). ``metric_order`` 2 keeps the ζ² B A⁻¹ B term of g.

Across interior facets the slope of a C0 field jumps. The C0 interior penalty terms (as in
dolfinx's biharmonic demo, here for the nonlinear energy) add, per facet,
−{M_νν} θ + ½ (β {D} / h) θ², with θ the rotation of the normal across the facet
(θ = ½ (n⁺ · a⁻ν⁻ + n⁻ · a⁺ν⁺), the jump of ∂w/∂ν for small slopes), D a bending
stiffness of each cell's stack and h the smaller of the two cells' heights over the facet.
The moment M is each stack's laminate at its natural state (:class:`StackProbe`): W
expanded to second order about the (A, B) where it is least at the current mu, the
transverse stretches condensed out, so M is linear in A and B with coefficients that depend
on mu only. (The exact ∂W/∂B on both sides of every facet made a
tangent whose generated C took minutes to compile, benchmarks/RESULTS.md.) Consistency needs
M only where θ → 0, next to the exact solution, and there the two agree to the
second order in the distance from the natural state (checked on the rimless square at
mu = −0.0102: within 5 % at the free edges, where both nearly vanish).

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
from hydrofold.geometry import (
    REGION_TAG,
    RIM_TAG,
    PlateGeometry,
    Section,
    Slice,
    points_inside,
    stacks,
)
from hydrofold.materials import EigenstrainParameters, ElasticParameters, GelParameters
from hydrofold.solver.settings import PlateSettings
from hydrofold.solver.snes import EnergyPart, LoadFailure

PlateMaterial = GelParameters | ElasticParameters | EigenstrainParameters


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


def tangent_vectors(displacement) -> ufl.core.expr.Expr:
    """a = ∂φ/∂X (3 × 2) of the mid-surface φ = X + u."""
    return ufl.as_matrix([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]) + ufl.grad(displacement)


def unit_normal(displacement) -> ufl.core.expr.Expr:
    """n = a₁ × a₂ / |a₁ × a₂| of the deformed mid-surface (up in the flat reference)."""
    a = tangent_vectors(displacement)
    normal = ufl.cross(a[:, 0], a[:, 1])
    return normal / ufl.sqrt(ufl.dot(normal, normal))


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
                 settings: PlateSettings | None = None) -> None:
        settings = settings or PlateSettings()
        used = sorted({s.material for stack in surface.stacks.values() for s in stack})
        missing = sorted(set(used) - set(materials))
        if missing:
            raise ValueError(f"plate: no parameters for materials {missing}")
        mesh = surface.mesh
        self.mesh = mesh
        self.settings = settings
        self.thickness = surface.geometry.thickness
        #: The geometry's ThicknessProfile (None: uniform thickness).
        self.thickness_profile = profile = surface.geometry.thickness_profile
        X = ufl.SpatialCoordinate(mesh)
        #: h / h0 over the plate (a UFL expression; None for a stack of uniform thickness).
        self.thickness_scale = None if profile is None else profile.scale(X[0], X[1])
        self.points = max(len(stack) for stack in surface.stacks.values()) * settings.z_points
        cell = mesh.basix_cell()
        self.W = dolfinx.fem.functionspace(mesh, basix.ufl.mixed_element([
            basix.ufl.element("Lagrange", cell, 2, shape=(3,)),
            basix.ufl.element("DG", cell, 0, shape=(self.points,))]))
        self.V = self.W.sub(0)
        self.u = dolfinx.fem.Function(self.W, name="plate_state")
        self.u.sub(1).interpolate(lambda x: np.ones((self.points, x.shape[1])))
        self.u.x.scatter_forward()
        self.dS = ufl.Measure("dS", domain=mesh,
                              metadata={"quadrature_degree": settings.quadrature_degree})
        gels = {n: m for n, m in materials.items() if n in used and isinstance(m, GelParameters)}
        self.stress_scale = next(iter(gels.values())).shear_modulus_dry if gels else 1.0
        self.gel_constants = {n: GelConstants(mesh, m) for n, m in gels.items()}
        self.elastic_constants = {n: ElasticConstants(mesh, m) for n, m in materials.items()
                                  if n in used and isinstance(m, ElasticParameters)}
        #: The eigenstrain materials' elastic constants (their λs is the stacks' own).
        self.eigenstrain_constants = {
            n: ElasticConstants(mesh, m.elastic) for n, m in materials.items()
            if n in used and isinstance(m, EigenstrainParameters)}
        if gels and self.eigenstrain_constants:
            raise ValueError("plate: gels and eigenstrain materials in one plate: mu and "
                             "the eigenstretch cannot both be its load")
        #: The eigenstrain materials whose λs is linear through the thickness.
        self.linear_eigenstrain = {n for n in self.eigenstrain_constants
                                   if materials[n].through_thickness == "linear"}
        self._mu = {n: ufl.variable(c.mu) for n, c in self.gel_constants.items()}

        displacement, stretches = ufl.split(self.u)
        a = tangent_vectors(displacement)
        n = unit_normal(displacement)
        H = ufl.grad(ufl.grad(displacement))
        B = ufl.as_matrix([[ufl.dot(n, H[:, i, j]) for j in range(2)] for i in range(2)])
        A = a.T * a
        scale = dolfinx.fem.Constant(mesh, 1.0 / self.stress_scale)

        # Cells: Σ over stacks of their energy per area W(A, B, λ); facets: the interior
        # penalty. Stacks alike (the same layers, both band rims or neither) share one
        # integral and one probe, so the forms and their compilation grow with the kinds of
        # stack, not their number, and are the same on every rank.
        bands = {RIM_TAG + j for j in range(len(surface.geometry.rims))}
        kinds: dict[tuple, list[int]] = {}
        for tag, stack in surface.stacks.items():
            kinds.setdefault((tuple(stack), tag in bands), []).append(tag)
        #: Tuples of the tags of each kind of stack.
        self.groups = [tuple(sorted(group)) for group in kinds.values()]
        #: The stack of each kind.
        self.stack_of = {group: surface.stacks[group[0]] for group in self.groups}
        tags = surface.cell_tags
        # The eigenstretch λs of each kind of stack at its through-thickness points (1 where
        # the point is not in an eigenstrain layer): λs = start + s · change, s the blend
        # (the load of a plate without gels, see retarget).
        self.blend = dolfinx.fem.Constant(mesh, 0.0)
        self._blend = ufl.variable(self.blend)
        self.stretch_start = {group: dolfinx.fem.Constant(mesh, np.ones(self.points))
                              for group in self.groups}
        self.stretch_change = {group: dolfinx.fem.Constant(mesh, np.zeros(self.points))
                               for group in self.groups}
        #: The local cells (owned and ghost) of each stack that has any here.
        self._cells_of = {tag: tags.indices[tags.values == tag] for tag in surface.stacks
                          if np.any(tags.values == tag)}
        DG0 = dolfinx.fem.functionspace(mesh, ("DG", 0))
        #: A bending stiffness per cell (MPa mm³), the scale of the penalty.
        self.bending_stiffness = dolfinx.fem.Function(DG0, name="bending_stiffness")
        cell_scale = (np.ones(len(self.bending_stiffness.x.array)) if profile is None
                      else _cell_thickness_scale(profile, mesh))
        for tag, cells in self._cells_of.items():
            self.bending_stiffness.x.array[cells] = cell_scale[cells] ** 3 * _bending_stiffness(
                surface.stacks[tag], materials, self.thickness)

        # The band rims' torsion: the Kirchhoff–Love strip's b h³/3 lowered to the band's
        # Saint-Venant constant (see _set_band_torsion); its moment enters the facets too.
        self.rim_frame = dolfinx.fem.Function(
            dolfinx.fem.functionspace(mesh, ("DG", 0, (3,))), name="rim_frame")
        self._set_band_torsion(surface, materials)

        def cell_density(group):
            """W of the group's stack as a function of the cell's strain coordinates."""
            stack = surface.stacks[group[0]]

            def density(z):
                A_, B_ = _strain_matrices(z)
                W = self._area_energy(stack, A_, B_, [z[6 + i] for i in range(self.points)],
                                      self._eigenstretch(group))
                return W + self._torsion_energy(B_) if group[0] in bands else W
            return density

        densities = {group: cell_density(group) for group in self.groups}
        cell_strains = ufl.as_vector([*_strain_coordinates(A, B),
                                      *(stretches[i] for i in range(self.points))])

        # The facets' moment: each stack's laminate at its natural state (see StackProbe),
        # as per-cell coefficients, renewed whenever mu changes.
        # W does not depend on the position in a stack of uniform thickness: any local cell
        # evaluates it (cell 0 here), so every rank makes every probe (their compilation is
        # collective); with a thickness profile each local cell of the stack is probed.
        self._probes = {group: StackProbe(mesh, self._probe_cells(group, profile),
                                          lambda A_, B_, z, group=group:
                                          self._area_energy(surface.stacks[group[0]], A_, B_,
                                                            z, self._eigenstretch(group)),
                                          self.points)
                        for group in self.groups}
        laminate_space = dolfinx.fem.functionspace(mesh, ("DG", 0, (LAMINATE_SIZE,)))
        self.laminate = dolfinx.fem.Function(laminate_space, name="laminate")
        self.laminate_rate = dolfinx.fem.Function(laminate_space, name="laminate_rate")
        self._laminate_load: float | None = None

        nu = ufl.FacetNormal(mesh)
        theta = 0.5 * (ufl.dot(n("+"), a("-") * nu("-")) + ufl.dot(n("-"), a("+") * nu("+")))
        # The length of the penalty: the smaller of the two cells' heights over the facet
        # (2|K|/|e|). The mean diameter let a small cell next to a large one go unpenalised
        # (the butterfly's flat start had two negative eigenvalues at beta = 32;
        # benchmarks/RESULTS.md, "The interior penalty's length").
        h = 2.0 * ufl.min_value(ufl.CellVolume(mesh)("+"),
                                ufl.CellVolume(mesh)("-")) / ufl.FacetArea(mesh)
        beta = dolfinx.fem.Constant(mesh, settings.penalty)

        def normal_moment(side: str, rate: bool = False):
            """ν·Mν on ``side``: the laminate's moment and the band torsion's (or the
            laminate's mu-derivative)."""
            A_, B_ = A(side), B(side)
            if rate:
                return ufl.dot(nu(side), laminate_moment_rate(
                    self.laminate(side), self.laminate_rate(side), A_, B_) * nu(side))
            M = laminate_moment(self.laminate(side), A_, B_) + self._torsion_moment(B_, side)
            return ufl.dot(nu(side), M * nu(side))

        moment = 0.5 * (normal_moment("+") + normal_moment("-"))  # {ν·Mν}
        facet = -moment * theta + 0.5 * beta * ufl.avg(self.bending_stiffness) / h * theta**2

        # Π / S, the scaled energy the solvers work with, and its first and second
        # variations: the cells' by the chain rule through their strain coordinates (the
        # same derivatives as UFL's, in smaller kernels: see strain_energy), the facets' by
        # UFL (there the chain rule's kernel compiled faster but ran 1.4 times slower,
        # benchmarks/RESULTS.md; and the facets' part compiles once for every plate).
        cells = [strain_energy(W, cell_strains, self.u) for W in densities.values()]
        facet_residual = ufl.derivative(facet, self.u)
        facets = (facet, facet_residual, ufl.derivative(facet_residual, self.u))
        # Each kind of stack's cells as subdomain i + 1 of dx (i its index in groups).
        self.dx = self._cells_measure(self.groups)
        dx = [self.dx(i + 1) for i in range(len(self.groups))]
        #: Π / S as one form (the sum of ``parts``).
        self.energy = scale * (sum(c[0] * m for c, m in zip(cells, dx)) + facets[0] * self.dS)
        #: Π / S in parts with their variations, for the minimiser: each kind of stack and
        #: the facets, compiled one by one, so that a new geometry compiles only its new
        #: kinds of stack (the facets' part is the same for every plate). Each kind's cells
        #: are subdomain 1 of a marker of its own: the subdomain ids are in a form's
        #: signature, so the part is the same form, its kernel reusable, in every geometry.
        own = [self._cells_measure([group])(1) for group in self.groups]
        self.parts = [EnergyPart(*(scale * term * measure for term in terms))
                      for terms, measure in [*zip(cells, own), (facets, self.dS)]]
        #: ∂(Π/S)/∂load (None with neither gel nor eigenstrain material): the cells' through
        #: the gels' energies (or the eigenstrain layers' λs), the facets' through the
        #: laminates' dependence on the load.
        self._load_form = None
        loads = list(self._mu.values()) or ([self._blend] if self.eigenstrain_constants
                                            else [])
        if loads:
            rate = 0.5 * (normal_moment("+", rate=True) + normal_moment("-", rate=True))
            self._load_form = scale * (
                sum(sum(ufl.diff(c[0], load) for load in loads) * m
                    for c, m in zip(cells, dx))
                - rate * theta * self.dS)
        self._update_laminates()

    def _group_cells(self, group: tuple[int, ...]) -> np.ndarray:
        """The local cells (owned and ghost) of a kind of stack, in order."""
        return np.sort(np.concatenate([self._cells_of.get(tag, np.zeros(0, np.int32))
                                       for tag in group])).astype(np.int32)

    def _probe_cells(self, group: tuple[int, ...], profile) -> np.ndarray:
        """The cells a stack kind's probe evaluates W on: one (any; cell 0) for a uniform
        thickness, every local cell of the kind otherwise."""
        return np.array([0], dtype=np.int32) if profile is None else self._group_cells(group)

    @property
    def mu(self) -> float:
        """Ambient chemical potential (by kT) of every gel; setting it renews the facets'
        laminates."""
        return ChemicalPotential.mu.fget(self)

    @mu.setter
    def mu(self, value: float) -> None:
        ChemicalPotential.mu.fset(self, value)
        self._update_laminates()

    def _eigenstretch(self, group: tuple[int, ...]) -> list[ufl.core.expr.Expr]:
        """λs = start + s · change at each through-thickness point of ``group``'s stack."""
        start, change = self.stretch_start[group], self.stretch_change[group]
        return [start[k] + self._blend * change[k] for k in range(self.points)]

    def eigenstretch(self, group: tuple[int, ...]) -> np.ndarray:
        """The current λs at each through-thickness point of ``group``'s stack."""
        return (self.stretch_start[group].value
                + float(self.blend.value) * self.stretch_change[group].value)

    def retarget(self, targets: Mapping[tuple[int, ...], np.ndarray]) -> None:
        """Start a new blend (s = 0) at the current λs of every kind of stack towards
        ``targets`` (kind of stack, :attr:`groups` → λs at each through-thickness point; a
        kind not named keeps its λs): the load of a plate with eigenstrain layers."""
        unknown = set(targets) - set(self.groups)
        if unknown:
            raise ValueError(f"plate: retarget: no kind of stack {sorted(unknown)}")
        for group in self.groups:
            current = self.eigenstretch(group)
            target = np.asarray(targets.get(group, current), dtype=float)
            if target.shape != current.shape or not np.all(target > 0):
                raise ValueError(f"plate: retarget: λs of {group} must be {self.points} "
                                 f"positive numbers, got {target}")
            self.stretch_start[group].value[:] = current
            self.stretch_change[group].value[:] = target - current
        self.blend.value = 0.0
        self._laminate_load = None
        self._update_laminates()

    def swell_uniformly(self, stretch: float) -> None:
        """Make the load the eigenstretch λs itself (a uniform swelling, the eigenstretch
        scenes' load): every eigenstrain layer's points at λs = s (start 0, change 1), the
        others at 1; the load set to ``stretch``."""
        for group in self.groups:
            swells = np.zeros(self.points, dtype=bool)
            k = 0
            for piece in self.stack_of[group]:
                swells[k:k + self.settings.z_points] = piece.material in self.eigenstrain_constants
                k += self.settings.z_points
            self.stretch_start[group].value[:] = np.where(swells, 0.0, 1.0)
            self.stretch_change[group].value[:] = swells
        self._laminate_load = None
        self.load = stretch

    def _load_value(self) -> float:
        """The load without renewing the laminates: mu, or the blend s."""
        return self.mu if self._mu else float(self.blend.value)

    def _set_load_value(self, value: float) -> None:
        if self._mu:
            ChemicalPotential.mu.fset(self, value)
        else:
            self.blend.value = value

    def _update_laminates(self) -> None:
        """Each stack's laminate coefficients at the current load and their load-derivative
        (central differences over ±LOAD_STEP) into the cells of the stack."""
        load = self._load_value()
        varies = bool(self._mu or self.eigenstrain_constants)
        if not self._probes or load == self._laminate_load or (
                not varies and self._laminate_load is not None):  # no load: mu is nan
            return
        # Until every stack's laminate is in: after a LoadFailure any load is computed afresh.
        self._laminate_load = None
        values = self.laminate.x.array.reshape(-1, LAMINATE_SIZE)
        rates = self.laminate_rate.x.array.reshape(-1, LAMINATE_SIZE)
        for group, probe in self._probes.items():
            cells = self._group_cells(group)
            here = probe.laminate()
            if varies:
                natural = probe.state
                try:
                    self._set_load_value(load + LOAD_STEP)
                    above = probe.laminate()
                    self._set_load_value(load - LOAD_STEP)
                    below = probe.laminate()
                finally:
                    self._set_load_value(load)
                    probe.state = natural  # the next search starts from the load's state
                rates[cells] = (above - below) / (2 * LOAD_STEP)
            values[cells] = here
        self._laminate_load = load

    def _cells_measure(self, groups: Sequence[tuple[int, ...]]) -> ufl.Measure:
        """dx with the local cells of the stacks of ``groups[i]`` as subdomain i + 1."""
        tdim = self.mesh.topology.dim
        cells, values = [np.zeros(0, np.int32)], [np.zeros(0, np.int32)]
        for i, group in enumerate(groups):
            for tag in group:
                here = self._cells_of.get(tag, np.zeros(0, np.int32))
                cells.append(here)
                values.append(np.full(len(here), i + 1, dtype=np.int32))
        cells, values = np.concatenate(cells), np.concatenate(values)
        order = np.argsort(cells)
        marker = dolfinx.mesh.meshtags(self.mesh, tdim, cells[order].astype(np.int32),
                                       values[order])
        return ufl.Measure("dx", domain=self.mesh, subdomain_data=marker,
                           metadata={"quadrature_degree": self.settings.quadrature_degree})

    def probe(self, tag: int) -> StackProbe:
        """The :class:`StackProbe` of the stack of cell tag ``tag`` (shared by stacks alike)."""
        return next(p for group, p in self._probes.items() if tag in group)

    def _set_band_torsion(self, surface: MidSurface,
                          materials: Mapping[str, PlateMaterial]) -> None:
        """The band rims' torsion correction: a band of width b through the stack of height
        h is, as a Kirchhoff–Love strip, ½ G (b h³/3) τ² stiff in twist (τ = t·B·m, t and m
        the rim's unit tangent and normal); as the solid rectangle it is, ½ G J τ² with
        Saint-Venant's J (:attr:`~hydrofold.geometry.Section.torsion_constant`, 0.75 of
        b h³/3 at b/h = 2.5). Sets the rim's frame ``rim_frame`` (t_x, t_y,
        G (b h³/3 − J)/b per cell, zero outside the bands) of :meth:`_torsion_energy` and
        :meth:`_torsion_moment`."""
        geometry = surface.geometry
        h = self.thickness
        frame = self.rim_frame.x.array.reshape(-1, 3)
        for j, rim in enumerate(geometry.rims):
            cells = self._cells_of.get(RIM_TAG + j)
            if cells is None:
                continue
            width = 2 * rim.width if rim.path is not None else rim.width
            shear = materials[rim.material].shear_modulus
            J = Section(kind="rectangle", width=width, height=h).torsion_constant
            frame[cells, :2] = _rim_tangents(rim, geometry, self.mesh, cells)
            frame[cells, 2] = shear * (width * h**3 / 3 - J) / width

    def _rim_axes(self, side: str | None = None):
        """The rim frame's tangent t, normal m and torsion stiffness (on a facet ``side``)."""
        frame = self.rim_frame if side is None else self.rim_frame(side)
        return (ufl.as_vector([frame[0], frame[1]]), ufl.as_vector([-frame[1], frame[0]]),
                frame[2])

    def _torsion_energy(self, B) -> ufl.core.expr.Expr:
        """The band cells' torsion correction per area, −½ G (b h³/3 − J)/b (t·B·m)²."""
        t, m, stiffness = self._rim_axes()
        return -0.5 * stiffness * ufl.dot(t, B * m) ** 2

    def _torsion_moment(self, B, side: str) -> ufl.core.expr.Expr:
        """∂/∂B of :meth:`_torsion_energy` on a facet ``side`` at that side's B."""
        t, m, stiffness = self._rim_axes(side)
        return -stiffness * ufl.dot(t, B * m) * 0.5 * (ufl.outer(t, m) + ufl.outer(m, t))

    def displacement(self) -> dolfinx.fem.Function:
        """The mid-surface displacement (mm) as a Function of its own ([P2]³)."""
        return self.u.sub(0).collapse()

    def _area_energy(self, stack: Sequence[Slice], A, B, stretches, eigenstretch
                     ) -> ufl.core.expr.Expr:
        """Σ_slices ∫ ψ dζ of ``stack`` per unit area (MPa mm), Gauss–Legendre in ζ, at the
        transverse ``stretches`` (one per point; the spare ones held at 1); an eigenstrain
        layer's point k swells by ``eigenstretch[k]``."""
        points, weights = np.polynomial.legendre.leggauss(self.settings.z_points)
        mid = 0.5 * self.thickness
        second_order = self.settings.metric_order == 2
        scale = self.thickness_scale  # h / h0: the heights and the weights scale with it

        def scaled(value: float):
            constant = dolfinx.fem.Constant(self.mesh, float(value))
            return constant if scale is None else scale * constant

        total = 0
        k = 0
        for piece in stack:
            energy = self._invariant_energy(piece.material)
            half = 0.5 * (piece.z1 - piece.z0)
            for point, weight in zip(points, weights):
                zeta = scaled(piece.z0 + half * (1 + point) - mid)
                g = A - 2 * zeta * B
                if second_order:
                    g = g + zeta**2 * B * ufl.inv(A) * B
                lam = stretches[k]
                I1, J = ufl.tr(g) + lam**2, ufl.sqrt(ufl.det(g)) * lam
                if piece.material in self.eigenstrain_constants:
                    s = eigenstretch[k]  # λs³ ψ(F/λs)
                    if piece.material in self.linear_eigenstrain:  # ln λs · 2ζ/h0
                        s = s ** (zeta / mid)
                    psi = s**3 * energy(I1 / s**2, J / s**3)
                else:
                    psi = energy(I1, J)
                total += scaled(weight * half) * psi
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
        c = self.elastic_constants.get(material) or self.eigenstrain_constants[material]
        return lambda I1, J: neo_hookean_invariants(I1, J, c)

    @property
    def load(self) -> float:
        """The continuation parameter: the gels' chemical potential mu, or without gels
        the eigenstretch blend s (see :meth:`retarget`)."""
        return self._load_value()

    @load.setter
    def load(self, value: float) -> None:
        self._set_load_value(value)
        self._update_laminates()

    def load_derivative_energy(self) -> ufl.Form:
        """∂(Π/S)/∂load as a form (through the plane-stress λ3 and the facet moments)."""
        if self._load_form is None:
            raise ValueError("no load parameter: the plate has no gel and no eigenstrain "
                             "material")
        return self._load_form


#: Per-cell laminate coefficients of the facets' moment (:func:`laminate_moment`): the 3 × 6
#: rows of the stack's condensed Hessian that give the moment, then its natural state.
LAMINATE_SIZE = 24
#: The step in the load (mu, or the blend s) of the central differences of the laminates'
#: load-derivative.
LOAD_STEP = 1e-6


def _strain_coordinates(A, B):
    """(A11, A22, A12, B11, B22, B12): the coordinates of the probe and the laminates."""
    return ufl.as_vector([A[0, 0], A[1, 1], A[0, 1], B[0, 0], B[1, 1], B[0, 1]])


def _strain_matrices(z):
    """(A, B) as symmetric 2 × 2 matrices from the strain coordinates z[:6]."""
    return (ufl.as_matrix([[z[0], z[2]], [z[2], z[1]]]),
            ufl.as_matrix([[z[3], z[5]], [z[5], z[4]]]))


def strain_energy(density, strains, u: dolfinx.fem.Function):
    """An energy density W(e(u)) of strain coordinates e (a vector expression of ``u``) and
    its first and second variations by the chain rule:

        δW = W_e · δe,   δ²W = δe · W_ee · Δe + W_e · δΔe,

    with W_e, W_ee the derivatives in e (``ufl.diff`` of ``density`` at the variable e)
    and δe, δΔe the variations of the kinematics alone. These are UFL's derivatives of W,
    term by term (tests/test_plate.py compares the assembled tangents); arranged so, the
    small derivatives of W are computed once per quadrature point instead of being
    expanded through every through-thickness point: the gel/film stack's tangent kernel
    compiles 3 times and runs 1.4 times faster (benchmarks/RESULTS.md). Returns the integrands
    (W, δW, δ²W) with test and trial functions of ``u``'s space."""
    e = ufl.variable(strains)
    W = density(e)
    gradient = ufl.diff(W, e)
    V = u.function_space
    test, trial = ufl.TestFunction(V), ufl.TrialFunction(V)
    variation = ufl.derivative(strains, u, test)
    return (W, ufl.dot(gradient, variation),
            ufl.dot(variation, ufl.diff(gradient, e) * ufl.derivative(strains, u, trial))
            + ufl.dot(gradient, ufl.derivative(variation, u, trial)))


def laminate_moment(coefficients, A, B):
    """The moment of a stack's quadratic laminate about its natural state (MPa mm): with
    the coefficients c = (rows of the condensed Hessian H for B11, B22, B12; natural x0),
    ∂W̃/∂B of W̃ = ½ (x − x0)·H (x − x0), x = (A11, A22, A12, B11, B22, B12), as a symmetric
    matrix (the B12 coordinate stands for both off-diagonal entries, hence the half)."""
    d = _strain_coordinates(A, B) - ufl.as_vector([coefficients[18 + i] for i in range(6)])
    return _moment_matrix([sum(coefficients[6 * r + c] * d[c] for c in range(6))
                           for r in range(3)])


def laminate_moment_rate(coefficients, rates, A, B):
    """∂/∂mu of :func:`laminate_moment` at fixed A, B, from the coefficients' rates."""
    d = _strain_coordinates(A, B) - ufl.as_vector([coefficients[18 + i] for i in range(6)])
    return _moment_matrix([sum(rates[6 * r + c] * d[c] - coefficients[6 * r + c] * rates[18 + c]
                               for c in range(6)) for r in range(3)])


def _moment_matrix(g):
    """(∂W/∂B11, ∂W/∂B22, ∂W/∂B12-coordinate) as the symmetric moment matrix."""
    return ufl.as_matrix([[g[0], 0.5 * g[2]], [0.5 * g[2], g[1]]])


#: The probe's Newton steps (in A, B (1/mm), λ) below which the step is taken whole.
PROBE_FULL_STEP = 1e-6


class StackProbe:
    """A stack's energy per area W(A, B, λ) (MPa mm) for uniform A (mid-surface metric), B
    (curvature) and transverse stretches λ, as dolfinx Expressions of W, its gradient and
    Hessian in z = (A11, A22, A12, B11, B22, B12, λ1, ...), evaluated at the midpoints of
    ``cells`` (local; one cell stands for every cell of a stack of uniform thickness; the mu
    and material Constants are the model's own), z a DG0 field holding each cell's point.
    :meth:`laminate` finds each cell's natural state (W minimal: no membrane force, no
    moment) by Newton and returns the laminate there: the rows of the Hessian, condensed
    over λ, that give the moment, and the natural (A, B). States are arrays (cells, z)."""

    def __init__(self, mesh: dolfinx.mesh.Mesh, cells: np.ndarray, density,
                 points: int) -> None:
        self.mesh = mesh
        self.cells = np.asarray(cells, dtype=np.int32)
        self.size = 6 + points
        self.z = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, ("DG", 0, (self.size,))))
        z = ufl.variable(self.z)
        A = ufl.as_matrix([[z[0], z[2]], [z[2], z[1]]])
        B = ufl.as_matrix([[z[3], z[5]], [z[5], z[4]]])
        W = density(A, B, [z[6 + i] for i in range(points)])
        gradient = ufl.diff(W, z)
        point = np.array([[1.0 / 3.0, 1.0 / 3.0]])  # the midpoint (W is uniform in a cell)
        self._expressions = [dolfinx.fem.Expression(e, point)
                             for e in (W, gradient, ufl.diff(gradient, z))]
        reference = np.r_[1.0, 1.0, 0.0, 0.0, 0.0, 0.0, np.ones(points)]
        self.state = np.tile(reference, (len(self.cells), 1))

    def _evaluate(self, z: np.ndarray, which: int) -> np.ndarray:
        """W (which 0), its gradient (1) or Hessian (2, flattened) at each cell's z."""
        self.z.x.array.reshape(-1, self.size)[self.cells] = z
        return self._expressions[which].eval(self.mesh, self.cells)

    def natural_state(self, iterations: int = 50) -> np.ndarray:
        """z minimising W in each cell, by Newton from the last natural state found,
        backtracking on W."""
        z = self.state.copy()
        n = len(z)
        energy = self._evaluate(z, 0)[:, 0]
        for _ in range(iterations):
            gradient = self._evaluate(z, 1)
            hessian = self._evaluate(z, 2).reshape(n, self.size, self.size)
            step = -np.linalg.solve(hessian, gradient[..., None])[..., 0]
            slope = np.sum(gradient * step, axis=1)
            # Steps this small are Newton's own (W's round-off, which grows with the
            # moduli, would stall the energy test there).
            small = np.max(np.abs(step), axis=1) < PROBE_FULL_STEP
            t = np.ones(n)
            trial, new = z.copy(), energy.copy()
            searching = np.ones(n, dtype=bool)
            while searching.any():
                trial[searching] = z[searching] + t[searching, None] * step[searching]
                new[searching] = self._evaluate(trial, 0)[searching, 0]
                accepted = np.isfinite(new) & (
                    small | (new <= energy + 1e-4 * t * slope + 1e-15))
                searching &= ~accepted
                t[searching] *= 0.5
                searching &= t > 1e-8
            z, energy = trial, new
            last = np.max(np.abs(t[:, None] * step))
            if last < 1e-10:
                self.state = z
                return z
        raise LoadFailure(f"plate: the natural state of a stack did not converge "
                          f"(last step {last:.2e})")

    def laminate(self) -> np.ndarray:
        """The laminate coefficients (cells, :data:`LAMINATE_SIZE`) at the current load."""
        z = self.natural_state()
        H = self._evaluate(z, 2).reshape(len(z), self.size, self.size)
        membrane_bending, stretch = H[:, :6, :6], H[:, 6:, 6:]
        coupling = H[:, :6, 6:]
        condensed = membrane_bending - coupling @ np.linalg.solve(
            stretch, coupling.transpose(0, 2, 1))
        return np.concatenate([condensed[:, 3:6, :].reshape(len(z), -1), z[:, :6]], axis=1)


def _rim_tangents(rim, geometry: PlateGeometry, mesh: dolfinx.mesh.Mesh,
                  cells: np.ndarray, step: float = 1e-5) -> np.ndarray:
    """The rim's unit tangent in the plane (n, 2) at ``cells``' midpoints: a path's, the
    direction of its segment nearest the midpoint; a curve's, normal to the gradient of the
    distance to it (central differences over ``step`` mm; not for a path, whose band cells
    straddle it, where that gradient vanishes)."""
    midpoints = dolfinx.mesh.compute_midpoints(mesh, mesh.topology.dim, cells)[:, :2]
    if rim.path is not None:
        return _nearest_segment_directions(np.asarray(rim.path, dtype=float), midpoints)
    gradient = np.stack([rim.distance(geometry, midpoints + step * e)
                         - rim.distance(geometry, midpoints - step * e)
                         for e in np.eye(2)], axis=1) / (2 * step)
    gradient /= np.maximum(np.linalg.norm(gradient, axis=1, keepdims=True), 1e-12)
    return np.stack([-gradient[:, 1], gradient[:, 0]], axis=1)


def _nearest_segment_directions(path: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The unit direction (n, 2) of the segment of the polyline ``path`` (k, 2) nearest each
    of ``points`` (n, 2)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(np.einsum("nkd,kd->nk", points[:, None, :] - a, ab)
                / np.einsum("kd,kd->k", ab, ab), 0.0, 1.0)
    distance = np.linalg.norm(a + t[..., None] * ab - points[:, None, :], axis=2)
    nearest = ab[np.argmin(distance, axis=1)]
    return nearest / np.linalg.norm(nearest, axis=1, keepdims=True)


def _cell_thickness_scale(profile, mesh: dolfinx.mesh.Mesh) -> np.ndarray:
    """h / h0 of ``profile`` at the midpoints of the local cells (owned and ghost)."""
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
    midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)
    return profile.scale(midpoints[:, 0], midpoints[:, 1])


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
