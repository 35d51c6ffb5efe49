"""Self-penetration of the deformed plate: the model has no contact, so a plate that folds
or rolls far enough passes through itself; this finds the states where it does.

**Surface.** The plate's whole boundary (bottom, top, the outline's and the holes' sides):
every boundary facet of the hexahedral mesh, a quadrilateral, split into two triangles along
its diagonal, at its vertices' deformed positions (the displacement interpolated to the
vertices, as for the pictures). The boundary rather than the mid-surface or the gel/film
interface sheet, because

* it sees the first overlap: two parts of the plate overlap exactly when their boundaries
  cross, while their mid-surfaces (or interfaces) only cross once the overlap is a whole
  thickness deep;
* it sees overlaps that a single sheet never shows: a strip folded past 180° about a line
  of its mid-surface (the two halves of the sheet meet only at the hinge line) or rolled
  into a spiral tighter than its thickness (the sheet's turns nest without crossing; the
  boundary's end walls cut through the neighbouring turn);
* it is a closed surface, so two triangles that share no vertex cannot touch unless the
  material has come together.

Its cost, about three times the triangles of one sheet, is small (below).

**Test.** Two triangles *cross* when an edge of one passes through the inside of the
other (the intersection of two triangles in general position is a segment whose ends lie
on their edges); each edge–triangle test is by the signs of four orientation determinants
(no division), strict, so triangles that only touch, or lie in one plane, do not count (a
state of a run is never exactly degenerate). Triangles sharing a vertex are neighbours on
the surface and are not compared. Broad phase: a k-d tree (scipy) of the triangles'
centroids gives the pairs closer than twice the largest centroid-to-corner distance, kept
if their bounding boxes overlap and they share no vertex; the edge tests then run on those
pairs, vectorised.

**Limits.** The surface is piecewise flat between the vertices: the Q2 displacement's bulge
within a cell is not seen, so an overlap shallower than it may be missed, and a surface
creased within one cell (neighbouring triangles crossing) is not detected. A quarter or half
model (``[support] kind = "symmetry"``) is checked as meshed: an overlap with its mirror
images is not seen.

**Time** (``benchmarks/contact_cost.py``, 2026-12-18, the 2-core machine busy with another
simulation, load 3–4): a 10 × 10 × 0.2 mm plate on a 0.08 mm grid, one cell per layer
(47 628 vertices; 32 252 on the boundary, 64 500 triangles), flat, rolled into a tube or
into an overlapping spiral: :meth:`BoundarySurface.self_contact` takes 0.21–0.33 s per state
serially (:func:`crossing_pairs` about 0.2 s of it: the k-d tree and box filter 0.14 s, the
edge tests 0.06 s) and 0.42–0.86 s on 2 ranks (the test runs on rank 0 while the other rank
waits in the broadcast, still taking a core).

**Parallel.** Each rank sends its owned boundary facets (global node numbers, reference and
deformed corner positions) to rank 0, which runs the test and broadcasts the answer.
Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

if TYPE_CHECKING:  # the triangle test needs NumPy and SciPy only; the mesh part dolfinx
    import dolfinx

#: Corner pairs (i, j) of the edges of a triangle (i → j).
_EDGES = ((0, 1), (1, 2), (2, 0))
#: Orientation volumes below this times the cube of a pair's extent count as zero (round-off
#: of coplanar triangles is about 1e-14 of it; a crossing this shallow is no overlap).
TOLERANCE = 1e-10


@dataclass(frozen=True)
class SelfContact:
    """A state whose boundary passes through itself: how many triangle pairs cross, and the
    reference positions (mm, the flat plate) of the centroids of one crossing pair."""

    crossing_pairs: int
    where_mm: tuple[tuple[float, float, float], tuple[float, float, float]]

    def describe(self) -> str:
        """E.g. ``12 crossing triangle pairs, one near (4.75, 0.25, 0.2) and (-4.5, 0.25, 0)
        mm of the flat plate``."""
        a, b = (", ".join(f"{v:.3g}" for v in p) for p in self.where_mm)
        return (f"{self.crossing_pairs} crossing triangle pair"
                f"{'s' if self.crossing_pairs != 1 else ''}, one near ({a}) and ({b}) mm "
                "of the flat plate")


# -- the geometric test (NumPy and SciPy only) ------------------------------------------------
def quads_to_triangles(quads: np.ndarray) -> np.ndarray:
    """Triangles (n, 3) of quadrilaterals (m, 4) in DOLFINx's vertex order (corner 3 opposite
    corner 0): two per quadrilateral, split along the diagonal 0–3."""
    quads = np.asarray(quads)
    return np.concatenate([quads[:, [0, 1, 3]], quads[:, [0, 3, 2]]])


def orientation(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Six times the signed volume of the tetrahedra (a, b, c, d) (arrays (..., 3) of points,
    mm³): positive when d lies on the side of the plane a, b, c that its normal
    (b−a)×(c−a) points to."""
    u, v, w = b - a, c - a, d - a
    return (u[..., 0] * (v[..., 1] * w[..., 2] - v[..., 2] * w[..., 1])
            + u[..., 1] * (v[..., 2] * w[..., 0] - v[..., 0] * w[..., 2])
            + u[..., 2] * (v[..., 0] * w[..., 1] - v[..., 1] * w[..., 0]))


