"""Directional bending of free-swelling PEGDA/PPGDMA polygon plates (second paper, Figs. 8-9).

A plate (a geometry file with a ``pegda`` layer on a ``ppgdma`` layer) swells by a uniform
eigenstretch λs in its PEGDA (the paper's "constant volume expansion", no diffusion), raised
from 1 to the equilibrium stretch of Eq. 5 by :class:`~hydrofold.solver.continuation.
Continuation` with the inertia check and branch switching. Small mismatch bends the plate
into a nearly spherical cap; at a bifurcation it turns nearly cylindrical, about one axis.
That axis is read off the curvature tensor at the centre. The alternative axis (the chosen
one turned by 90°) is imposed by holding points of that line at z = 0, as the paper
"imposes extra constraints" (the runs' records: :mod:`hydrofold.bilayer.plate_records`; the
comparison of their energies, energy maps and report: :mod:`hydrofold.bilayer.plate_study`).

Support (free swelling; :class:`hydrofold.scene.Support` kind ``mirror``), chosen to respect
the mirror x → −x that every plate here has (y is a symmetry axis): the bottom centre node
is fixed, u_x = 0 at the top centre node
(stops the tilt about y) and u_x = u_z = 0 at (0, arm) on the bottom (stop the rotation
about z and the tilt about x). These remove the six rigid motions and nothing else, and a
mirror-symmetric field satisfies the first two by itself, so states symmetric about y stay
exactly symmetric: on the symmetric meshes of the geometry module a cylinder about y or x
is then an exact equilibrium, which Newton can converge to although the cylinder's
orientation is an almost neutral mode of a nearly round plate. Units: mm, MPa, mJ.
"""

from __future__ import annotations

import dataclasses

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from petsc4py import PETSc

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
from hydrofold.bilayer.layers import PAPER_NU, LayerMaterials
from hydrofold.bilayer.measure import curvature_at_centre, principal
from hydrofold.bilayer.plate_records import BendingResult, PlateState
from hydrofold.geometry import signed_area
from hydrofold.io.plate_view import curvature_field
from hydrofold.mesh import PlateMesh
from hydrofold.model import SwellingSolid
from hydrofold.plate import PlateSolid
from hydrofold.problem import build_problem, support_conditions
from hydrofold.scene import EigenstretchLoading, Support
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.solver.stability import TangentAnalysis


def plate_materials(plate: PlateMesh, material: BilayerMaterial = TABLE1,
                    nu: float = PAPER_NU) -> dict:
    """PEGDA (eigenstrain neo-Hookean, λs = 1 to start) and PPGDMA (neo-Hookean) parameters
    of ``material`` (E1, E2) and ``nu``, by layer material name; a plate of anything else is
    refused."""
    parameters = LayerMaterials.of(material, nu).by_name()
    unknown = sorted(set(plate.materials) - set(parameters))
    if unknown:
        raise ValueError(f"plate geometry {plate.geometry.name!r}: materials {unknown} not "
                         f"allowed; a plate has layers of {sorted(parameters)}")
    return parameters


def plate_solid(plate: PlateMesh, material: BilayerMaterial = TABLE1,
                nu: float = PAPER_NU) -> SwellingSolid:
    """The plate's :class:`~hydrofold.model.SwellingSolid` of :func:`plate_materials`."""
    parameters = plate_materials(plate, material, nu)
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


def cylinder_pushes(solid: SwellingSolid | PlateSolid, radius: float, fit_radius: float,
                    body=None) -> list[PETSc.Vec]:
    """Branch-switching pushes for the cap → cylinder bifurcation: u_z fields that bend the
    current state's cap more across y than along it (a cylinder about y) and the reverse
    (about x), scaled to 1 at ``radius``, as vectors of ``solid``'s unknowns (the plate's:
    its mid-surface). Both are symmetric about y, so with the ``mirror`` support on a
    symmetric mesh the descent keeps that symmetry exactly. The cap's curvature is read
    from ``body`` (default ``solid``; the plate's thin-solid view)."""
    kappa = curvature_at_centre(curvature_field(body or solid), fit_radius)
    sign = 1.0 if np.trace(kappa) >= 0 else -1.0
    pushes = []
    for about_y in (1.0, -1.0):
        field_ = dolfinx.fem.Function(solid.u.function_space)
        displacement = field_.sub(0) if isinstance(solid, PlateSolid) else field_
        displacement.interpolate(lambda x, s=sign * about_y: np.vstack(
            [np.zeros_like(x[0]), np.zeros_like(x[0]), s * (x[0]**2 - x[1]**2) / radius**2]))
        pushes.append(field_.x.petsc_vec.copy())
    return pushes


def run_bending(plate: PlateMesh, loading: EigenstretchLoading = EigenstretchLoading(),  # noqa: B008 (frozen)
                material: BilayerMaterial = TABLE1, nu: float = PAPER_NU,
                constrained_axis_deg: float | None = None, fit_radius: float = 1.5,
                arm: float = 1.0, progress=None) -> tuple[BendingResult, SwellingSolid]:
    """Swell the plate to ``loading.stretch_end``. Free (stability and branch switching on,
    pushes from :func:`cylinder_pushes`) or, with ``constrained_axis_deg`` (0 or 90: x or y),
    bending imposed about that axis by u_z = 0 at the :data:`HELD_FRACTIONS` of the distance
    from the centre to the outline along it, on both sides; such a run is then released
    (:func:`release`). Returns the result and the solid in its final state (or the last
    converged one, with ``result.failure`` saying why the path stopped)."""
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
    prefix = f"hf_plate_{plate.geometry.name.replace('-', '_')}_"
    problem = build_problem(plate, plate_materials(plate, material, nu),
                            Support(kind="mirror", arm=arm, held=held), prefix)
    solid, minimiser = problem.solid, problem.minimiser
    settings = loading.continuation()
    if constrained_axis_deg is not None:  # the imposed shape is followed, not left
        settings = dataclasses.replace(settings, switch_branch=False)
    result = BendingResult([], constrained_axis_deg=constrained_axis_deg)
    radius = float(np.max(np.linalg.norm(outline_polygon(plate), axis=1)))

    def on_state(record, solid: SwellingSolid) -> None:
        result.states.append(plate_state(solid, record.load, record.kind,
                                         record.negative_eigenvalues, record.energy,
                                         fit_radius))
        if progress is not None:
            progress(result.states[-1])

    path = Continuation(solid, minimiser, settings, length_scale=thickness,
                        on_state=on_state,
                        on_critical=lambda point, modes: result.critical.append(point),
                        switch_directions=lambda modes: cylinder_pushes(solid, radius,
                                                                        fit_radius),
                        rigid_motions=problem.rigid_motions)
    try:
        failure = path.run().failure  # the solid ends at the last converged state
        result.failure = None if failure is None else failure.reason
    finally:
        path.destroy()
        problem.destroy()
    if constrained_axis_deg is not None and result.failure is None:
        last_u = solid.u.x.array.copy()
        free = Support(kind="mirror", arm=arm)
        result.released = release(solid, support_conditions(free, plate, solid.V),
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
