"""Directional bending of free-swelling PEGDA/PPGDMA polygon plates (second paper, Figs. 8-9).

A plate (a geometry file with a ``pegda`` layer on a ``ppgdma`` layer) swells by a uniform
eigenstretch λs in its PEGDA (the paper's "constant volume expansion", no diffusion), raised
from 1 to the equilibrium stretch of Eq. 5 by :class:`~hydrofold.solver.continuation.
Continuation` with the inertia check and branch switching. Small mismatch bends the plate
into a nearly spherical cap; at a bifurcation it turns nearly cylindrical, about one axis.
That axis is read off the curvature tensor at the centre. The alternative axis (the chosen
one turned by 90°) is imposed by holding points of that line at z = 0, as the paper
"imposes extra constraints", and the two total elastic energies are compared.

Support (free swelling), chosen to respect the mirror x → −x that every plate here has
(y is a symmetry axis): the bottom centre node is fixed, u_x = 0 at the top centre node
(stops the tilt about y) and u_x = u_z = 0 at (0, arm) on the bottom (stop the rotation
about z and the tilt about x). These remove the six rigid motions and nothing else, and a
mirror-symmetric field satisfies the first two by itself, so states symmetric about y stay
exactly symmetric: on the symmetric meshes of the geometry module a cylinder about y or x
is then an exact equilibrium, which Newton can converge to although the cylinder's
orientation is an almost neutral mode of a nearly round plate. Units: mm, MPa, mJ.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial, swelling_stretch
from hydrofold.geometry import PlateMesh, signed_area
from hydrofold.materials import EigenstrainParameters, ElasticParameters
from hydrofold.model import SwellingSolid, point_constraints
from hydrofold.solver.continuation import (
    Continuation,
    ContinuationError,
    ContinuationSettings,
    CriticalPoint,
)
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.solver.stability import TangentAnalysis

#: Poisson's ratio of both rubbers in the paper's FEM ("to approximate incompressibility").
PAPER_NU = 0.49
ACTIVE, PASSIVE = "pegda", "ppgdma"  # layer material names in the plate geometry files


@dataclass(frozen=True)
class PlateLoading:
    """The path in λs and its step control (λs − 1 is ~0.2 at the paper's swelling)."""

    stretch_end: float = float(swelling_stretch(TABLE1.C0, TABLE1))
    step: float = 0.004
    max_step: float = 0.02
    min_step: float = 1e-6
    bisection_tol: float = 1e-5
    perturbation: float = 0.1  # switching amplitude, in plate thicknesses
    max_switch_attempts: int = 2  # amplitudes ×1, ×2, each sign

    def settings(self) -> ContinuationSettings:
        return ContinuationSettings(
            mu_start=1.0, mu_end=self.stretch_end, step=self.step, max_step=self.max_step,
            min_step=self.min_step, bisection_tol=self.bisection_tol,
            perturbation=self.perturbation, max_switch_attempts=self.max_switch_attempts)


@dataclass
class PlateState:
    """One converged state: λs, curvature tensor at the centre (1/mm), energy (mJ)."""

    stretch: float
    kind: str
    negative_eigenvalues: int
    curvatures: tuple[float, float]  # principal, |κ1| ≥ |κ2|
    axis_deg: float  # direction of the bending axis (the κ2 direction), degrees in [0, 180)
    energy: float


@dataclass
class BendingResult:
    """A run to the final swelling: its path, critical points and final state."""

    states: list[PlateState]
    critical: list[CriticalPoint] = field(default_factory=list)
    constrained_axis_deg: float | None = None
    failure: str | None = None  # why the path stopped short of the final swelling
    #: An imposed run's final state with the held points let go (see :func:`release`);
    #: None if that did not converge or the run is free.
    released: PlateState | None = None

    @property
    def final(self) -> PlateState:
        return self.states[-1]


def plate_solid(plate: PlateMesh, material: BilayerMaterial = TABLE1,
                nu: float = PAPER_NU) -> SwellingSolid:
    """PEGDA (eigenstrain neo-Hookean, λs = 1 to start) on PPGDMA (neo-Hookean)."""
    parameters = {ACTIVE: EigenstrainParameters(material.E1, nu, 1.0),
                  PASSIVE: ElasticParameters(material.E2, nu)}
    unknown = sorted(set(plate.materials) - set(parameters))
    if unknown:
        raise ValueError(f"plate geometry {plate.geometry.name!r}: materials {unknown} not "
                         f"allowed; a plate has layers of {sorted(parameters)}")
    return SwellingSolid(plate.mesh, plate.cell_tags, plate.materials,
                         {k: parameters[k] for k in plate.materials},
                         degree=plate.geometry.mesh.degree)


#: Where bending about an imposed axis is enforced: u_z = 0 at these fractions of the way
#: from the centre to the outline along the axis, each side.
HELD_FRACTIONS = (0.3, 0.6)


def half_chord(polygon: np.ndarray, direction: np.ndarray) -> float:
    """Distance (mm) from the origin to the outline ``polygon`` (k × 2, around the origin)
    along the unit ``direction``."""
    hits = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        matrix = np.column_stack([direction, a - b])
        if abs(np.linalg.det(matrix)) < 1e-14:
            continue
        t, s = np.linalg.solve(matrix, a)
        if t > 0 and -1e-12 <= s <= 1 + 1e-12:
            hits.append(t)
    return float(min(hits))


def plate_support(V: dolfinx.fem.FunctionSpace, thickness: float, arm: float,
                  held: Sequence[tuple[float, float]] = ()) -> list[dolfinx.fem.DirichletBC]:
    """The mirror-compatible rigid-motion support of the module docstring (``thickness``:
    the plate's, mm), plus u_z = 0 at the bottom points ``held`` (mm), the constraint that
    imposes bending about an axis."""
    bcs = (point_constraints(V, (0.0, 0.0, 0.0), (0, 1, 2))
           + point_constraints(V, (0.0, 0.0, thickness), (0,))
           + point_constraints(V, (0.0, arm, 0.0), (0, 2)))
    for x, y in held:
        bcs += point_constraints(V, (x, y, 0.0), (2,))
    return bcs


def cylinder_pushes(solid: SwellingSolid, radius: float, fit_radius: float
                    ) -> list[PETSc.Vec]:
    """Branch-switching pushes for the cap → cylinder bifurcation: u_z fields that bend the
    current state's cap more across y than along it (a cylinder about y) and the reverse
    (about x), scaled to 1 at ``radius``. Both are symmetric about y, so with
    :func:`plate_support` on a symmetric mesh the descent keeps that symmetry exactly."""
    kappa = curvature_at_centre(solid.u, fit_radius)
    sign = 1.0 if np.trace(kappa) >= 0 else -1.0
    pushes = []
    for about_y in (1.0, -1.0):
        field_ = dolfinx.fem.Function(solid.V)
        field_.interpolate(lambda x, s=sign * about_y: np.vstack(
            [np.zeros_like(x[0]), np.zeros_like(x[0]), s * (x[0]**2 - x[1]**2) / radius**2]))
        pushes.append(field_.x.petsc_vec.copy())
    return pushes


def curvature_at_centre(u: dolfinx.fem.Function, radius: float) -> np.ndarray:
    """Curvature tensor (1/mm, 2 × 2, in the reference x-y frame) of the deformed bottom face
    at the centre: its nodes within ``radius`` of the centre are fitted by a quartic graph
    z(p, q) = c + g·(p, q) + ½ (p, q) κ (p, q)ᵀ + cubic + quartic terms in a frame whose z is
    the fitted normal (two passes: the first finds the normal). The higher terms keep κ
    exact to O((κ r)⁴) where a plain quadric is off by ~(κ r)²/4 (8 % at κ r = 0.6).
    Collective; the same on every rank. Needs at least 25 nodes in the disc."""
    V = u.function_space
    n_owned = V.dofmap.index_map.size_local
    X = V.tabulate_dof_coordinates()[:n_owned]
    near = (np.abs(X[:, 2]) < 1e-9) & (np.hypot(X[:, 0], X[:, 1]) <= radius)
    x = X[near] + u.x.array.reshape(-1, 3)[:n_owned][near]
    comm = V.mesh.comm
    count = comm.allreduce(len(x))
    if count < 25:
        raise ValueError(f"curvature fit: only {count} bottom-face nodes within {radius} mm "
                         "of the centre (need 25); use a larger radius or a finer mesh")
    centre = comm.allreduce(x.sum(axis=0)) / count
    frame = np.eye(3)
    for _ in range(2):
        p, q, z = ((x - centre) @ frame.T).T  # coordinates in the current frame
        basis = np.column_stack([p**i * q**j for d in range(5) for i, j in
                                 ((d - j, j) for j in range(d + 1))])
        coef = np.linalg.solve(comm.allreduce(basis.T @ basis), comm.allreduce(basis.T @ z))
        normal = frame.T @ np.array([-coef[1], -coef[2], 1.0])
        normal /= np.linalg.norm(normal)
        t1 = frame[0] - (frame[0] @ normal) * normal
        t1 /= np.linalg.norm(t1)
        frame = np.array([t1, np.cross(normal, t1), normal])
    # basis order: 1, p, q, p², pq, q², ...: z = ... + c3 p² + c4 pq + c5 q²
    kappa = np.array([[2 * coef[3], coef[4]], [coef[4], 2 * coef[5]]])
    # Back to the reference in-plane frame (the tangent frame is nearly aligned with it).
    R = frame[:2, :2]
    return R.T @ kappa @ R


def principal(kappa: np.ndarray) -> tuple[tuple[float, float], float]:
    """Principal curvatures (|κ1| ≥ |κ2|) and the bending-axis angle: the direction of κ2
    (the generator of a cylinder), degrees in [0, 180)."""
    values, vectors = np.linalg.eigh(kappa)
    order = np.argsort(-np.abs(values))
    k1, k2 = values[order]
    generator = vectors[:, order[1]]
    return (float(k1), float(k2)), float(np.degrees(np.arctan2(generator[1], generator[0])) % 180)


def run_bending(plate: PlateMesh, loading: PlateLoading = PlateLoading(),
                material: BilayerMaterial = TABLE1, nu: float = PAPER_NU,
                constrained_axis_deg: float | None = None, fit_radius: float = 1.5,
                arm: float = 1.0, progress=None) -> tuple[BendingResult, SwellingSolid]:
    """Swell the plate to ``loading.stretch_end``. Free (stability and branch switching on,
    pushes from :func:`cylinder_pushes`) or, with ``constrained_axis_deg`` (0 or 90: x or y),
    bending imposed about that axis by u_z = 0 at the :data:`HELD_FRACTIONS` of the distance
    from the centre to the outline along it, on both sides; such a run is then released
    (:func:`release`). Returns the result and the solid in its final state (or the last
    converged one, with ``result.failure`` saying why the path stopped)."""
    solid = plate_solid(plate, material, nu)
    thickness = plate.geometry.thickness
    held = []
    if constrained_axis_deg is not None:
        if constrained_axis_deg not in (0.0, 90.0):
            raise ValueError(f"constrained_axis_deg must be 0 or 90 (x or y, the axes the "
                             f"support keeps symmetric), got {constrained_axis_deg}")
        a = np.radians(constrained_axis_deg)
        e = np.array([np.cos(a), np.sin(a)])
        for sign in (-1.0, 1.0):
            reach = half_chord(outline_polygon(plate), sign * e)
            held += [tuple(sign * f * reach * e) for f in HELD_FRACTIONS]
    bcs = plate_support(solid.V, thickness, arm, held)
    prefix = f"hf_plate_{plate.geometry.name.replace('-', '_')}_"
    minimiser = EnergyMinimiser(solid.energy, solid.u, bcs, prefix=prefix)
    settings = loading.settings()
    if constrained_axis_deg is not None:  # the imposed shape is followed, not left
        settings = dataclasses.replace(settings, switch_branch=False)
    result = BendingResult([], constrained_axis_deg=constrained_axis_deg)
    last_u = solid.u.x.array.copy()  # the last converged state
    radius = float(np.max(np.linalg.norm(outline_polygon(plate), axis=1)))

    def on_state(record, solid: SwellingSolid) -> None:
        result.states.append(plate_state(solid, record.mu, record.kind,
                                         record.negative_eigenvalues, record.energy,
                                         fit_radius))
        last_u[:] = solid.u.x.array
        if progress is not None:
            progress(result.states[-1])

    path = Continuation(solid, minimiser, settings, length_scale=thickness,
                        on_state=on_state,
                        on_critical=lambda point, modes: result.critical.append(point),
                        switch_directions=lambda modes: cylinder_pushes(solid, radius,
                                                                        fit_radius))
    try:
        path.run()
    except ContinuationError as err:  # keep the path so far; the summary says where it stopped
        result.failure = str(err)
        if result.states:
            solid.load = result.final.stretch
            solid.u.x.array[:] = last_u
    finally:
        path.destroy()
        minimiser.destroy()
    if constrained_axis_deg is not None and result.failure is None:
        result.released = release(solid, plate_support(solid.V, thickness, arm),
                                  prefix + "release_", fit_radius)
        solid.u.x.array[:] = last_u
    return result, solid


def plate_state(solid: SwellingSolid, stretch: float, kind: str, negative: int,
                energy: float, fit_radius: float) -> PlateState:
    """The plate's current state as a :class:`PlateState` (curvatures at the centre)."""
    curvatures, axis_deg = principal(curvature_at_centre(solid.u, fit_radius))
    return PlateState(stretch, kind, negative, curvatures, axis_deg, energy)


def release(solid: SwellingSolid, bcs: list[dolfinx.fem.DirichletBC], prefix: str,
            fit_radius: float, max_iterations: int = 25) -> PlateState | None:
    """Newton from the solid's state with the support ``bcs`` only (the held points of an
    imposed run let go): the free equilibrium of that shape if it converges (kind
    ``released``, with its inertia: 0 negative eigenvalues = the free plate can stay bent
    about that axis), None if not. Leaves the solid at Newton's last iterate."""
    minimiser = EnergyMinimiser(solid.energy, solid.u, bcs, prefix=prefix)
    analysis = TangentAnalysis(minimiser, solid.load_derivative_energy())
    try:
        outcome = minimiser.solve(max_iterations=max_iterations)
        if not outcome.converged:
            return None
        analysis.update()
        negative = analysis.inertia().negative
        energy = minimiser.assemble_energy() * solid.stress_scale
        return plate_state(solid, float(solid.load), "released", negative, energy, fit_radius)
    finally:
        analysis.destroy()
        minimiser.destroy()


def cell_energies(solid: SwellingSolid) -> np.ndarray:
    """Elastic energy (mJ = MPa mm³) of each owned cell: ∫ ψ dX per cell."""
    Q = dolfinx.fem.functionspace(solid.mesh, ("DG", 0))
    q = ufl.TestFunction(Q)
    form = sum(density * q * solid.measures[name] for name, density in solid.densities.items())
    vector = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(form))
    n = Q.dofmap.index_map.size_local
    values = vector.array[:n].copy()
    vector.destroy()
    return values


