"""The dolfinx version shim: gmsh models become distributed dolfinx meshes with tags; vectors
for linear forms."""

import dolfinx
import gmsh
import numpy as np
import pytest
import ufl
from mpi4py import MPI

from hydrofold import compat

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def test_gmsh_box_with_physical_groups():
    comm = MPI.COMM_WORLD
    gmsh.initialize(["-nt", "1"], interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if comm.rank == 0:
            gmsh.model.add("box")
            box = gmsh.model.occ.addBox(0, 0, 0, 2.0, 1.0, 0.5)
            gmsh.model.occ.synchronize()
            gmsh.model.addPhysicalGroup(3, [box], tag=7, name="solid")
            bottom = [s for _, s in gmsh.model.getBoundary([(3, box)], oriented=False)
                      if abs(gmsh.model.occ.getCenterOfMass(2, s)[2]) < 1e-12]
            gmsh.model.addPhysicalGroup(2, bottom, tag=11, name="bottom")
            gmsh.option.setNumber("Mesh.MeshSizeMax", 0.25)
            gmsh.model.mesh.generate(3)
        mesh, cell_tags, facet_tags = compat.mesh_from_gmsh(gmsh.model, comm, rank=0, gdim=3)
    finally:
        gmsh.finalize()

    dx = ufl.Measure("dx", domain=mesh, subdomain_data=cell_tags)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags)
    one = dolfinx.fem.Constant(mesh, 1.0)
    volume = comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * dx(7))))
    area = comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * ds(11))))
    assert volume == pytest.approx(1.0, rel=1e-12)
    assert area == pytest.approx(2.0, rel=1e-12)
    assert np.all(np.isin(cell_tags.values, [7]))


def test_create_vector_fits_the_form_space():
    mesh = dolfinx.mesh.create_unit_square(MPI.COMM_WORLD, 4, 3)
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 2))
    L = dolfinx.fem.form(ufl.TestFunction(V) * ufl.dx)
    b = compat.create_vector(L)
    index_map = V.dofmap.index_map
    with b.localForm() as local:
        assert local.getSize() == index_map.size_local + index_map.num_ghosts
    assert b.getSize() == index_map.size_global
    b.destroy()


def test_a_process_waits_for_another_processs_compile_of_the_same_form():
    """dolfinx's JIT options carry hydrofold's wait (FFCx's 10 s timed out on a fresh cache
    while another pytest worker compiled the same plate form)."""
    assert dolfinx.jit.get_options()["timeout"] == compat.JIT_WAIT_S >= 300
