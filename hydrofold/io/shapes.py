"""The folded shape as a triangle surface (STL, PLY): the deformed plate's boundary.

:func:`gather_surface` collects the whole mesh on rank 0 (every owned hexahedron by the global
numbers of its corner nodes, and each node's position and displacement), :func:`boundary_triangles`
finds the faces that belong to one cell only (the outer surface: top, bottom, outline and hole
walls), turns each outward and splits it into two triangles, and :func:`write_surface` writes
the surface in the deformed configuration x + u (mm) with meshio. The surface is closed and
consistently oriented (every edge is shared by two triangles, traversed once in each
direction), so it encloses the deformed mesh's volume: exactly the trilinear cells' where
their faces stay plane, the cells' with faces split as on the surface always. The surface
functions need NumPy only; dolfinx is imported by the gathering ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydrofold.io import atomic

if TYPE_CHECKING:
    import dolfinx

#: The six faces of a hexahedron in dolfinx's (tensor-product) corner numbering, each as its
#: corners in cyclic order round the face (basix's facets [a, b, c, d] are a, b, d, c).
HEX_FACES = np.array([[0, 1, 3, 2], [0, 1, 5, 4], [0, 2, 6, 4],
                      [1, 3, 7, 5], [2, 3, 7, 6], [4, 5, 7, 6]])

#: The four faces of a tetrahedron (the thin solid drawing the plate model), corner triples.
TET_FACES = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
#: Corners per cell of the meshes a surface is exported from.
CORNERS = {"hexahedron": 8, "tetrahedron": 4}


@dataclass(frozen=True)
class Surface:
    """A triangle surface: ``points`` (n × 3, mm) and ``triangles`` (m × 3 indices into
    them, counter-clockwise seen from outside: the normals point out)."""

    points: np.ndarray
    triangles: np.ndarray


@dataclass(frozen=True)
class GatheredMesh:
    """A hexahedral (or tetrahedral) mesh on one rank: ``cells`` (c × 8 or c × 4 node
    indices, dolfinx's corner numbering), the nodes' reference positions ``x`` and
    displacements ``u`` (n × 3, mm)."""

    cells: np.ndarray
    x: np.ndarray
    u: np.ndarray


def _vertex_displacement(u: dolfinx.fem.Function) -> np.ndarray:
    """u at the mesh's geometry nodes (local numbering, n × 3, mm): its P1 interpolant."""
    import dolfinx

    mesh = u.function_space.mesh
    V1 = dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (3,)))
    u1 = dolfinx.fem.Function(V1)
    u1.interpolate(u)
    # the first nodes of a cell are its corners
    corners = mesh.geometry.dofmap[:, :CORNERS[mesh.topology.cell_type.name]]
    node_dof = np.zeros(len(mesh.geometry.x), dtype=np.int64)
    node_dof[corners.ravel()] = V1.dofmap.list.ravel()
    return u1.x.array.reshape(-1, 3)[node_dof]


def gather_mesh(u: dolfinx.fem.Function) -> GatheredMesh | None:
    """The whole hexahedral (or tetrahedral) mesh and the displacement ``u`` at its corners
    on rank 0 (nodes merged across ranks by their global input numbers), None elsewhere.
    Collective."""
    mesh = u.function_space.mesh
    kind = mesh.topology.cell_type.name
    if kind not in CORNERS:
        raise ValueError(f"a surface export needs hexahedra or tetrahedra, not {kind}")
    owned = mesh.topology.index_map(mesh.topology.dim).size_local
    ids = np.asarray(mesh.geometry.input_global_indices, dtype=np.int64)
    local = (ids[mesh.geometry.dofmap[:owned, :CORNERS[kind]]], ids, mesh.geometry.x,
             _vertex_displacement(u))
    parts = mesh.comm.gather(local, root=0)
    if mesh.comm.rank != 0:
        return None
    cells = np.concatenate([p[0] for p in parts])
    ids = np.concatenate([p[1] for p in parts])
    unique, first = np.unique(ids, return_index=True)
    x = np.concatenate([p[2] for p in parts])[first]
    displacement = np.concatenate([p[3] for p in parts])[first]
    return GatheredMesh(np.searchsorted(unique, cells), x, displacement)


def outward_faces(cells: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The faces of each hexahedron (c × 8: 6c × 4 node indices in cyclic order) or
    tetrahedron (c × 4: 4c × 3) of ``cells``, turned outward (their normal points away from
    their cell's centre in the configuration ``x``) and starting at their lowest node
    number, so a face shared by two cells is the same polygon from both, turned the other
    way."""
    local = HEX_FACES if cells.shape[1] == 8 else TET_FACES
    corners = local.shape[1]
    faces = cells[:, local].reshape(-1, corners)
    p = x[faces]
    normal = np.cross(p[:, 2] - p[:, 0], p[:, -1] - p[:, 1])
    away = p.mean(axis=1) - np.repeat(x[cells].mean(axis=1), len(local), axis=0)
    inward = np.einsum("ij,ij->i", normal, away) < 0
    faces[inward] = faces[inward][:, ::-1]
    first = np.argmin(faces, axis=1)
    return np.take_along_axis(faces, (first[:, None] + np.arange(corners)) % corners, axis=1)


def boundary_faces(cells: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The outward faces (:func:`outward_faces`) of ``cells`` that belong to one cell only:
    the mesh's outer surface (quadrilaterals of hexahedra, triangles of tetrahedra)."""
    faces = outward_faces(cells, x)
    _, inverse, counts = np.unique(np.sort(faces, axis=1), axis=0, return_inverse=True,
                                   return_counts=True)
    return faces[counts[inverse.ravel()] == 1]


def split_quads(quads: np.ndarray) -> np.ndarray:
    """Quadrilaterals (q × 4, cyclic) as 2q triangles, split along the diagonal from their
    first corner; the triangles keep the quadrilaterals' orientation."""
    return np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])


def boundary_triangles(cells: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The outer surface of hexahedra (c × 8) or tetrahedra (c × 4) ``cells`` as outward
    triangles."""
    faces = boundary_faces(cells, x)
    return split_quads(faces) if faces.shape[1] == 4 else faces


def deformed_surface(mesh: GatheredMesh) -> Surface:
    """The boundary of ``mesh`` in the deformed configuration x + u (mm), oriented on the
    reference one, keeping only the nodes on it."""
    triangles = boundary_triangles(mesh.cells, mesh.x)
    used, compact = np.unique(triangles, return_inverse=True)
    return Surface((mesh.x + mesh.u)[used], compact.reshape(triangles.shape))


def gather_surface(u: dolfinx.fem.Function) -> Surface | None:
    """The deformed plate's boundary surface on rank 0, None elsewhere. Collective."""
    mesh = gather_mesh(u)
    return None if mesh is None else deformed_surface(mesh)


def write_surface(path: Path, surface: Surface, fmt: str) -> None:
    """Write ``surface`` to ``path`` atomically as a binary ``fmt`` file (meshio's
    ``stl`` or ``ply``: :data:`hydrofold.scene.EXPORT_FORMATS`); coordinates in mm, which
    STL stores as 32-bit floats."""
    import meshio

    triangles = surface.triangles.astype(np.int32)  # PLY has no 64-bit integers
    mesh = meshio.Mesh(surface.points, [("triangle", triangles)])
    atomic.write_with(path, lambda tmp: meshio.write(tmp, mesh, file_format=fmt, binary=True))
