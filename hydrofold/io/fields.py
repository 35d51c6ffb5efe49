"""Fields for ParaView (VTX/ADIOS2): displacement, swelling ratio J and von Mises stress."""

from __future__ import annotations

from pathlib import Path

import dolfinx
import numpy as np
import ufl

from hydrofold import compat
from hydrofold.model import SwellingSolid


class FieldWriter:
    """Two VTX series in ``out``: displacement.bp (P2/Q2) and cells.bp (DG0: J, von Mises;
    not with ``cells = False``)."""

    def __init__(self, solid: SwellingSolid, out: Path, cells: bool = True) -> None:
        mesh = solid.mesh
        self.solid = solid
        self.displacement = dolfinx.io.VTXWriter(mesh.comm, str(out / "displacement.bp"),
                                                 [solid.u], engine="BP4")
        self.cells = None
        if not cells:  # the displacement only (a view of the plate model has no stresses)
            return
        Q = dolfinx.fem.functionspace(mesh, ("DG", 0))
        self.J = dolfinx.fem.Function(Q, name="swelling_ratio")
        self.vm = dolfinx.fem.Function(Q, name="von_mises_MPa")
        self.region = dolfinx.fem.Function(Q, name="region")
        points = compat.interpolation_points(Q)
        self._expressions = []
        tags = solid.dx.subdomain_data()
        tdim = mesh.topology.dim
        cell_map = mesh.topology.index_map(tdim)
        n_cells = cell_map.size_local + cell_map.num_ghosts
        all_cells = np.arange(n_cells, dtype=np.int32)
        for i, (name, region_tags) in enumerate(solid.regions.items()):
            cells = (all_cells if tags is None
                     else tags.indices[np.isin(tags.values, region_tags)]).astype(np.int32)
            sigma = solid.cauchy_stress(name)
            dev = sigma - ufl.tr(sigma) / 3 * ufl.Identity(3)
            vm = dolfinx.fem.Expression(ufl.sqrt(1.5 * ufl.inner(dev, dev)), points)
            J = dolfinx.fem.Expression(
                solid.swelling_ratio(name) if name in solid.gel_constants
                else ufl.det(solid.deformation_gradient()), points)
            self._expressions.append((cells, vm, J))
            self.region.x.array[Q.dofmap.list[cells].ravel()] = i
        self.cells = dolfinx.io.VTXWriter(mesh.comm, str(out / "cells.bp"),
                                          [self.J, self.vm, self.region], engine="BP4")
        self._Q = Q

    def _update(self) -> None:
        dofmap = self._Q.dofmap.list
        for cells, vm, J in self._expressions:
            if len(cells) == 0:
                continue
            self.vm.x.array[dofmap[cells].ravel()] = vm.eval(self.solid.mesh, cells).ravel()
            self.J.x.array[dofmap[cells].ravel()] = J.eval(self.solid.mesh, cells).ravel()

    def write(self, mu: float) -> None:
        """Append the current state; the series 'time' is mu."""
        self.displacement.write(mu)
        if self.cells is not None:
            self._update()
            self.cells.write(mu)

    def close(self) -> None:
        self.displacement.close()
        if self.cells is not None:
            self.cells.close()