def _signs(volumes: np.ndarray, tolerance: np.ndarray) -> np.ndarray:
    """-1, 0 or +1 per volume, 0 within ``tolerance`` (broadcast over the last axes)."""
    return np.where(volumes > tolerance, 1, np.where(volumes < -tolerance, -1, 0))


def _edges_through(corners_a: np.ndarray, corners_b: np.ndarray, side_of_b: np.ndarray,
                   tolerance: np.ndarray) -> np.ndarray:
    """Whether an edge of triangle a passes through the inside of triangle b, per pair
    (corners (n, 3, 3): pair, corner, coordinate; ``side_of_b`` (n, 3): the signs of a's
    corners against b's plane); strict: touching does not count."""
    found = np.zeros(len(corners_a), dtype=bool)
    b0, b1, b2 = corners_b[:, 0], corners_b[:, 1], corners_b[:, 2]
    for i, j in _EDGES:
        ends_apart = side_of_b[:, i] * side_of_b[:, j] < 0
        p, q = corners_a[ends_apart, i], corners_a[ends_apart, j]
        t = tolerance[ends_apart]
        around = _signs(np.stack([orientation(p, q, b0[ends_apart], b1[ends_apart]),
                                  orientation(p, q, b1[ends_apart], b2[ends_apart]),
                                  orientation(p, q, b2[ends_apart], b0[ends_apart])]), t)
        inside = np.all(around > 0, axis=0) | np.all(around < 0, axis=0)
        found[np.flatnonzero(ends_apart)[inside]] = True
    return found


def triangles_cross(corners_a: np.ndarray, corners_b: np.ndarray) -> np.ndarray:
    """Whether triangles a and b cross, per pair (corners (n, 3, 3): pair, corner,
    coordinate, mm): an edge of one passes through the inside of the other. Volumes within
    :data:`TOLERANCE` times the cube of the pair's extent count as zero, so touching and
    coplanar triangles (of a flat face, or of a strip of a cylinder along its axis) do not
    cross."""
    low = np.minimum(_corner_min(corners_a), _corner_min(corners_b))
    high = np.maximum(_corner_max(corners_a), _corner_max(corners_b))
    extent = np.maximum(np.maximum(high[:, 0] - low[:, 0], high[:, 1] - low[:, 1]),
                        high[:, 2] - low[:, 2])
    tolerance = TOLERANCE * extent**3
    a0, a1, a2 = (corners_a[:, k][:, None, :] for k in range(3))
    b0, b1, b2 = (corners_b[:, k][:, None, :] for k in range(3))
    side_of_a = _signs(orientation(a0, a1, a2, corners_b), tolerance[:, None])
    side_of_b = _signs(orientation(b0, b1, b2, corners_a), tolerance[:, None])
    # a triangle wholly on one side of the other's plane cannot cross it
    straddle = ((np.abs(side_of_a[:, 0] + side_of_a[:, 1] + side_of_a[:, 2]) < 3)
                & (np.abs(side_of_b[:, 0] + side_of_b[:, 1] + side_of_b[:, 2]) < 3))
    crossing = np.zeros(len(corners_a), dtype=bool)
    k = np.flatnonzero(straddle)
    crossing[k] = (_edges_through(corners_a[k], corners_b[k], side_of_b[k], tolerance[k])
                   | _edges_through(corners_b[k], corners_a[k], side_of_a[k], tolerance[k]))
    return crossing


