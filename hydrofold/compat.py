"""The one place where dolfinx 0.9 (Debian 13) and 0.10 (conda, docker images) differ.

Everything else in hydrofold calls these functions instead of the version-specific API.
Also the one place where hydrofold changes a dolfinx default (:data:`JIT_WAIT_S`): every
FEniCSx path in hydrofold imports this module first.
"""

from __future__ import annotations

from typing import NamedTuple

import dolfinx
import dolfinx.fem.petsc
import dolfinx.jit
from mpi4py import MPI
from petsc4py import PETSc

DOLFINX_VERSION: tuple[int, int] = tuple(int(x) for x in dolfinx.__version__.split(".")[:2])
IS_0_9 = DOLFINX_VERSION < (0, 10)

#: How long (s) a process waits for another process's compile of the same form in the shared
#: JIT cache before giving up ("JIT compilation timed out"). FFCx waits 10 s by default,
#: less than the plate's largest forms take at -O3: on a fresh cache a second process
#: compiling the same form at the same time (a pytest-xdist worker, a second run) failed.
JIT_WAIT_S = 900
dolfinx.jit.DOLFINX_DEFAULT_JIT_OPTIONS["timeout"] = (
    JIT_WAIT_S, "Seconds to wait for another process's compile (hydrofold.compat)")


class GmshMesh(NamedTuple):
    """A mesh read from a gmsh model, with its physical-group tags."""

    mesh: dolfinx.mesh.Mesh
    cell_tags: dolfinx.mesh.MeshTags | None
    facet_tags: dolfinx.mesh.MeshTags | None


def mesh_from_gmsh(model, comm: MPI.Comm, rank: int = 0, gdim: int = 3,
                   ghost_mode: dolfinx.mesh.GhostMode = dolfinx.mesh.GhostMode.none
                   ) -> GmshMesh:
    """Distribute the gmsh ``model`` held on ``rank`` (0.9 returns a tuple, 0.10 a MeshData)
    with ``ghost_mode`` (shared_facet for interior facet integrals)."""
    partitioner = dolfinx.mesh.create_cell_partitioner(ghost_mode)
    if IS_0_9:
        from dolfinx.io import gmshio

        mesh, cell_tags, facet_tags = gmshio.model_to_mesh(model, comm, rank, gdim=gdim,
                                                           partitioner=partitioner)
        return GmshMesh(mesh, cell_tags, facet_tags)
    from dolfinx.io import gmsh as gmshio

    data = gmshio.model_to_mesh(model, comm, rank, gdim=gdim, partitioner=partitioner)
    return GmshMesh(data.mesh, data.cell_tags, data.facet_tags)


def create_vector(form: dolfinx.fem.Form) -> PETSc.Vec:
    """A PETSc vector for the linear ``form`` (0.9 takes the form; 0.10 only a function space
    or a list of them, ``create_vector(V, /, kind=None)``, so it gets the form's test space)."""
    if IS_0_9:
        return dolfinx.fem.petsc.create_vector(form)
    return dolfinx.fem.petsc.create_vector(form.function_spaces[0])


def interpolation_points(V: dolfinx.fem.FunctionSpace):
    """Reference interpolation points of V's element (a method in 0.9, a property in 0.10)."""
    points = V.element.interpolation_points
    return points() if IS_0_9 else points
