"""Gel energy in UFL: stress-free reference state and homogeneous free swelling."""

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import pytest
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from hydrofold.materials import FILM, GelParameters
from hydrofold.model import SwellingSolid, nearest_node, rigid_support
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.swelling import free_swelling_stretch

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def layered_box(n=(4, 4, 2), size=(1.0, 1.0, 0.4)):
    """Box with the lower half tagged 1 (gel) and the upper half tagged 2 (film)."""
    mesh = dolfinx.mesh.create_box(
        MPI.COMM_WORLD, [np.zeros(3), np.array(size)], list(n), dolfinx.mesh.CellType.hexahedron
    )
    tdim = mesh.topology.dim
    n_cells = mesh.topology.index_map(tdim).size_local + mesh.topology.index_map(tdim).num_ghosts
    cells = np.arange(n_cells, dtype=np.int32)
    midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)
    values = np.where(midpoints[:, 2] < size[2] / 2, 1, 2).astype(np.int32)
    return mesh, dolfinx.mesh.meshtags(mesh, tdim, cells, values)


def residual_norm(solid, energy):
    form = dolfinx.fem.form(ufl.derivative(energy, solid.u, ufl.TestFunction(solid.V)))
    b = dolfinx.fem.petsc.assemble_vector(form)
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    return b.norm()


def test_reference_state_is_stress_free():
    mesh, tags = layered_box()
    gel = GelParameters()
    solid = SwellingSolid(mesh, tags, {"gel": [1], "film": [2]}, {"gel": gel, "film": FILM})
    solid.mu = gel.mu0
    c = solid.gel_constants["gel"]
    F = c.lam0 * solid.deformation_gradient()
    network_only = c.kT_over_v * 0.5 * c.Nv * (ufl.tr(F.T * F) - 3 - 2 * ufl.ln(ufl.det(F)))
    network_energy = network_only / c.lam0**3 * solid.dx(1)
    scale = residual_norm(solid, network_energy)
    assert scale > 0.0
    assert residual_norm(solid, solid.energy) <= 1e-12 * scale / solid.stress_scale


def test_gel_block_swells_homogeneously():
    """Gel only, rigid motions removed by the 3-2-1 support: u = (λ(mu)/λ0 − 1)(X − X_A)."""
    mesh, tags = layered_box(n=(2, 2, 2))
    gel = GelParameters()
    solid = SwellingSolid(mesh, tags, {"gel": [1, 2]}, {"gel": gel})
    corner = np.zeros(3)
    bcs = rigid_support(solid.V, corner, arm=1.0)
    solver = EnergyMinimiser(solid.energy, solid.u, bcs, prefix="homog_")
    X = solid.V.tabulate_dof_coordinates()
    lam0 = gel.reference_stretch
    path = np.concatenate([np.linspace(gel.mu0, -0.05, 5)[1:], np.linspace(-0.05, 0.0, 11)[1:]])
    for mu in path:
        solid.mu = mu
        result = solver.solve()
        assert result.converged, (mu, result)
        ratio = free_swelling_stretch(mu, gel.Nv, gel.chi) / lam0
        expected = ((ratio - 1.0) * (X - corner)).ravel()
        error = np.max(np.abs(solid.u.x.array - expected))
        error = mesh.comm.allreduce(error, op=MPI.MAX)
        # error / |X| bounds the relative error of the stretch λ = λ0 (1 + ∂u/∂X).
        assert error <= 1e-8 * np.max(np.abs(X)), (mu, error)
    solver.destroy()


def test_of_two_equally_near_nodes_every_partition_holds_the_same_one():
    """A point midway between two nodes (a support arm ending in a hole of a mirrored mesh):
    the node with the smaller (x, y, z), on one rank or many, whatever the cells' order. The
    4-rank run of hole-row-bent-ci held the other one and so folded rotated (2026-12-24)."""
    mesh, tags = layered_box()
    solid = SwellingSolid(mesh, tags, {"gel": [1], "film": [2]}, {"gel": GelParameters(),
                                                                    "film": FILM})
    # Q2 nodes every 0.125 mm in x and y, 0.1 mm in z.
    for point, expected in [((0.5, 0.3125, 0.2), (0.5, 0.25, 0.2)),
                            ((0.5625, 0.5, 0.15), (0.5, 0.5, 0.1)),
                            ((0.5, 0.5, 0.2), (0.5, 0.5, 0.2))]:
        node = nearest_node(solid.V, point)
        assert np.allclose(node, expected, atol=1e-12), (point, node)
        assert mesh.comm.allgather(tuple(node)) == [tuple(node)] * mesh.comm.size
