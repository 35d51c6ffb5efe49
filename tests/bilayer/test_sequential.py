"""Sequential actuation: water uptake feeding the eigenstrain of a layered strip."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.bilayer import curvature
from hydrofold.bilayer.sequential import Part, SequentialActuation, section_rotation
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Region, Shape, mesh_plate

pytestmark = [pytest.mark.dolfinx]


def _two_halves(length: float = 8.0, size: float = 1.0) -> PlateGeometry:
    """PEGDA under the left half (51 µm) and on the right half (102 µm) of PPGDMA."""
    half = lambda sign: Shape(kind="rectangle", center=(sign * length / 4, 0.0),  # noqa: E731
                              width=length / 2, height=4.0)
    return PlateGeometry(
        name="halves", outline=Shape(kind="rectangle", width=length, height=1.0),
        layers=[Layer("bottom", "ppgdma", 0.051), Layer("middle", "ppgdma", 0.482),
                Layer("top", "ppgdma", 0.102)],
        regions=[Region(name="thin", shape=half(-1), materials={"bottom": "pegda"}),
                 Region(name="thick", shape=half(+1), materials={"top": "pegda"})],
        mesh=MeshSize(size=size, structured=True))


def test_section_rotation_of_a_rigid_rotation():
    plate = mesh_plate(_two_halves())
    strip = SequentialActuation(plate, {"left": Part((-3.5, 0.0), (-0.5, 0.0), 0.5)})
    angle = 0.3
    u = strip.solid.u
    X = strip.solid.V.tabulate_dof_coordinates()
    R = np.array([[math.cos(angle), 0, math.sin(angle)], [0, 1, 0],
                  [-math.sin(angle), 0, math.cos(angle)]])
    u.x.array[:] = ((X @ R.T) - X).ravel()
    assert section_rotation(u, (-2.0, 0.0), (1.0, 0.0), 0.5, 1.0) == pytest.approx(angle,
                                                                                 rel=1e-12)
    # Along y the fibres of this rotation about y do not turn.
    assert section_rotation(u, (-2.0, 0.0), (0.0, 1.0), 0.5, 1.0) == pytest.approx(0.0,
                                                                                 abs=1e-12)
    assert strip.curvature("left") == pytest.approx(0.0, abs=1e-12)
    strip.destroy()


def test_thin_half_bends_first_and_the_halves_bend_apart():
    plate = mesh_plate(_two_halves(), MPI.COMM_WORLD)
    strip = SequentialActuation(plate, {"thin": Part((-3.5, 0.0), (-0.5, 0.0), 0.5),
                                        "thick": Part((0.5, 0.0), (3.5, 0.0), 0.5)})
    early = strip.advance_to(30.0).curvatures
    final = strip.advance_to(3000.0).curvatures
    # Opposite faces: opposite signs; at 30 s the thin half is much nearer its final shape.
    assert early["thin"] * early["thick"] < 0 and final["thin"] * final["thick"] < 0
    progress = {k: early[k] / final[k] for k in early}
    assert 0 < progress["thick"] < progress["thin"] < 1
    # Against the 1D model (Eq. 9) of each half's stack: 0.688 and 0.394 of the final
    # curvature at 30 s. Measured on this coarse mesh (1 mm grid, 1 hexahedron per layer):
    # 0.650 and 0.435 (2026-12-14).
    model = {"thin": curvature(30.0, 0.051, 0.584) / curvature(3000.0, 0.051, 0.584),
             "thick": curvature(30.0, 0.102, 0.533) / curvature(3000.0, 0.102, 0.533)}
    for half in ("thin", "thick"):
        assert progress[half] == pytest.approx(model[half], abs=0.06)
    strip.destroy()
