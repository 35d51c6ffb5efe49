"""Cost of the self-contact check (hydrofold.contact) on one state of a 48 000-vertex plate.

    env/run python3 benchmarks/contact_cost.py [size_mm]
    env/run mpirun -n 2 python3 benchmarks/contact_cost.py

A 10 × 10 × 0.2 mm gel/film plate on a structured grid of ``size_mm`` (default 0.08 mm: 47 628
vertices, 64 500 boundary triangles), one cell per layer, displaced by hand three ways: flat,
rolled into a tube of radius 2 mm (open), and rolled into a spiral of radius 1.4 mm whose
turns are 0.06 mm apart (overlapping itself). Prints the seconds of three calls of
:meth:`~hydrofold.contact.BoundarySurface.self_contact` (interpolation, gather to rank 0,
test, broadcast) for each, and what it found.
"""

from __future__ import annotations

import sys
import time

import dolfinx
import numpy as np
from mpi4py import MPI

from hydrofold.contact import BoundarySurface
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape
from hydrofold.mesh import mesh_plate

SIDE, THICKNESS = 10.0, 0.2  # mm


def rolled(radius: float, pitch: float):
    """Displacement rolling the plate towards +z about an axis parallel to y: a spiral of
    mid-surface radius ``radius`` at x = -5 mm shrinking by ``pitch`` mm per turn."""

    def displacement(x):
        angle = (x[0] + 0.5 * SIDE) / radius
        r = radius - pitch * angle / (2 * np.pi) - (x[2] - 0.5 * THICKNESS)
        return np.stack([-0.5 * SIDE + r * np.sin(angle) - x[0], 0 * x[1],
                         radius - r * np.cos(angle) - x[2]])

    return displacement


def main(size: float) -> None:
    comm = MPI.COMM_WORLD
    geometry = PlateGeometry(
        name="plate", outline=Shape(kind="rectangle", width=SIDE, height=SIDE),
        layers=[Layer("gel", "gel", 0.1), Layer("film", "film", 0.1)],
        mesh=MeshSize(size=size, structured=True))
    mesh = mesh_plate(geometry, comm).mesh
    surface = BoundarySurface(mesh)
    u = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, ("Lagrange", 2, (3,))))
    if comm.rank == 0:
        print(f"{comm.size} rank(s), {mesh.topology.index_map(0).size_global} vertices")
    for name, displacement in [("flat", None), ("tube r = 2 mm", rolled(2.0, 0.0)),
                               ("spiral r = 1.4 mm, overlapping", rolled(1.4, 0.06))]:
        if displacement is not None:
            u.interpolate(displacement)
        seconds = []
        for _ in range(3):
            comm.barrier()
            start = time.perf_counter()
            found = surface.self_contact(u)
            seconds.append(time.perf_counter() - start)
        if comm.rank == 0:
            print(f"{name}: {', '.join(f'{s:.3f}' for s in seconds)} s; "
                  f"{'none' if found is None else found.describe()}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.08)
