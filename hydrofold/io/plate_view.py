"""The plate model's state drawn as the thin solid it stands for.

A :class:`~hydrofold.plate.PlateSolid` knows its mid-surface only; the outputs of a run
(tracked points, folds, measures, snapshots, animation, exported shapes, fields, the
self-contact check) read the displacement of a solid. :class:`ThinSolid` is that solid: a
tetrahedral mesh of the flat stack (the mid-surface's P2 nodes at the heights of the
layers' faces, each P2 triangle split in four, each prism in three tetrahedra) with the
Kirchhoff–Love displacement of its nodes, x = φ + ζ n (φ the deformed mid-surface, n its
unit normal, ζ the height above the mid-surface), renewed from the plate's state by
:meth:`ThinSolid.update`. It has the ``mesh``, ``V`` and ``u`` of a solid. Lengths mm.
"""

from __future__ import annotations

import basix.ufl
import dolfinx
import numpy as np
from petsc4py import PETSc
from scipy.spatial import cKDTree

from hydrofold import compat
from hydrofold.model import owned_node
from hydrofold.plate import PlateSolid, unit_normal

#: The least thickness (a fraction of the stack's) a varying stack is drawn with: a
#: lenticular disc is 0 thick at its edge, where the view's cells would be flat.
MIN_DRAWN_SCALE = 0.02
#: The four triangles of a P2 triangle by its nodes (basix: vertices 0-2, then the
#: midpoints of the edges 1-2, 0-2, 0-1).
P2_SUBTRIANGLES = np.array([[0, 5, 4], [5, 1, 3], [4, 3, 2], [5, 3, 4]])