def candidate_pairs(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Pairs (k, 2) of triangles (indices into ``triangles``, rows of ``points`` indices)
    that share no vertex and whose bounding boxes overlap: the broad phase."""
    corners = points[triangles]
    centroids = (corners[:, 0] + corners[:, 1] + corners[:, 2]) / 3.0
    reach = np.sqrt(max(float(np.max(np.sum((corners[:, k] - centroids) ** 2, axis=1)))
                        for k in range(3)))
    pairs = cKDTree(centroids).query_pairs(2.0 * reach * (1 + 1e-9), output_type="ndarray")
    if len(pairs) == 0:
        return pairs.reshape(0, 2)
    low, high = _corner_min(corners).T.copy(), _corner_max(corners).T.copy()  # (3, m)
    i, j = pairs[:, 0], pairs[:, 1]
    boxes_overlap = np.ones(len(pairs), dtype=bool)
    for axis in range(3):  # one contiguous column at a time: 3x faster than (k, 3) arrays
        boxes_overlap &= (low[axis][i] <= high[axis][j]) & (low[axis][j] <= high[axis][i])
    pairs = pairs[boxes_overlap]
    return pairs[~_share_a_vertex(triangles, pairs)]


def _corner_min(corners: np.ndarray) -> np.ndarray:
    """The lower corner (n, 3) of each triangle's bounding box (corners (n, 3, 3))."""
    return np.minimum(np.minimum(corners[:, 0], corners[:, 1]), corners[:, 2])


def _corner_max(corners: np.ndarray) -> np.ndarray:
    """The upper corner (n, 3) of each triangle's bounding box (corners (n, 3, 3))."""
    return np.maximum(np.maximum(corners[:, 0], corners[:, 1]), corners[:, 2])


def _share_a_vertex(triangles: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Whether the triangles of each pair (k, 2) have a vertex in common."""
    columns = np.ascontiguousarray(np.asarray(triangles).T)
    of_b = [column[pairs[:, 1]] for column in columns]
    shared = np.zeros(len(pairs), dtype=bool)
    for column in columns:
        of_a = column[pairs[:, 0]]
        for other in of_b:
            shared |= of_a == other
    return shared


def crossing_pairs(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Pairs (k, 2) of triangles sharing no vertex that cross (an edge of one through the
    other): the surface's self-intersections. ``points`` (n, 3) mm, ``triangles`` (m, 3)
    row indices of ``points`` (a vertex shared by triangles must be one row)."""
    points = np.asarray(points, dtype=float)
    triangles = np.asarray(triangles)
    if len(triangles) < 2:
        return np.zeros((0, 2), dtype=int)
    pairs = candidate_pairs(points, triangles)
    a, b = points[triangles[pairs[:, 0]]], points[triangles[pairs[:, 1]]]
    return pairs[triangles_cross(a, b)]


# -- on a dolfinx mesh -----------------------------------------------------------------------
class BoundarySurface:
    """The boundary facets of a plate's hexahedral (or tetrahedral) mesh and what is needed
    to place them at a displacement: built once per mesh, :meth:`self_contact` on every
    state (collective)."""

    def __init__(self, mesh: dolfinx.mesh.Mesh) -> None:
        import dolfinx

        self.comm = mesh.comm
        tdim = mesh.topology.dim
        mesh.topology.create_connectivity(tdim - 1, tdim)
        facets = dolfinx.mesh.exterior_facet_indices(mesh.topology)
        facets = facets[facets < mesh.topology.index_map(tdim - 1).size_local]  # owned
        #: geometry nodes (rows of mesh.geometry.x) of each owned boundary facet (m, 4 or 3)
        self.nodes = dolfinx.mesh.entities_to_geometry(mesh, tdim - 1, facets)
        self.global_nodes = mesh.geometry.input_global_indices[self.nodes]
        self.reference = mesh.geometry.x[self.nodes]
        self.V1 = dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (3,)))
        self.u1 = dolfinx.fem.Function(self.V1)
        self.node_dofs = _geometry_node_dofs(mesh, self.V1)[self.nodes]

    def gather(self, u: dolfinx.fem.Function):
        """(points (n, 3), triangles (m, 3), reference points (n, 3)) of the whole boundary
        displaced by ``u`` (mm) on rank 0, else None. Collective."""
        self.u1.interpolate(u)
        self.u1.x.scatter_forward()
        displacement = self.u1.x.array.reshape(-1, 3)[self.node_dofs]
        parts = self.comm.gather((self.global_nodes, self.reference,
                                  self.reference + displacement), root=0)
        if self.comm.rank != 0:
            return None
        ids = np.concatenate([p[0] for p in parts]).ravel()
        reference = np.concatenate([p[1] for p in parts]).reshape(-1, 3)
        moved = np.concatenate([p[2] for p in parts]).reshape(-1, 3)
        unique, first, faces = np.unique(ids, return_index=True, return_inverse=True)
        faces = faces.reshape(-1, self.nodes.shape[1])  # quadrilaterals, or triangles
        triangles = quads_to_triangles(faces) if faces.shape[1] == 4 else faces
        return moved[first], triangles, reference[first]

    def self_contact(self, u: dolfinx.fem.Function) -> SelfContact | None:
        """Where the boundary displaced by ``u`` passes through itself, None if nowhere; the
        same answer on every rank. Collective."""
        surface = self.gather(u)
        found = None
        if surface is not None:
            points, triangles, reference = surface
            pairs = crossing_pairs(points, triangles)
            if len(pairs):
                where = reference[triangles[pairs[0]]].mean(axis=1)
                found = SelfContact(len(pairs), tuple(tuple(float(v) for v in p)
                                                      for p in where))
        return self.comm.bcast(found, root=0)


def _geometry_node_dofs(mesh: dolfinx.mesh.Mesh, V1: dolfinx.fem.FunctionSpace) -> np.ndarray:
    """The (blocked) dof of the vertex P1 space ``V1`` at each geometry node of a first-order
    mesh: both dofmaps list a cell's vertices in the reference cell's order."""
    if mesh.geometry.cmap.degree != 1:
        raise ValueError("the self-contact check needs a first-order mesh geometry")
    dofs = np.empty(len(mesh.geometry.x), dtype=np.int64)
    dofs[mesh.geometry.dofmap.ravel()] = V1.dofmap.list.ravel()
    return dofs
