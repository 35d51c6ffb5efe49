# # Directional bending of free-swelling polygon plates (second paper, Figs. 8-9)
#
# Rectangle, regular pentagon, hexagon, heptagon and octagon PEGDA/PPGDMA plates, and on
# request (`--shapes octagon-turned`) the octagon turned by 22.5°, its side-to-side axes on
# y and x (`geometries/plate-*.toml`, which document the sizes, the stack and the meshes)
# swell by a uniform PEGDA eigenstretch raised from 1 to the paper's 1.206 (Table 1, Eq. 5).
# The continuation watches the tangent's inertia: the nearly spherical cap of a regular
# polygon turns cylindrical at a double bifurcation, where the switch pushes the plate
# towards cylinders about y and about x and descends to the first stable one (the rectangle,
# whose aspect ratio already prefers an axis, turns smoothly); the axis the plate bends about
# is read off the curvature tensor at its centre. Then the same plate is made to bend about
# y and about x (points of that line held at z = 0, as the paper imposes "extra
# constraints"), the total elastic energies are compared, and each imposed cylinder is
# released: the free equilibrium about that axis, stable or not.
#
# Run with `env/run python3 demos/polygon_plates.py [--size MM] [--shapes rectangle ...]
# [--out DIR] [--table-only]`. Writes per shape `path_free.csv`, `path_axis90.csv`,
# `path_axis0.csv`, `curvatures.png`, `energy_density.png` (elastic energy per area on the
# reference plate, the axis dashed, edges with the edge effect crossed) and `summary.json`;
# and `table.md` and `summary.json` over all shapes.

# +
import argparse
import dataclasses
import json
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.plate_study import (
    compare_axes,
    comparison_table,
    read_comparison,
    write_comparison,
)
from hydrofold.bilayer.plates import outline_polygon
from hydrofold.geometry import load_geometry
from hydrofold.io import atomic
from hydrofold.mesh import mesh_plate

# -

SHAPES = ["rectangle", "pentagon", "hexagon", "heptagon", "octagon"]
#: Also available: the octagon turned by 22.5° (its edge-edge axes on y and x).
EXTRA_SHAPES = ["octagon-turned"]
parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--size", type=float, default=0.6, help="in-plane element size, mm")
parser.add_argument("--shapes", nargs="+", default=SHAPES, choices=SHAPES + EXTRA_SHAPES)
parser.add_argument("--out", default="results/polygon-plates")
parser.add_argument("--table-only", action="store_true",
                    help="only rebuild table.md from the summary.json of an earlier run in --out")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0
geometries = Path(__file__).parents[1] / "geometries"

# Each plate runs three times: free, and with bending imposed about each of two candidate
# axes: y (a symmetry axis of every plate here: the rectangle's short axis, through a vertex
# of each polygon) and x, perpendicular to it; each imposed run is then released (its held
# points let go) to find the free cylinder about that axis and its stability.

summaries, comparisons = [], []
if args.table_only:
    summaries = json.loads((out / "summary.json").read_text())["plates"]
    comparisons = [read_comparison(summary) for summary in summaries]
for shape in [] if args.table_only else args.shapes:
    geometry = load_geometry(geometries / f"plate-{shape}.toml")
    geometry = dataclasses.replace(geometry,
                                   mesh=dataclasses.replace(geometry.mesh, size=args.size))
    plate = mesh_plate(geometry)
    start = time.perf_counter()

    def progress(label, state, shape=shape, start=start):
        if rank0:
            print(f"{shape} {label}: λs {state.stretch:.5f} {state.kind:9s} "
                  f"negative {state.negative_eigenvalues} κ {state.curvatures[0]:+.4f} "
                  f"{state.curvatures[1]:+.4f}/mm axis {state.axis_deg:5.1f}° "
                  f"E {state.energy:.5f} mJ ({time.perf_counter() - start:.0f} s)", flush=True)

    comparison, maps = compare_axes(plate, axes=(90.0, 0.0), progress=progress)
    summary = write_comparison(out / shape, comparison, maps, outline_polygon(plate))
    summary["seconds"] = round(time.perf_counter() - start, 1)
    summaries.append(summary)
    comparisons.append(comparison)

# One table over the plates (`comparison_table`): the free run's critical points and final
# state, the runs with bending imposed about y and about x (the paper's comparison), the same
# two cylinders released (held points let go: free equilibria, with their negative
# eigenvalues) and how many edges relax (edge effect) in each run.

if rank0:
    table = comparison_table(comparisons)
    atomic.write_text(out / "table.md", table)
if rank0 and not args.table_only:
    atomic.write_text(out / "summary.json", json.dumps(
        {"size_mm": args.size, "ranks": MPI.COMM_WORLD.size, "plates": summaries},
        indent=2) + "\n")
    print(table)
