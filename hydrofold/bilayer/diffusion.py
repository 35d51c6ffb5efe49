"""Water uptake of the PEGDA parts of a layered plate: transient diffusion in dolfinx.

One-way coupling, as in the second paper: the water concentration C (mol/L) does not depend on
the deformation; it feeds the eigenstretch λs = (1 + ΩC)^(1/3) of the PEGDA. Unlike the 1D
model, the PEGDA may vary in thickness across the plate (grayscale-printed layers, geometry
``regions``), so regions with thin PEGDA saturate first.

∂C/∂t = D ΔC in the cells of the ``active`` material, C = C0 on the named wet faces (their
facets on active cells) from t = 0, no flux elsewhere (the PPGDMA takes no water). Implicit
Euler on graded time steps (the uptake is fast at first), Q2 like the
displacement. The dofs outside the active material are held at C = 0 (a Dirichlet
condition), so the system stays regular without a submesh.
"""

from __future__ import annotations

from collections.abc import Sequence

import dolfinx
import dolfinx.fem.petsc
import dolfinx.la
import numpy as np
import ufl
from petsc4py import PETSc

from hydrofold import compat
from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
from hydrofold.bilayer.layers import ACTIVE
from hydrofold.mesh import PlateMesh
from hydrofold.solver.snes import set_options


