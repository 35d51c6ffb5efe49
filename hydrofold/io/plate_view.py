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

#: The four triangles of a P2 triangle by its nodes (basix: vertices 0-2, then the
#: midpoints of the edges 1-2, 0-2, 0-1).
P2_SUBTRIANGLES = np.array([[0, 5, 4], [5, 1, 3], [4, 3, 2], [5, 3, 4]])


class ThinSolid:
    """The plate ``solid`` as a thin solid of the stack's faces at ``levels`` (mm, bottom
    to top; the mid-surface at their middle)."""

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
        levels = np.asarray(levels, dtype=float)
        n_levels = len(levels)
        # Nodes: P2 node g at level k is g * n_levels + k, so each rank gives the
        # coordinates of its own P2 nodes' columns, in the order of their global numbers.
        X = self.V2.tabulate_dof_coordinates()[:self._owned, :2]
        x = np.column_stack([np.repeat(X, n_levels, axis=0),
                             np.tile(levels, len(X))])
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
        self.normal.interpolate(self._normal)
        comm = self.mesh.comm
        owned = slice(0, 3 * self._owned)
        u = np.concatenate(comm.allgather(self.u2.x.array[owned])).reshape(-1, 3)
        n = np.concatenate(comm.allgather(self.normal.x.array[owned])).reshape(-1, 3)
        tilt = n[self._node] - np.array([0.0, 0.0, 1.0])
        self.u.x.array[:] = (u[self._node] + self._zeta[:, None] * tilt).ravel()

    def point_force(self, xy, value) -> PETSc.Vec:
        """A vector of the plate's unknowns: the force ``value`` (3, in the solver's scaled
        units) at the mid-surface node nearest ``xy``, nothing else (collective)."""
        _, i = owned_node(self.V2, (*xy, 0.0))
        force = self.solid.u.x.petsc_vec.duplicate()
        with force.localForm() as local:
            local.set(0.0)
            if i is not None:  # owned by this rank
                local.array[self._dofs[3 * i: 3 * i + 3]] = value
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

