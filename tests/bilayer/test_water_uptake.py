"""Water diffusion into the PEGDA of a layered plate (dolfinx) against Eq. (3)."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, relative_concentration
from hydrofold.bilayer.diffusion import WaterUptake
from hydrofold.bilayer.measure import owned_nodes
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Region, Shape, load_geometry
from hydrofold.mesh import mesh_plate

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]

H1, H2 = 0.051, 0.2


def _uptake(tau: float) -> float:
    k = 2 * np.arange(400) + 1
    return 1 - float(np.sum(8 / (k**2 * math.pi**2) * np.exp(-(k**2) * math.pi**2 * tau / 4)))


def _interface_value(uptake: WaterUptake, z: float) -> float:
    coords, values = owned_nodes(uptake.V, uptake.C)
    at = np.abs(coords[:, 2] - z) < 1e-9
    comm = uptake.V.mesh.comm
    total = comm.allreduce(float(values[at].sum()))
    return total / comm.allreduce(int(at.sum()))


def test_uniform_layer_follows_the_1d_solution():
    geometry = PlateGeometry(
        name="uptake", outline=Shape(kind="rectangle", width=2.0, height=1.0),
        layers=[Layer("support", "ppgdma", H2, cells=1), Layer("active", "pegda", H1, cells=4)],
        mesh=MeshSize(size=0.5, structured=True))
    uptake = WaterUptake(mesh_plate(geometry, MPI.COMM_WORLD))
    for t in (2.0, 10.0, 40.0):
        uptake.advance_to(t, steps=40)
        tau = TABLE1.D * t / H1**2
        assert uptake.mean_concentration() / TABLE1.C0 == pytest.approx(_uptake(tau), rel=0.01)
        interface = relative_concentration(0.0, tau)
        assert _interface_value(uptake, H2) / TABLE1.C0 == pytest.approx(
            float(interface), abs=0.01)
    uptake.destroy()


def test_thin_pegda_region_saturates_first():
    """Grayscale PEGDA: 2 layers thick on the right half, 1 on the left (a geometry region
    turns the middle layer into PPGDMA there); the thin side fills first."""
    left = Shape(kind="rectangle", center=(-1.0, 0.0), width=2.0, height=2.0)
    geometry = PlateGeometry(
        name="grayscale", outline=Shape(kind="rectangle", width=4.0, height=1.0),
        layers=[Layer("support", "ppgdma", H2), Layer("middle", "pegda", H1, cells=2),
                Layer("active", "pegda", H1, cells=2)],
        regions=[Region(name="thin", shape=left, materials={"middle": "ppgdma"})],
        mesh=MeshSize(size=0.5, structured=True))
    uptake = WaterUptake(mesh_plate(geometry, MPI.COMM_WORLD))
    uptake.advance_to(10.0, steps=30)
    # Concentration at the bottom of each side's PEGDA: z = H2 + H1 (thin) and z = H2 (thick).
    coords, values = owned_nodes(uptake.V, uptake.C)
    comm = uptake.V.mesh.comm

    def mean_at(x_sign: float, z: float) -> float:
        at = (np.abs(coords[:, 2] - z) < 1e-9) & (coords[:, 0] * x_sign > 0.75)
        return comm.allreduce(float(values[at].sum())) / comm.allreduce(int(at.sum()))

    thin_bottom, thick_bottom = mean_at(-1.0, H2 + H1), mean_at(1.0, H2)
    tau_thin, tau_thick = TABLE1.D * 10.0 / H1**2, TABLE1.D * 10.0 / (2 * H1) ** 2
    assert thin_bottom / TABLE1.C0 == pytest.approx(float(relative_concentration(0, tau_thin)),
                                                    abs=0.02)
    assert thick_bottom / TABLE1.C0 == pytest.approx(
        float(relative_concentration(0, tau_thick)), abs=0.02)
    assert thin_bottom > 2 * thick_bottom
    uptake.destroy()


def test_every_rank_holds_the_same_dofs_dry():
    """The dofs held at C = 0 (no PEGDA cell on any rank) agree across a partition: a
    shared dof the owner holds dry is held dry by every rank that has it, and only those."""
    # The S strip's PEGDA changes sides at x = 0: at 2 mm, 30 dofs there touched PEGDA
    # cells on one rank only (2 ranks, before the marks were shared).
    uptake = WaterUptake(mesh_plate(load_geometry("s-strip", size=2.0), MPI.COMM_WORLD))
    held = uptake.bcs[1].dof_indices()[0]
    marker = uptake.C.copy()
    marker.x.array[:] = 0.0
    marker.x.array[held] = 1.0
    local = marker.x.array.copy()
    marker.x.scatter_forward()  # the owners' marks over the ghosts
    disagree = MPI.COMM_WORLD.allreduce(int(np.sum(marker.x.array != local)))
    assert disagree == 0
    assert MPI.COMM_WORLD.allreduce(held.size) > 0
    uptake.destroy()
