"""3D finite elements of a swelling PEGDA/PPGDMA bilayer strip (second paper, Zhao et al. 2018).

The strip lies along x (length L), y (width W), z (thickness): PPGDMA (passive, bottom,
0 ≤ z ≤ h2) under PEGDA (active, top, h2 ≤ z ≤ h2 + h1, the water side at the top). Water
swells the PEGDA by the isotropic eigenstretch λs (F = Fe·λs, energy λs³ ψ(Fe) per reference
volume, :func:`hydrofold.materials.eigenstrain_energy_density`); the PPGDMA is the plain
neo-Hookean solid. λs is a fem.Constant (uniform: equilibrium) or a Function on the quadrature
points of the energy integrals (a through-thickness profile λs(z): the transient, see
:meth:`BilayerStripFEM.profile_values`). Units: mm, MPa, s.

Mesh: :mod:`hydrofold.geometry`, a structured grid of ``size`` squares in the plane, Q2
hexahedra, ``cells_active`` / ``cells_passive`` hexahedra through the layers.

Support, without over-constraining: the whole strip held at three points of its middle
cross-section, six displacement components that remove the six rigid motions and nothing
else (:func:`strip_support`), so the self-equilibrated swelling meets no reaction (a clamped
end would block the swelling of its cross-section and perturb the curvature next to it); or
(``StripGeometry.quarter``) the quarter x ≥ 0, y ≥ 0 with mirror conditions on x = 0 and
y = 0 and u_z = 0 at one point, exact for the symmetric solution and four times cheaper.
The points lie on the symmetry planes, where the symmetric solution has u_x = 0 (x = 0) and
u_y = 0 (y = 0): the 3-2-1 support of :func:`hydrofold.model.rigid_support` puts its third
point on the edge y = W/2, and tilts the strip about its axis as soon as the cross-section
curves across the width (harmless for the energy, not for edge-by-edge measurements).

Curvature: θ(x), the rotation of the deformed cross-section at reference x
(:func:`hydrofold.bilayer.measure.section_rotation` with e = +x: the fibre of the
least-squares affine map of its nodes, positive when its top leans towards +x), per unit
reference length. ``end``: (θ(L/2) − θ(−L/2)) / L, the end cross-section relative to the
middle, which is the κ of the beam model's fibre strain e = εb + κ z; ``interior``: the slope
of θ(x) away from the free ends' boundary layers (|x| ≤ L/2 − 2(h1 + h2)); and, for
comparison, the curvature of the circle fitted to the deformed interface line (per unit
*deformed* length of the stretched interface). Both are positive for the PEGDA on top.

:func:`hydrofold.bilayer.arc.finite_strain_arc` is an independent 1D reference: the same
materials, the strip bent into an exact circular arc, solved through the thickness. It
separates the finite-strain effects that Eqs. (9)–(10) (small strain) leave out from
discretisation errors.

Measured (benchmarks/bilayer_strip_fem.py; 20 × 0.635 mm strip, 51/584 µm, nu = 0.49, size
0.25 with 2/4 cells, interior curvature): with Table 1's Ω/400 (λs − 1 = 6e-4) the FEM is
+0.10 % from Eq. (10) and +0.07…0.10 % from Eq. (9); at the paper's λs = 1.206 it is 1.300 ×
Eq. (10) and 1.35 / 1.24 / 1.26 × Eq. (9) at 5 / 20 / 60 s. The gap is finite strain, not
discretisation: in the 1D arc (:mod:`hydrofold.bilayer.arc`) the factor λs³ (the swollen
PEGDA is λs thicker and carries ≈ λs² σ per dry area) multiplies the curvature by 1.29
(0.973 → 1.256 × Eq. 10 without / with it); a Hencky (log-strain) law per dry volume, i.e.
Eqs. (9)–(10) taken literally at finite strain, gives 1.005 × Eq. (10); the 3D strip's
lateral constraint adds 3.5 % over the arc with free fibres (1.256 → 1.300).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import basix.ufl
import dolfinx
import numpy as np
from mpi4py import MPI

from hydrofold.bilayer.layers import ACTIVE, PASSIVE, LayerMaterials
from hydrofold.bilayer.measure import fit_circle, owned_nodes, section_rotation
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape
from hydrofold.loads import StretchBlend
from hydrofold.mesh import mesh_plate
from hydrofold.model import SwellingSolid, point_constraints
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.settings import ContinuationSettings, PathResult
from hydrofold.solver.snes import EnergyMinimiser

#: Newton gives up early inside a load step (the step is then halved instead).
SOLVER_OPTIONS: dict[str, object] = {"snes_max_it": 12}


@dataclass(frozen=True)
class StripGeometry:
    """Bilayer strip (mm): ``length`` along x, ``width`` along y, PEGDA ``h_active`` on
    PPGDMA ``h_passive``; in-plane element ``size`` (mm), hexahedra through each layer.
    ``quarter``: mesh only x ≥ 0, y ≥ 0 (mirror-symmetric solution)."""

    length: float = 20.0
    width: float = 0.635
    h_active: float = 0.051
    h_passive: float = 0.584
    size: float = 0.25
    cells_active: int = 2
    cells_passive: int = 4
    degree: int = 2
    quarter: bool = False

    def __post_init__(self) -> None:
        for name in ("length", "width", "h_active", "h_passive", "size"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (mm), got {getattr(self, name)}")
        if self.cells_active < 1 or self.cells_passive < 1:
            raise ValueError("cells_active and cells_passive must be >= 1")

    @property
    def thickness(self) -> float:
        return self.h_active + self.h_passive

    def plate(self) -> PlateGeometry:
        """The meshed part as a :class:`PlateGeometry`, PPGDMA at the bottom: the strip
        centred on the origin, or its quarter [0, L/2] × [0, W/2]."""
        if self.quarter:
            outline = Shape(kind="rectangle", center=(self.length / 4, self.width / 4),
                            width=self.length / 2, height=self.width / 2)
        else:
            outline = Shape(kind="rectangle", width=self.length, height=self.width)
        return PlateGeometry(
            name="bilayer-strip", outline=outline,
            layers=[Layer("passive", PASSIVE, self.h_passive, self.cells_passive),
                    Layer("active", ACTIVE, self.h_active, self.cells_active)],
            mesh=MeshSize(size=self.size, degree=self.degree, structured=True),
        )




class BilayerStripFEM:
    """Displacement, energy, eigenstretch, solver and curvature of a swelling bilayer strip.

    ``field=False``: λs is a fem.Constant (uniform over the PEGDA); ``field=True``: λs is a
    Function on the quadrature points of the energy (values from :meth:`profile_values`).
    λs starts at 1 (dry, flat); :meth:`solve_to` takes it to a target.
    """

    def __init__(
        self,
        strip: StripGeometry | None = None,
        materials: LayerMaterials | None = None,
        field: bool = False,
        quadrature_degree: int = 4,
        comm: MPI.Comm = MPI.COMM_WORLD,
        prefix: str = "strip_",
        options: dict | None = None,
    ) -> None:
        self.strip = strip = strip or StripGeometry()
        materials = materials or LayerMaterials.of()
        self.plate = plate = mesh_plate(strip.plate(), comm)
        self.mesh = mesh = plate.mesh
        self.Q = None
        fields = None
        if field:
            element = basix.ufl.quadrature_element(mesh.basix_cell(), value_shape=(),
                                                   scheme="default", degree=quadrature_degree)
            self.Q = dolfinx.fem.functionspace(mesh, element)
            stretch = dolfinx.fem.Function(self.Q, name="swelling_stretch")
            stretch.x.array[:] = 1.0
            fields = {ACTIVE: stretch}
        parameters = materials.by_name()
        self.solid = SwellingSolid(mesh, plate.cell_tags, plate.materials,
                                   {name: parameters[name] for name in plate.materials},
                                   degree=strip.degree, quadrature_degree=quadrature_degree,
                                   stretch_fields=fields)
        self.V, self.u = self.solid.V, self.solid.u
        self.stretch = self.solid.eigenstrain_constants[ACTIVE].stretch
        #: Total energy Π (MPa·mm³ = mJ; the solid's stress scale is 1 MPa without a gel).
        self.energy = self.solid.energy
        self.bcs = strip_support(self.V, plate, strip)
        self.minimiser = EnergyMinimiser(self.energy, self.u, self.bcs, prefix=prefix,
                                         options={**SOLVER_OPTIONS, **(options or {})})
        #: The load of :meth:`solve_to`: λs = start + s (target − start), s ∈ [0, 1].
        self.blend = StretchBlend(self.solid, [ACTIVE])
        self.path = Continuation(self.solid, self.minimiser, _ramp(4, 6, 5),
                                 length_scale=strip.thickness, load=self.blend)

    # -- the eigenstretch ------------------------------------------------------------------
    def profile_values(self, profile: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """λs at the quadrature points (local array, ghosts included) from ``profile(x)``,
        x = z − h2 ∈ (0, h1) the height above the PEGDA/PPGDMA interface in mm (the
        convention of :func:`hydrofold.bilayer.swelling_stretch_profile`); 1 in the PPGDMA,
        where λs is not used."""
        if self.Q is None:
            raise ValueError("a λs(z) profile needs BilayerStripFEM(..., field=True)")
        h2, h1 = self.strip.h_passive, self.strip.h_active
        work = dolfinx.fem.Function(self.Q)

        def evaluate(x: np.ndarray) -> np.ndarray:
            height = x[2] - h2
            values = np.ones(x.shape[1])
            inside = height > 0
            values[inside] = profile(np.minimum(height[inside], h1))
            return values

        work.interpolate(evaluate)
        return work.x.array.copy()

    # -- solving ---------------------------------------------------------------------------
    def solve_to(self, target: float | np.ndarray, steps: int = 4, max_halvings: int = 6,
                 easy_iterations: int = 5) -> PathResult:
        """Take λs linearly from its current value to ``target`` (a number, or the values at
        the quadrature points) and find the equilibrium there.

        The path in the blend s ∈ (0, 1] (:class:`~hydrofold.loads.StretchBlend`) by
        :class:`~hydrofold.solver.continuation.Continuation` without stability checks:
        the first step 1/``steps``, each predicted along the tangent du/ds and corrected by
        Newton; a step that fails is halved (the path stops below 1/``steps`` halved
        ``max_halvings`` times); one that converges within ``easy_iterations`` lets the next
        grow by 1.5. On failure the last equilibrium is kept, with its λs.
        """
        self.blend.retarget({ACTIVE: target})
        self.path.settings = _ramp(steps, max_halvings, easy_iterations)
        return self.path.run(start_converged=True)

    # -- measuring -------------------------------------------------------------------------
    def _tolerance(self) -> float:
        return 1e-6 * self.strip.thickness

    def rotation_profile(self, y: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Reference x (mm) of every node plane and the cross-section rotation θ there (rad,
        :func:`~hydrofold.bilayer.measure.section_rotation` about +y, positive when the
        section's top leans towards +x), unwrapped along x and zero at the middle: its slope
        is the local curvature. ``y``: the sections are the nodes of the line y = const
        (mid-width 0, edge W/2), else whole cross-sections."""
        X, _ = owned_nodes(self.V)
        tol = self._tolerance()
        local = np.unique(np.round(X[:, 0] / tol).astype(np.int64))
        xs = np.unique(np.concatenate(self.mesh.comm.allgather(local))) * tol
        origin_y, half_width = (0.0, self.strip.width / 2) if y is None else (y, 0.0)
        theta = np.unwrap([section_rotation(self.u, (float(x), origin_y), (1.0, 0.0),
                                            half_width, 0.0, tolerance=tol) for x in xs])
        return xs, theta - np.interp(0.0, xs, theta)

    def curvature(self, y: float | None = None) -> dict[str, float]:
        """Curvature (1/mm, per unit reference length) from the cross-section rotations:
        ``end`` = (θ(L/2) − θ(−L/2)) / L, ``interior`` = the least-squares slope of θ(x)
        over |x| ≤ L/2 − 2(h1 + h2), clear of the free ends' boundary layers."""
        xs, theta = self.rotation_profile(y)
        half = self.strip.length / 2
        inner = np.abs(xs) <= half - 2 * self.strip.thickness
        end = (theta[-1] - theta[0]) / (xs[-1] - xs[0])
        interior = np.polyfit(xs[inner], theta[inner], 1)[0] if inner.sum() >= 2 else math.nan
        return {"end": float(end), "interior": float(interior)}

    def interface_line(self, y: float = 0.0) -> np.ndarray:
        """Deformed (x, z) of the interface nodes on reference y = ``y``, sorted by reference
        x, on every rank, (m, 2)."""
        X, u = owned_nodes(self.V, self.u)
        tol = self._tolerance()
        on = (np.abs(X[:, 2] - self.strip.h_passive) < tol) & (np.abs(X[:, 1] - y) < tol)
        rows = np.column_stack([X[on, 0], X[on, 0] + u[on, 0], X[on, 2] + u[on, 2]])
        rows = np.concatenate(self.mesh.comm.allgather(rows))
        _, keep = np.unique(np.round(rows[:, 0] / tol), return_index=True)
        return rows[keep][:, 1:]

    def circle_fit_curvature(self, y: float = 0.0) -> float:
        """1/R (1/mm) of the least-squares circle through the deformed interface line."""
        return 1.0 / fit_circle(self.interface_line(y))[2]

    def transverse_curvature(self) -> float:
        """Curvature (1/mm) across the width of the middle cross-section's interface line:
        1/R of the circle through its deformed (y, z) (mirrored in the quarter model),
        positive when it bends the same way as along the length (synclastic, a sphere),
        negative when anticlastic, ~0 for cylindrical bending (plane strain)."""
        X, u = owned_nodes(self.V, self.u)
        tol = self._tolerance()
        on = (np.abs(X[:, 0]) < tol) & (np.abs(X[:, 2] - self.strip.h_passive) < tol)
        rows = np.concatenate(self.mesh.comm.allgather(
            np.column_stack([X[on, 1] + u[on, 1], X[on, 2] + u[on, 2]])))
        if self.strip.quarter:
            rows = np.concatenate([rows, rows * [-1.0, 1.0]])
        y, z = rows[:, 0], rows[:, 1]
        if np.ptp(z) < 1e-12 * self.strip.width:
            return 0.0
        sign = -np.sign(np.polyfit(y, z, 2)[0])  # edges below the middle: synclastic
        return float(sign / fit_circle(rows)[2])

    def measure(self) -> dict[str, float]:
        """All curvature measures (1/mm): whole cross-sections, mid-width line, edge line,
        circle fit of the mid-width interface, and across the width at the middle."""
        whole, mid, edge = (self.curvature(y) for y in (None, 0.0, self.strip.width / 2))
        return {"end": whole["end"], "interior": whole["interior"],
                "mid_width_end": mid["end"], "mid_width_interior": mid["interior"],
                "edge_end": edge["end"], "edge_interior": edge["interior"],
                "circle_fit": self.circle_fit_curvature(),
                "transverse": self.transverse_curvature()}

    def destroy(self) -> None:
        self.path.destroy()
        self.minimiser.destroy()