class ThinSolid:
    """The plate ``solid`` as a thin solid of the stack's faces at ``levels`` (mm, bottom
    to top; the mid-surface at their middle), scaled about the middle by the plate's
    thickness profile where it has one (at least :data:`MIN_DRAWN_SCALE`)."""

    def __init__(self, solid: PlateSolid, levels: list[float]) -> None:
        self.solid = solid
        comm = solid.mesh.comm
        self.V2, self._dofs = solid.W.sub(0).collapse()
        self.u2 = dolfinx.fem.Function(self.V2)
        self.normal = dolfinx.fem.Function(self.V2)
        self._normal = dolfinx.fem.Expression(unit_normal(self.u2),
                                              compat.interpolation_points(self.V2))
        index_map = self.V2.dofmap.index_map
        self._owned = index_map.size_local
        #: The owned cells' P2 nodes (local), and how many owned cells of any rank hold
        #: each node (the mean normal's divisor).
        self._cells = np.arange(solid.mesh.topology.index_map(2).size_local, dtype=np.int32)
        self._cell_nodes = self.V2.dofmap.list[self._cells]
        self._sharing = self._summed_over_cells(np.ones((*self._cell_nodes.shape, 3)))
        levels = np.asarray(levels, dtype=float)
        n_levels = len(levels)
        # Nodes: P2 node g at level k is g * n_levels + k, so each rank gives the
        # coordinates of its own P2 nodes' columns, in the order of their global numbers.
        X = self.V2.tabulate_dof_coordinates()[:self._owned, :2]
        heights = np.tile(levels, len(X))
        if solid.thickness_profile is not None:  # every level scaled about the middle
            middle = 0.5 * (levels[0] + levels[-1])
            scale = solid.thickness_profile.scale(X[:, 0], X[:, 1])
            heights = middle + np.repeat(np.maximum(scale, MIN_DRAWN_SCALE), n_levels) * (
                heights - middle)
        x = np.column_stack([np.repeat(X, n_levels, axis=0), heights])
        cells2 = self.V2.dofmap.list[:solid.mesh.topology.index_map(2).size_local]
        global_nodes = index_map.local_to_global(cells2.ravel()).reshape(cells2.shape)
        tetrahedra = _extruded_tetrahedra(global_nodes[:, P2_SUBTRIANGLES].reshape(-1, 3),
                                          n_levels)
        element = basix.ufl.element("Lagrange", "tetrahedron", 1, shape=(3,))
        self.mesh = dolfinx.mesh.create_mesh(comm, cells=tetrahedra, x=x, e=element)
        self.V = dolfinx.fem.functionspace(self.mesh, ("Lagrange", 1, (3,)))
        self.u = dolfinx.fem.Function(self.V, name="displacement")
        # Each node of the view: its P2 node (global number) and height above the middle.
        everywhere = np.concatenate(comm.allgather(X))
        points = self.V.tabulate_dof_coordinates()
        _, self._node = cKDTree(everywhere).query(points[:, :2])
        self._zeta = points[:, 2] - 0.5 * (levels[0] + levels[-1])
        self.update()

    def update(self) -> None:
        """The view's displacement from the plate's current state (collective)."""
        self.u2.x.array[:] = self.solid.u.x.array[self._dofs]
        self.normal.x.array[:] = self._mean_normal()
        comm = self.mesh.comm
        owned = slice(0, 3 * self._owned)
        u = np.concatenate(comm.allgather(self.u2.x.array[owned])).reshape(-1, 3)
        n = np.concatenate(comm.allgather(self.normal.x.array[owned])).reshape(-1, 3)
        tilt = n[self._node] - np.array([0.0, 0.0, 1.0])
        self.u.x.array[:] = (u[self._node] + self._zeta[:, None] * tilt).ravel()

    def _summed_over_cells(self, values: np.ndarray) -> np.ndarray:
        """Per P2 node (local, ghosts included), the sum over the owned cells of every rank
        of the cells' ``values`` (cells × their nodes × 3) at it (collective)."""
        total = dolfinx.fem.Function(self.V2)
        array = total.x.array.reshape(-1, 3)
        np.add.at(array, self._cell_nodes.ravel(), values.reshape(-1, 3))
        total.x.scatter_reverse(dolfinx.la.InsertMode.add)
        total.x.scatter_forward()
        return total.x.array.reshape(-1, 3).copy()

    def _mean_normal(self) -> np.ndarray:
        """The unit normal at each P2 node: the mean of its cells' normals there, renormed
        (n from the P2 field's gradient jumps between cells; a mean is the same choice for
        mirror-image nodes, where interpolation takes any one cell's)."""
        values = self._normal.eval(self.solid.mesh, self._cells)
        mean = self._summed_over_cells(values) / self._sharing
        return (mean / np.linalg.norm(mean, axis=1, keepdims=True)).ravel()

    def dofs(self, xy) -> np.ndarray | None:
        """The local indices, among the plate's unknowns, of the displacement (x, y, z) of
        the mid-surface node nearest ``xy``; None where another rank owns it (collective)."""
        _, i = owned_node(self.V2, (*xy, 0.0))
        return None if i is None else self._dofs[3 * i: 3 * i + 3]

    def point_force(self, xy, value) -> PETSc.Vec:
        """A vector of the plate's unknowns: the force ``value`` (3, in the solver's scaled
        units) at the mid-surface node nearest ``xy``, nothing else (collective)."""
        dofs = self.dofs(xy)
        force = self.solid.u.x.petsc_vec.duplicate()
        with force.localForm() as local:
            local.set(0.0)
            if dofs is not None:  # owned by this rank
                local.array[dofs] = value
        return force

    def mode(self, vector) -> dolfinx.fem.Function:
        """A vector of the plate's unknowns (a critical mode) as a displacement of the view:
        its mid-surface part, the same at every height (collective)."""
        phi = dolfinx.fem.Function(self.solid.W)
        vector.copy(phi.x.petsc_vec)
        phi.x.scatter_forward()
        values = phi.x.array[self._dofs][:3 * self._owned]
        every = np.concatenate(self.mesh.comm.allgather(values)).reshape(-1, 3)
        shape = dolfinx.fem.Function(self.V, name="mode")
        shape.x.array[:] = every[self._node].ravel()
        return shape


def _extruded_tetrahedra(triangles: np.ndarray, n_levels: int) -> np.ndarray:
    """The tetrahedra (global node numbers) of the prisms over ``triangles`` (global P2 node
    numbers) between consecutive levels: each prism split by its vertices' order (the
    smallest number first), so neighbouring prisms split their shared face alike."""
    triangles = np.sort(triangles, axis=1)
    tets = []
    for k in range(n_levels - 1):
        a, b, c = (triangles[:, i] * n_levels + k for i in range(3))
        tets += [np.column_stack([a, b, c, c + 1]),
                 np.column_stack([a, b, b + 1, c + 1]),
                 np.column_stack([a, a + 1, b + 1, c + 1])]
    return np.concatenate(tets).astype(np.int64)


def curvature_field(body) -> dolfinx.fem.Function:
    """The displacement whose flat (z = 0) reference nodes the centre-curvature fit reads
    (:func:`~hydrofold.bilayer.measure.curvature_at_centre`): the bottom face of a solid or
    of a plate's :class:`ThinSolid`, or the plate's mid-surface where its thickness varies
    (a lens's bottom face is not flat)."""
    if isinstance(body, ThinSolid) and body.solid.thickness_profile is not None:
        return body.u2
    return body.u