def areal_energy_density(solid: SwellingSolid) -> tuple[np.ndarray, np.ndarray] | None:
    """Energy per reference area (mJ/mm²) of each column of cells through the thickness,
    with the column's footprint (k × 4 × 2 corner coordinates, mm), on rank 0 (else None).
    The plate is an extrusion, so the cells of a column share their footprint."""
    mesh = solid.mesh
    n = mesh.topology.index_map(3).size_local
    energies = cell_energies(solid)
    vertices = dolfinx.mesh.entities_to_geometry(mesh, 3, np.arange(n, dtype=np.int32))
    bottom = np.array([_footprint(mesh.geometry.x[v]) for v in vertices]).reshape(-1, 4, 2)
    gathered = mesh.comm.gather((bottom, energies), root=0)
    if mesh.comm.rank != 0:
        return None
    footprints = np.concatenate([g[0] for g in gathered])
    energies = np.concatenate([g[1] for g in gathered])
    keys = np.round(footprints.mean(axis=1), 6)
    unique, index = np.unique(keys, axis=0, return_inverse=True)
    index = index.ravel()
    total = np.bincount(index, weights=energies)
    first = np.zeros(len(unique), dtype=int)
    first[index[::-1]] = np.arange(len(index))[::-1]
    shapes = footprints[first]
    area = np.abs([signed_area(q) for q in shapes])
    return shapes, total / area