class WaterUptake:
    """Concentration field C(t) (mol/L) on ``plate``; :meth:`advance_to` steps it in time."""

    def __init__(self, plate: PlateMesh, material: BilayerMaterial = TABLE1,
                 active: str = ACTIVE, wet_faces: Sequence[str] = ("top",), degree: int = 2,
                 prefix: str = "hydrofold_water_") -> None:
        if active not in plate.materials:
            raise ValueError(f"no cells of material {active!r}; materials are "
                             f"{sorted(plate.materials)}")
        mesh = plate.mesh
        self.material = material
        self.V = dolfinx.fem.functionspace(mesh, ("Lagrange", degree))
        self.C = dolfinx.fem.Function(self.V, name="water_concentration")
        self._C_old = dolfinx.fem.Function(self.V)
        self.time = 0.0
        active_tags = tuple(plate.materials[active])
        dx = ufl.Measure("dx", domain=mesh, subdomain_data=plate.cell_tags,
                         metadata={"quadrature_degree": 2 * degree})
        self._dt = dolfinx.fem.Constant(mesh, 1.0)
        D = dolfinx.fem.Constant(mesh, material.D)
        u, v = ufl.TrialFunction(self.V), ufl.TestFunction(self.V)
        a = (u * v + self._dt * D * ufl.inner(ufl.grad(u), ufl.grad(v))) * dx(active_tags)
        L = self._C_old * v * dx(active_tags)
        other_tags = tuple(t for name, tags in plate.materials.items() if name != active
                           for t in tags)
        if other_tags:  # zero, but it puts the dry dofs' diagonal into the sparsity pattern
            a += dolfinx.fem.Constant(mesh, 0.0) * u * v * dx(other_tags)
        self._a, self._L = dolfinx.fem.form(a), dolfinx.fem.form(L)
        wet = self._wet_dofs(plate, active_tags, wet_faces)
        C0 = dolfinx.fem.Constant(mesh, material.C0)
        dry = self._dofs_outside(plate, active_tags)
        self.bcs = [dolfinx.fem.dirichletbc(C0, wet, self.V),
                    dolfinx.fem.dirichletbc(dolfinx.fem.Constant(mesh, 0.0), dry, self.V)]
        self._A = dolfinx.fem.petsc.create_matrix(self._a)
        self._b = compat.create_vector(self._L)
        set_options(prefix, {"ksp_type": "preonly", "pc_type": "lu",
                             "pc_factor_mat_solver_type": "mumps"})
        self.ksp = PETSc.KSP().create(mesh.comm)
        self.ksp.setOptionsPrefix(prefix)
        self.ksp.setFromOptions()
        self._active_volume = mesh.comm.allreduce(dolfinx.fem.assemble_scalar(
            dolfinx.fem.form(dolfinx.fem.Constant(mesh, 1.0) * dx(active_tags))))
        self._mean_form = dolfinx.fem.form(self.C * dx(active_tags))

    def _dofs_outside(self, plate: PlateMesh, active_tags) -> np.ndarray:
        """Dofs of no active cell on any rank (local indices, ghosts included).

        A dof on a partition boundary may touch active cells on one rank only, so the
        "touches an active cell" mark is summed over the ranks sharing the dof before the
        dry ones are chosen: every rank then holds the same dofs dry."""
        cell_dofs = self.V.dofmap.list
        active = np.isin(plate.cell_tags.values, active_tags)
        touches_active = dolfinx.fem.Function(self.V)
        touches_active.x.array[np.unique(cell_dofs[plate.cell_tags.indices[active]])] = 1.0
        touches_active.x.scatter_reverse(dolfinx.la.InsertMode.add)
        touches_active.x.scatter_forward()
        tagged = np.unique(cell_dofs[plate.cell_tags.indices])
        return tagged[touches_active.x.array[tagged] == 0.0].astype(np.int32)

    def _wet_dofs(self, plate: PlateMesh, active_tags, wet_faces) -> np.ndarray:
        mesh = plate.mesh
        tdim = mesh.topology.dim
        mesh.topology.create_connectivity(tdim - 1, tdim)
        f2c = mesh.topology.connectivity(tdim - 1, tdim)
        active_cells = set(plate.cell_tags.indices[np.isin(plate.cell_tags.values,
                                                           active_tags)].tolist())
        facets = np.concatenate([plate.facets(name) for name in wet_faces]).astype(np.int32)
        on_active = [f for f in facets if any(c in active_cells for c in f2c.links(f))]
        return dolfinx.fem.locate_dofs_topological(self.V, tdim - 1,
                                                   np.array(on_active, dtype=np.int32))

    def advance_to(self, time: float, steps: int = 40) -> None:
        """Implicit Euler from the current time to ``time`` (s) in ``steps`` steps: from
        t = 0 graded quadratically (t_k = t (k/steps)², for the initial jump at the wet
        face), later ones uniform."""
        if time < self.time:
            raise ValueError(f"time must not go back: {time} < {self.time}")
        if time == self.time:
            return
        k = np.linspace(0.0, 1.0, steps + 1)
        times = self.time + (time - self.time) * (k**2 if self.time == 0 else k)
        for dt in np.diff(times):
            self._step(float(dt))
        self.time = time

    def _step(self, dt: float) -> None:
        self._C_old.x.array[:] = self.C.x.array
        self._dt.value = dt
        self._A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self._A, self._a, bcs=self.bcs)
        self._A.assemble()
        with self._b.localForm() as local:
            local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(self._b, self._L)
        dolfinx.fem.petsc.apply_lifting(self._b, [self._a], [self.bcs])
        self._b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        dolfinx.fem.petsc.set_bc(self._b, self.bcs)
        self.ksp.setOperators(self._A)
        self.ksp.solve(self._b, self.C.x.petsc_vec)
        self.C.x.scatter_forward()

    def mean_concentration(self) -> float:
        """Average C over the active material (mol/L)."""
        comm = self.V.mesh.comm
        return comm.allreduce(dolfinx.fem.assemble_scalar(self._mean_form)) / self._active_volume

    def swelling_stretch(self, out: dolfinx.fem.Function | None = None) -> dolfinx.fem.Function:
        """λs = (1 + ΩC)^(1/3) of the current C, interpolated (nodally, in C's space) into
        ``out`` or a new Function: the eigenstretch field of the PEGDA."""
        if out is None:
            out = dolfinx.fem.Function(self.V, name="swelling_stretch")
        out.x.array[:] = (1.0 + self.material.Omega * self.C.x.array) ** (1.0 / 3.0)
        return out

    def destroy(self) -> None:
        self.ksp.destroy()
        self._A.destroy()
        self._b.destroy()
