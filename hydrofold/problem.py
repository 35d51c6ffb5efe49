"""The problem factory: a meshed plate → its swelling solid → supports → Newton solver.

Every run builds its problem here: the gel scenes (:mod:`hydrofold.run`), the PEGDA/PPGDMA
strips, plates and water-driven plates (:mod:`hydrofold.bilayer`) and the benchmarks, so a
support or a solver option means the same everywhere. The supports are the data of a scene's
``[support]`` table (:class:`hydrofold.scene.Support`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import dolfinx
import numpy as np
from mpi4py import MPI

from hydrofold.geometry import path_facet_tag
from hydrofold.materials import ElasticParameters
from hydrofold.mesh import PlateMesh, facet_corners
from hydrofold.model import (
    BeamRim,
    Material,
    SwellingSolid,
    clamp,
    point_constraints,
    rigid_motions,
    rigid_support,
)
from hydrofold.plate import MidSurface, PlateSettings, PlateSolid
from hydrofold.scene import PLATE_SUPPORTS, SYMMETRY_FACES, Support
from hydrofold.solver.snes import EnergyMinimiser


@dataclass
class Problem:
    """A plate's solid (the 3D solid or the plate model), its Dirichlet conditions and its
    Newton solver."""

    plate: PlateMesh | MidSurface
    solid: SwellingSolid | PlateSolid
    bcs: list[dolfinx.fem.DirichletBC]
    minimiser: EnergyMinimiser
    #: Which of the six rigid motions (:func:`~hydrofold.model.rigid_motions`) the
    #: conditions hold at points only, without reaction: the plate's free motions.
    free_motions: tuple[int, ...] = ()

    def rigid_motions(self) -> list[dolfinx.fem.Function]:
        """The free motions of the current configuration (the deflation space of
        :class:`~hydrofold.solver.stability.TangentAnalysis`)."""
        if not self.free_motions:
            return []
        motions = rigid_motions(self.solid.V, self.solid.u)
        return [motions[i] for i in self.free_motions]

    def destroy(self) -> None:
        self.minimiser.destroy()


def build_problem(plate: PlateMesh, materials: Mapping[str, Material], support: Support,
                  prefix: str, options: Mapping[str, object] | None = None,
                  quadrature_degree: int = 4,
                  stretch_fields: Mapping[str, dolfinx.fem.Function] | None = None
                  ) -> Problem:
    """The :class:`Problem` of ``plate``: a :class:`~hydrofold.model.SwellingSolid` of the
    plate's materials (parameters from ``materials``, which may hold more; displacement
    degree from the geometry's mesh settings), the ``support`` and an
    :class:`~hydrofold.solver.snes.EnergyMinimiser` under the PETSc options ``prefix``
    (``options`` override its defaults); ``stretch_fields``: eigenstretch fields of
    eigenstrain materials (see :class:`~hydrofold.model.SwellingSolid`). A dead load is set
    afterwards (``problem.minimiser.external_force``)."""
    missing = sorted(set(plate.materials) - set(materials))
    if missing:
        raise ValueError(f"plate {plate.geometry.name!r}: no parameters for materials "
                         f"{missing}; given: {sorted(materials)}")
    solid = SwellingSolid(plate.mesh, plate.cell_tags, plate.materials,
                          {name: materials[name] for name in plate.materials},
                          degree=plate.geometry.mesh.degree,
                          quadrature_degree=quadrature_degree, stretch_fields=stretch_fields,
                          beams=beam_rims(plate, materials))
    points, others = _support_parts(support, plate, solid.V)
    bcs = points + others
    minimiser = EnergyMinimiser(solid.energy, solid.u, bcs, prefix=prefix, options=options,
                                extra_energy=solid.beam_energy)
    return Problem(plate, solid, bcs, minimiser, free_motions(solid, points, others))


def build_plate_problem(surface: MidSurface, materials: Mapping[str, Material],
                        support: Support, prefix: str, settings: PlateSettings | None = None,
                        options: Mapping[str, object] | None = None) -> Problem:
    """The :class:`Problem` of a plate model's mid-surface (:mod:`hydrofold.plate`,
    :func:`~hydrofold.plate.mesh_midsurface`): the :class:`~hydrofold.plate.PlateSolid` of
    its stacks, the support and the Newton solver (as :func:`build_problem`). The reaction-free
    supports (``PLATE_SUPPORTS``: each removes the rigid motions only) hold the mid-surface
    by the 3-2-1 support at ``support.centre``, with held points; ValueError otherwise.
    ``mirror`` takes the support's arm along y, on the mirror line x = centre_x, so a state
    symmetric about it stays so (the arm along x would turn it about z by the arm's point's
    u_y over the arm)."""
    if support.kind not in PLATE_SUPPORTS:
        raise ValueError(f"support kind {support.kind!r}: the plate model takes "
                         f"{', '.join(PLATE_SUPPORTS)}")
    solid = PlateSolid(surface, materials, settings or PlateSettings())
    cx, cy = support.centre
    points = rigid_support(solid.V, (cx, cy, 0.0), support.arm,
                           along="y" if support.kind == "mirror" else "x")
    others = held_points(support, solid.V)
    minimiser = EnergyMinimiser(solid.energy, solid.u, points + others, prefix=prefix,
                                options=options, parts=solid.parts)
    return Problem(surface, solid, points + others, minimiser,
                   free_motions(solid, points, others))


def free_motions(solid: SwellingSolid | PlateSolid, points: list[dolfinx.fem.DirichletBC],
                 others: list[dolfinx.fem.DirichletBC]) -> tuple[int, ...]:
    """The rigid motions (indices into :func:`~hydrofold.model.rigid_motions`) that the
    reaction-free ``points`` hold and the ``others`` (faces, held points) allow: those that
    vanish on every dof of ``others``; none without ``points``."""
    if not points:
        return ()
    dofs = np.concatenate([bc.dof_indices()[0] for bc in others] or [np.zeros(0, np.int32)])
    comm = solid.u.function_space.mesh.comm
    free = []
    for i, motion in enumerate(rigid_motions(solid.V, solid.u)):
        largest = float(np.max(np.abs(motion.x.array[dofs]), initial=0.0))
        if comm.allreduce(largest, op=MPI.MAX) <= 1e-12:
            free.append(i)
    return tuple(free)


def beam_rims(plate: PlateMesh, materials: Mapping[str, Material]) -> list[BeamRim]:
    """The beam rims (rims with a section) of ``plate``, on the side faces of their curves
    or the interior faces of their path, of their (elastic) materials."""
    geometry = plate.geometry
    beams = []
    for j, rim in enumerate(geometry.rims):
        if not rim.is_beam:
            continue
        material = materials.get(rim.material)
        if not isinstance(material, ElasticParameters):
            raise ValueError(f"rims[{j}]: a beam's material must be elastic (E, nu); "
                             f"{rim.material!r} is {type(material).__name__}")
        stiffness = rim.stiffness(material.E, material.nu, geometry.thickness)
        bond_z, other_z = rim.bond(geometry.cell_planes())
        if rim.path is not None:
            facets = plate.facet_tags.find(path_facet_tag(j))
        else:
            facets = np.unique(np.concatenate([plate.facets(name) for name in rim.curves]))
        facets = _faces_between(plate.mesh, facets, bond_z, other_z)
        beams.append(BeamRim(
            name=f"rim{j}", interior=rim.path is not None,
            facet_tags=dolfinx.mesh.meshtags(plate.mesh, plate.mesh.topology.dim - 1,
                                             facets, np.ones(len(facets), dtype=np.int32)),
            EA=stiffness["EA_N"], GAs=stiffness["GAs_N"], EI=stiffness["EI_out_of_plane_N_mm2"],
            GJ=stiffness["GJ_N_mm2"], z=stiffness["centroid_z_mm"], bond_z=bond_z,
            face_height=abs(other_z - bond_z)))
    return beams


def _faces_between(mesh: dolfinx.mesh.Mesh, facets: np.ndarray, z0: float, z1: float
                   ) -> np.ndarray:
    """The ``facets`` (sorted) whose corners all lie between the planes z0 and z1 (mm)."""
    z = facet_corners(mesh, facets)[..., 2]
    lo, hi = min(z0, z1), max(z0, z1)
    tol = 1e-9 * max(hi, 1.0)
    keep = np.all((z > lo - tol) & (z < hi + tol), axis=1)
    return np.sort(facets[keep]).astype(np.int32)


def support_conditions(support: Support, plate: PlateMesh, V: dolfinx.fem.FunctionSpace
                       ) -> list[dolfinx.fem.DirichletBC]:
    """The Dirichlet conditions of ``support`` (the kinds of :class:`~hydrofold.scene.
    Support`) on the displacement space ``V`` of ``plate``."""
    points, others = _support_parts(support, plate, V)
    return points + others


def _support_parts(support: Support, plate: PlateMesh, V: dolfinx.fem.FunctionSpace
                   ) -> tuple[list[dolfinx.fem.DirichletBC], list[dolfinx.fem.DirichletBC]]:
    """The conditions of ``support`` in two parts: the points that remove rigid motions
    only (no reaction to a self-equilibrated load), and the rest (faces, held points)."""
    geometry = plate.geometry
    top = geometry.thickness
    z = support.z if support.z is not None else geometry.interfaces()[1]
    cx, cy = support.centre
    arm = support.arm
    others = []
    if support.kind == "rigid":
        points = rigid_support(V, (cx, cy, z), arm)
    elif support.kind == "mirror":
        z = support.z if support.z is not None else 0.0
        points = (point_constraints(V, (cx, cy, z), (0, 1, 2))
                  + point_constraints(V, (cx, cy, top), (0,))
                  + point_constraints(V, (cx, cy + arm, z), (0, 2)))
    elif support.kind == "midplanes":
        points = (point_constraints(V, (cx, cy, z), (0, 1, 2))
                  + point_constraints(V, (cx, cy, top), (0, 1))
                  + point_constraints(V, (cx + arm, cy, z), (1,)))
    elif support.kind == "symmetry":
        fdim = V.mesh.topology.dim - 1
        for face in support.faces:
            component = SYMMETRY_FACES[face]
            dofs = dolfinx.fem.locate_dofs_topological(V.sub(component), fdim,
                                                       plate.facets(face))
            others.append(dolfinx.fem.dirichletbc(np.float64(0.0), dofs, V.sub(component)))
        points = point_constraints(V, (cx, cy, z), (2,))
    elif support.kind == "clamp":
        points = []
        others = [clamp(V, plate.facets(face)) for face in support.faces]
    else:
        raise ValueError(f"support kind {support.kind!r} is not one of rigid, mirror, "
                         "midplanes, symmetry, clamp")
    return points, others + held_points(support, V)


def held_points(support: Support, V: dolfinx.fem.FunctionSpace) -> list[dolfinx.fem.DirichletBC]:
    """u_z = 0 at the nodes nearest the support's held points (at z = 0)."""
    bcs = []
    for x, y in support.held:
        bcs += point_constraints(V, (x, y, 0.0), (2,))
    return bcs