def _footprint(corners: np.ndarray) -> np.ndarray:
    """The 4 lowest of a hexahedron's 8 corners (x, y), in order around their centre."""
    low = corners[np.argsort(corners[:, 2])[:4], :2]
    angle = np.arctan2(*(low - low.mean(axis=0)).T[::-1])
    return low[np.argsort(angle)]


def edge_energy_ratios(outline: np.ndarray, shapes: np.ndarray, density: np.ndarray,
                       band: float) -> list[float]:
    """For each edge of the polygon ``outline`` (k × 2, in order), the mean areal energy
    density of the columns within ``band`` of the edge's middle 60 %, divided by that of the
    interior (farther than 2·band from every edge). Below 1: the edge relaxes (edge
    effect)."""
    centres = shapes.mean(axis=1)
    k = len(outline)
    distances = []
    for i in range(k):
        a, b = outline[i], outline[(i + 1) % k]
        t = np.clip((centres - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        distances.append((t, np.linalg.norm(centres - (a + t[:, None] * (b - a)), axis=1)))
    nearest = np.min([d for _, d in distances], axis=0)
    interior = density[nearest > 2 * band].mean()
    ratios = []
    for t, d in distances:
        chosen = (d <= band) & (t > 0.2) & (t < 0.8)
        ratios.append(float(density[chosen].mean() / interior))
    return ratios


# -- the study: the free run and bending imposed about each candidate axis -------------------
@dataclass
class AxisComparison:
    """The free run and runs with bending imposed about candidate axes (degrees from +x)."""

    name: str
    free: BendingResult
    imposed: dict[float, BendingResult]
    edge_ratios: dict[str, list[float]]  # run label → per outline edge

    def runs(self) -> dict[str, BendingResult]:
        return {"free": self.free, **{f"axis {a:g}°": r for a, r in self.imposed.items()}}

    @property
    def imposed_axis(self) -> float:
        """The candidate axis of lowest imposed energy at the final swelling (the paper's
        comparison); NaN if no imposed run finished."""
        finished = [a for a, r in self.imposed.items() if r.failure is None]
        return min(finished, key=lambda a: self.imposed[a].final.energy, default=float("nan"))

    @property
    def imposed_saving(self) -> float:
        """(E_other − E_lower) / E_other over the imposed runs of the two candidates; NaN
        unless both reached the final swelling."""
        return _saving([r.final.energy for r in self.imposed.values() if r.failure is None])

    @property
    def constraint_cost(self) -> float:
        """(E_imposed − E_free) / E_free for :attr:`imposed_axis`: what the extra
        constraints cost where they impose (nearly) the shape the plate takes anyway; a
        saving smaller than this is not resolved by the imposed runs."""
        e_free = self.free.final.energy
        if not np.isfinite(self.imposed_axis):
            return float("nan")
        return (self.imposed[self.imposed_axis].final.energy - e_free) / e_free

    @property
    def released_axis(self) -> float:
        """The candidate whose released cylinder (a free equilibrium) has the lower energy;
        NaN unless every release converged."""
        if any(r.released is None for r in self.imposed.values()):
            return float("nan")
        return min(self.imposed, key=lambda a: self.imposed[a].released.energy)

    @property
    def released_saving(self) -> float:
        """(E_other − E_lower) / E_other over the released cylinders of the two
        candidates; NaN unless both releases converged."""
        released = [r.released for r in self.imposed.values()]
        if any(state is None for state in released):
            return float("nan")
        return _saving([state.energy for state in released])


def _saving(energies: list[float]) -> float:
    """(E_second − E_lowest) / E_second; NaN for fewer than two energies."""
    if len(energies) < 2:
        return float("nan")
    lowest, second = sorted(energies)[:2]
    return (second - lowest) / second


def outline_polygon(plate: PlateMesh) -> np.ndarray:
    """Corners of a polygon or rectangle outline, in order (mm)."""
    shape = plate.geometry.outline
    if shape.kind == "polygon":
        return np.asarray(shape.points, dtype=float)
    if shape.kind == "rectangle":
        (cx, cy), w, h = shape.center, 0.5 * shape.width, 0.5 * shape.height
        return np.array([[cx - w, cy - h], [cx + w, cy - h], [cx + w, cy + h], [cx - w, cy + h]])
    raise ValueError(f"plate geometry {plate.geometry.name!r}: outline kind {shape.kind!r} "
                     "not allowed for the edge analysis; use 'polygon' or 'rectangle'")


def compare_axes(plate: PlateMesh, axes: Sequence[float] = (90.0, 0.0),
                 loading: PlateLoading = PlateLoading(), band: float = 1.0,
                 progress=None) -> tuple[AxisComparison, dict]:
    """The free run, then one run per candidate axis with bending imposed about it.
    Returns the comparison and, on rank 0, the energy maps {label: (shapes, density)}
    (``band``, mm: the edge band of :func:`edge_energy_ratios`)."""
    polygon = outline_polygon(plate)
    maps, ratios, results = {}, {}, {}
    for axis in (None, *axes):
        label = "free" if axis is None else f"axis {axis:g}°"
        result, solid = run_bending(plate, loading, constrained_axis_deg=axis,
                                    progress=None if progress is None
                                    else (lambda s, label=label: progress(label, s)))
        results[axis] = result
        gathered = areal_energy_density(solid)
        if gathered is not None:
            maps[label] = gathered
            ratios[label] = edge_energy_ratios(polygon, *gathered, band)
        ratios[label] = plate.mesh.comm.bcast(ratios.get(label), root=0)
    free = results.pop(None)
    return AxisComparison(plate.geometry.name, free, results, ratios), maps


def write_comparison(out, comparison: AxisComparison, maps: dict,
                     polygon: np.ndarray) -> dict:
    """path_<run>.csv, energy_density.png, curvatures.png and summary.json in ``out``;
    returns the summary. An edge counts as relaxing (edge effect) where its ratio of
    :func:`edge_energy_ratios` is below the mean over all edges and runs of the plate.
    Rank 0 writes (call on every rank)."""
    import json
    from pathlib import Path

    from hydrofold.io import atomic

    out = Path(out)
    threshold = float(np.mean([r for v in comparison.edge_ratios.values() for r in v]))
    runs = comparison.runs()
    summary = {
        "name": comparison.name,
        "critical_points": [dataclasses.asdict(c) for c in comparison.free.critical],
        "runs": {label: _final_summary(r) for label, r in runs.items()},
        "imposed_axis_deg": comparison.imposed_axis,
        "imposed_saving": comparison.imposed_saving,
        "constraint_cost": comparison.constraint_cost,
        "released_axis_deg": comparison.released_axis,
        "released_saving": comparison.released_saving,
        "edge_ratios": comparison.edge_ratios,
        "edge_threshold": threshold,
        "edges_with_edge_effect": {k: int(sum(r < threshold for r in v))
                                   for k, v in comparison.edge_ratios.items()},
    }
    if MPI.COMM_WORLD.rank != 0:
        return summary
    for label, result in runs.items():
        rows = ["stretch,kind,negative_eigenvalues,kappa1_per_mm,kappa2_per_mm,axis_deg,"
                "energy_mJ"]
        rows += [f"{s.stretch:.8g},{s.kind},{s.negative_eigenvalues},{s.curvatures[0]:.6g},"
                 f"{s.curvatures[1]:.6g},{s.axis_deg:.3f},{s.energy:.10g}" for s in result.states]
        tag = label.replace("axis ", "axis").replace("°", "")
        atomic.write_text(out / f"path_{tag}.csv", "\n".join(rows) + "\n")
    _plot_maps(out / "energy_density.png", comparison, maps, polygon, threshold)
    _plot_curvatures(out / "curvatures.png", comparison)
    atomic.write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def comparison_table(summaries: Sequence[dict]) -> str:
    """Markdown table of :func:`write_comparison` summaries (runs about y = 90° and x = 0°),
    computed from their runs' energies: the free run's critical points and final state, the
    imposed runs (the paper's comparison: lower one, saving, the constraint's own cost), the
    released cylinders (free equilibria: energy, negative eigenvalues, lower one, saving) and
    the relaxing-edge counts (free / y / x)."""
    def energy(state: dict | None, failure: str | None = None) -> str:
        if state is None:
            return "not converged"
        if failure is not None:
            return f"stopped at λs = {state['stretch']:.4f}"
        return f"{state['energy_mJ']:.6f} ({state['negative_eigenvalues']})"

    def lower(energies: dict[str, float | None]) -> str:
        if any(e is None for e in energies.values()):
            return "—"
        (a, ea), (b, eb) = sorted(energies.items(), key=lambda item: item[1])
        if eb - ea <= 1e-12 * eb:  # round-off: equivalent axes
            return f"equal ({(eb - ea) / eb:.0e})"
        return f"{a}, {100 * (eb - ea) / eb:.4f} %"

    rows = ["| plate | critical points of the free run (λs) | free: axis (°), negative | "
            "κ1, κ2 free (1/mm) | E free (mJ) | imposed about y / x: E (mJ, negative) | "
            "imposed: lower, saving | constraint cost | released about y / x: E (mJ, "
            "negative) | released: lower, saving | relaxing edges free / y / x |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s in summaries:
        runs, edges = s["runs"], s["edges_with_edge_effect"]
        free, y, x = runs["free"], runs["axis 90°"], runs["axis 0°"]
        critical = ", ".join(f"{c['mu_c']:.4f} ({c['kind']} ×{c['multiplicity']}"
                             f"{', switched' if c['switched'] else ''})"
                             for c in s["critical_points"]) or "none"
        imposed = {a: (r["energy_mJ"] if r["failure"] is None else None)
                   for a, r in (("y", y), ("x", x))}
        released = {a: (r["released"] or {}).get("energy_mJ") for a, r in (("y", y), ("x", x))}
        cost = "—" if imposed["y"] is None or imposed["x"] is None else \
            f"{100 * (min(imposed.values()) - free['energy_mJ']) / free['energy_mJ']:.4f} %"
        k1, k2 = free["kappa_per_mm"]
        rows.append(
            f"| {s['name']} | {critical} | {free['axis_deg']:.2f}, "
            f"{free['negative_eigenvalues']} | {k1:+.3f}, {k2:+.3f} | "
            f"{energy(free, free['failure'])} | {energy(y, y['failure'])} / "
            f"{energy(x, x['failure'])} | {lower(imposed)} | {cost} | "
            f"{energy(y['released'])} / {energy(x['released'])} | {lower(released)} | "
            f"{edges['free']} / {edges['axis 90°']} / {edges['axis 0°']} |")
    return "\n".join(rows) + "\n"


def _final_summary(result: BendingResult) -> dict:
    summary = _state_summary(result.final)
    summary.update(imposed_axis_deg=result.constrained_axis_deg, failure=result.failure)
    if result.constrained_axis_deg is not None:
        summary["released"] = None if result.released is None else \
            _state_summary(result.released)
    return summary


def _state_summary(state: PlateState) -> dict:
    return {"stretch": state.stretch, "energy_mJ": state.energy,
            "kappa_per_mm": list(state.curvatures), "axis_deg": state.axis_deg,
            "negative_eigenvalues": state.negative_eigenvalues}


def _plot_maps(path, comparison: AxisComparison, maps: dict, polygon: np.ndarray,
               threshold: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    from hydrofold.io import atomic

    runs = comparison.runs()
    vmax = max(float(np.percentile(d, 99)) for _, d in maps.values())
    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 4.2), layout="constrained")
    for ax, (label, result) in zip(axes, runs.items()):
        shapes, density = maps[label]
        collection = PolyCollection(shapes, array=density, cmap="viridis", clim=(0, vmax),
                                    edgecolors="none")
        ax.add_collection(collection)
        axis = result.final.axis_deg if result.constrained_axis_deg is None \
            else result.constrained_axis_deg
        a, r = np.radians(axis), np.abs(polygon).max()
        ax.plot([-r * np.cos(a), r * np.cos(a)], [-r * np.sin(a), r * np.sin(a)], "w--", lw=1)
        for i, ratio in enumerate(comparison.edge_ratios[label]):
            if ratio < threshold:
                ax.plot(*(0.5 * (polygon[i] + polygon[(i + 1) % len(polygon)])), "rx", ms=9,
                        mew=2)
        closed = np.vstack([polygon, polygon[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "k-", lw=0.8)
        ax.set_aspect("equal")
        ax.set_title(f"{label}: E = {result.final.energy:.4f} mJ", fontsize=9)
        ax.set_xlabel("x (mm)")
    fig.colorbar(collection, ax=axes, label="elastic energy per area (mJ/mm²)")
    fig.suptitle(f"{comparison.name}: imposed about {comparison.imposed_axis:g}° saves "
                 f"{100 * comparison.imposed_saving:.3f} %, released cylinders: "
                 f"{comparison.released_axis:g}° lower by {100 * comparison.released_saving:.4f} %"
                 " (x: edge effect)")
    atomic.write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)


def _plot_curvatures(path, comparison: AxisComparison) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hydrofold.io import atomic

    fig, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    states = comparison.free.states
    s = np.array([st.stretch for st in states])
    k = np.array([st.curvatures for st in states])
    ax.plot(s, np.abs(k[:, 0]), "o-", ms=3, label="|κ1| (free)")
    ax.plot(s, np.abs(k[:, 1]), "s-", ms=3, label="|κ2| (free)")
    for c in comparison.free.critical:
        ax.axvline(c.mu_c, color="k", ls=":", lw=0.8)
    ax.set_xlabel("PEGDA eigenstretch λs")
    ax.set_ylabel("principal curvature at the centre (1/mm)")
    ax.set_title(f"{comparison.name}: sphere → cylinder (dotted: critical points)")
    ax.legend(fontsize=8)
    atomic.write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)
