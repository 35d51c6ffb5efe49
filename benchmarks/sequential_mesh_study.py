"""Mesh study of the leaf and sequential tests: where their tolerances come from.

usage: env/run python3 benchmarks/sequential_mesh_study.py CASE SIZE CELLS [DIFFUSION_STEPS]
CASE: leaf | seq. CELLS multiplies every layer's hexahedra through the thickness.
Appends one JSON line to benchmarks/results/sequential_mesh_study.jsonl (the runs of
2026-12-16 behind tests/bilayer/test_leaf.py and test_sequential.py are there).
"""
import json
import sys
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import SequentialActuation
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Region, Shape
from hydrofold.mesh import mesh_plate

STEPS = (0.025, 0.051, 0.102)
TOTAL = 0.635


def graded_strip(size, cells, step=4.0):  # tests/bilayer/test_leaf.py::_graded_strip
    slabs = [Layer("support", "ppgdma", TOTAL - STEPS[-1], cells),
             Layer("s3", "ppgdma", 0.051, cells),
             Layer("s2", "ppgdma", 0.026, cells), Layer("s1", "ppgdma", 0.025, cells)]
    regions = [Region(name=f"step{k}", shape=Shape(kind="rectangle",
                                                   center=((k - 1) * step, 0.0),
                                                   width=step, height=2.0),
                      materials={f"s{j}": "pegda" for j in range(1, k + 2)})
               for k in range(3)]
    return PlateGeometry(name="graded", outline=Shape(kind="rectangle", width=3 * step,
                                                      height=1.0),
                         layers=slabs, regions=regions,
                         mesh=MeshSize(size=size, structured=True))


def two_halves(size, cells, length=8.0):  # tests/bilayer/test_sequential.py::_two_halves
    half = lambda sign: Shape(kind="rectangle", center=(sign * length / 4, 0.0),  # noqa: E731
                              width=length / 2, height=4.0)
    return PlateGeometry(
        name="halves", outline=Shape(kind="rectangle", width=length, height=1.0),
        layers=[Layer("bottom", "ppgdma", 0.051, cells),
                Layer("middle", "ppgdma", 0.482, cells),
                Layer("top", "ppgdma", 0.102, cells)],
        regions=[Region(name="thin", shape=half(-1), materials={"bottom": "pegda"}),
                 Region(name="thick", shape=half(+1), materials={"top": "pegda"})],
        mesh=MeshSize(size=size, structured=True))


def main():
    case, size, cells = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    dsteps = int(sys.argv[4]) if len(sys.argv) > 4 else 40
    t0 = time.perf_counter()
    if case == "leaf":
        plate = mesh_plate(graded_strip(size, cells), MPI.COMM_WORLD)
        parts = {str(h): Part((4.0 * k - 5.5, 0.0), (4.0 * k - 2.5, 0.0), 0.5)
                 for k, h in enumerate(STEPS)}
        t_early = 10.0
        stacks = {str(h): (h, TOTAL - h) for h in STEPS}
    else:
        plate = mesh_plate(two_halves(size, cells), MPI.COMM_WORLD)
        parts = {"thin": Part((-3.5, 0.0), (-0.5, 0.0), 0.5),
                 "thick": Part((0.5, 0.0), (3.5, 0.0), 0.5)}
        t_early = 30.0
        stacks = {"thin": (0.051, 0.584), "thick": (0.102, 0.533)}
    strip = SequentialActuation(plate, parts, diffusion_steps=dsteps)
    ndofs = strip.solid.V.dofmap.index_map.size_global * 3
    early = strip.advance_to(t_early)
    final = strip.advance_to(3000.0)
    wall = time.perf_counter() - t0
    progress = {k: early.curvatures[k] / final.curvatures[k] for k in parts}
    model = {k: curvature(t_early, *s) / curvature(3000.0, *s) for k, s in stacks.items()}
    row = dict(case=case, size=size, cells=cells, diffusion_steps=dsteps, ndofs=ndofs,
               ranks=MPI.COMM_WORLD.size, wall_s=round(wall, 1), progress=progress,
               model=model, early=early.curvatures, final=final.curvatures,
               newton=[early.newton_iterations, final.newton_iterations])
    strip.destroy()
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(row), flush=True)
        with open(Path(__file__).parent / "results" / "sequential_mesh_study.jsonl", "a") as f:
            f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