def _ramp(steps: int, max_halvings: int, easy_iterations: int) -> ContinuationSettings:
    """The blend's path 0 → 1 for :meth:`BilayerStripFEM.solve_to`."""
    first = 1.0 / steps
    return ContinuationSettings(
        load_start=0.0, load_end=1.0, load_name="blend", step=first, max_step=1.0,
        min_step=first * 0.5**max_halvings, easy_iterations=easy_iterations,
        check_stability=False, switch_branch=False, load_tolerance=None)


def strip_support(V: dolfinx.fem.FunctionSpace, plate, strip: StripGeometry
                  ) -> list[dolfinx.fem.DirichletBC]:
    """Point supports that remove the six rigid motions and nothing else, all on the
    symmetry planes x = 0, y = 0 so that they also keep the mirror-symmetric gauge (see the
    module docstring)."""
    h2, top = strip.h_passive, strip.thickness
    if strip.quarter:
        fdim = V.mesh.topology.dim - 1
        bcs = []
        for component, side in ((0, "x_min"), (1, "y_min")):
            dofs = dolfinx.fem.locate_dofs_topological(V.sub(component), fdim,
                                                       plate.facets(side))
            bcs.append(dolfinx.fem.dirichletbc(np.float64(0.0), dofs, V.sub(component)))
        return bcs + point_constraints(V, (0.0, 0.0, h2), (2,))
    # u = 0 at the middle of the interface; u_x = u_y = 0 above it on the top face (no
    # rotation about x or y); u_y = 0 at a point of the interface's centre line (none about z).
    return (point_constraints(V, (0.0, 0.0, h2), (0, 1, 2))
            + point_constraints(V, (0.0, 0.0, top), (0, 1))
            + point_constraints(V, (min(strip.width, strip.length) / 2, 0.0, h2), (1,)))
