# # Directional bending of free-swelling polygon plates (second paper, Figs. 8-9)
#
# Rectangle, regular pentagon, hexagon, heptagon and octagon PEGDA/PPGDMA plates
# (`geometries/plate-*.toml`, which document the sizes and the stack) swell by a uniform
# PEGDA eigenstretch raised from 1 to the paper's 1.206 (Table 1, Eq. 5). The continuation
# watches the tangent's inertia: the nearly spherical cap turns cylindrical at a bifurcation
# (or, for the rectangle, whose aspect ratio already prefers an axis, smoothly), and the
# axis the plate bends about is read off the curvature tensor at its centre. Then the same
# plate is made to bend about the axis turned by 90° (points of that line held at z = 0, as
# the paper imposes "extra constraints"), and the total elastic energies are compared.
#
# Run with `env/run python3 demos/polygon_plates.py [--size MM] [--shapes rectangle ...]
# [--out DIR]`. Writes per shape `path_free.csv`, `path_alternative.csv`, `curvatures.png`,
# `energy_density.png` (elastic energy per area on the reference plate, the axis dashed,
# edges with the edge effect crossed) and `summary.json`; and `table.md` over all shapes.

# +
import argparse
import dataclasses
import json
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.plates import compare_axes, outline_polygon, write_comparison
from hydrofold.geometry import load_geometry, mesh_plate
from hydrofold.io import atomic

# -

SHAPES = ["rectangle", "pentagon", "hexagon", "heptagon", "octagon"]
parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--size", type=float, default=0.6, help="in-plane element size, mm")
parser.add_argument("--shapes", nargs="+", default=SHAPES, choices=SHAPES)
parser.add_argument("--out", default="results/polygon-plates")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0
geometries = Path(__file__).parents[1] / "geometries"

# Each plate runs three times: free, and with bending imposed about each of two candidate
# axes: y (a symmetry axis of every plate here: the rectangle's short axis, through a vertex
# of each polygon) and x, perpendicular to it.

summaries = []
for shape in args.shapes:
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

# One table: the critical points of the free run, the axis it ends bending about (from +x),
# the energies with bending imposed about y and about x, the saving of the cheaper one, the
# same two cylinders released (held points let go: free equilibria, with their negative
# eigenvalues) and how many edges relax (edge effect) in each run.


def energy_cell(state: dict | None, failure: str | None = None) -> str:
    if state is None:
        return "not converged"
    if failure is not None:
        return f"stopped at λs = {state['stretch']:.4f}"
    return f"{state['energy_mJ']:.6f} ({state['negative_eigenvalues']} neg.)"


rows = ["| plate | critical points of the free run (λs) | free axis (°) | κ1, κ2 free (1/mm) | "
        "E free (mJ) | E imposed about y | E imposed about x | imposed: saving | "
        "cost of the constraint | released about y | released about x | released: saving | "
        "relaxing edges: free / y / x |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
for s in summaries:
    critical = ", ".join(f"{c['mu_c']:.4f} ({c['kind']}, ×{c['multiplicity']}"
                         f"{', switched' if c['switched'] else ''})"
                         for c in s["critical_points"]) or "none"
    runs, edges = s["runs"], s["edges_with_edge_effect"]
    k1, k2 = runs["free"]["kappa_per_mm"]
    energy = {label: energy_cell(r, r["failure"]) for label, r in runs.items()}
    released = {label: energy_cell(r["released"]) for label, r in runs.items()
                if label != "free"}
    rows.append(f"| {s['name']} | {critical} | {runs['free']['axis_deg']:.2f} | {k1:+.3f}, "
                f"{k2:+.3f} | {energy['free']} | {energy['axis 90°']} | {energy['axis 0°']} | "
                f"{100 * s['energy_saving']:.4f} % for {s['preferred_axis_deg']:g}° | "
                f"{100 * s['constraint_cost']:.4f} % | {released['axis 90°']} | "
                f"{released['axis 0°']} | {100 * s['released_saving']:.5f} % | "
                f"{edges['free']} / {edges['axis 90°']} / {edges['axis 0°']} |")
if rank0:
    atomic.write_text(out / "table.md", "\n".join(rows) + "\n")
    atomic.write_text(out / "summary.json", json.dumps(
        {"size_mm": args.size, "ranks": MPI.COMM_WORLD.size, "plates": summaries},
        indent=2) + "\n")
    print("\n".join(rows))
