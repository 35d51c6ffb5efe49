# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Directional bending of free-swelling polygon plates (second paper, Figs. 8-9)
#
# A PEGDA layer (51 µm) on PPGDMA (584 µm) swells by a uniform eigenstretch λs, raised from
# 1 to the paper's 1.206 (Table 1, Eq. 5: the equilibrium swelling (1 + ΩC0)^(1/3); no
# diffusion here, the paper's "constant volume expansion"). A small mismatch bends a plate
# into a nearly spherical cap; a cap stretches its mid-surface, so as the mismatch grows
# the plate turns nearly cylindrical, which costs only bending, about one axis. Which axis?
# The paper answers for a 16 × 8 mm rectangle and for regular pentagons, hexagons,
# heptagons and octagons (`geometries/plate-*.toml`, which document the sizes, the stack
# and the symmetric meshes).
#
# hydrofold answers in two ways:
#
# - **free**: a continuation in λs that watches the inertia of the tangent stiffness. The
#   cap of a regular polygon turns cylindrical at a double bifurcation, where the path
#   switches: it pushes the plate towards cylinders about y and about x and descends to
#   the first stable one (the rectangle, whose aspect ratio already prefers an axis, turns
#   smoothly). The bending axis is read off the curvature tensor at the plate's centre.
# - **imposed**: the same plate is made to bend about y and about x (points of that line
#   held at z = 0, as the paper imposes "extra constraints") and the total elastic energies
#   are compared; then each imposed cylinder is released (the held points let go) to find
#   the free equilibrium about that axis, stable or not.
#
# Units: mm, MPa, mJ (= MPa mm³), degrees from +x.
#
# ## Running it
#
# `env/run python3 demos/polygon_plates.py`, on two ranks `env/run mpirun -n 2 python3
# demos/polygon_plates.py`, or as a notebook (jupytext). Options are environment
# variables:
#
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default 0.6; 1 is the coarsest the
#   curvature fit at the centre accepts (25 nodes within 1.5 mm);
# - `HYDROFOLD_DEMO_SHAPES`: the plates, separated by spaces or commas, default
#   `rectangle pentagon hexagon heptagon octagon`; also `octagon-turned` (the octagon turned
#   by 22.5°, its side-to-side axes on y and x);
# - `HYDROFOLD_DEMO_STRETCH_END`: the final λs, default Table 1's 1.206 (a smaller one is a
#   smoke run);
# - `HYDROFOLD_DEMO_TABLE_ONLY`: `1` only rebuilds `table.md` from the `summary.json` of an
#   earlier run in the output folder;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/polygon-plates`.
#
# It writes per shape (in `OUT/<shape>/`) `path_free.csv`, `path_axis90.csv`,
# `path_axis0.csv`, `curvatures.png`, `energy_density.png` (elastic energy per area on the
# reference plate, the axis dashed, edges with the edge effect crossed) and
# `summary.json`; and over all shapes `table.md` and `summary.json`.

# +
import json
import os
import re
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
from hydrofold.scene import EigenstretchLoading

# -

SHAPES = ["rectangle", "pentagon", "hexagon", "heptagon", "octagon"]
#: Also available: the octagon turned by 22.5° (its edge-edge axes on y and x).
EXTRA_SHAPES = ["octagon-turned"]

SIZE = float(os.environ.get("HYDROFOLD_DEMO_SIZE", "0.6"))  # mm
shapes = re.split(r"[\s,]+", os.environ.get("HYDROFOLD_DEMO_SHAPES", " ".join(SHAPES)).strip())
unknown = sorted(set(shapes) - set(SHAPES + EXTRA_SHAPES))
if unknown:
    raise ValueError(f"HYDROFOLD_DEMO_SHAPES: unknown shapes {unknown}; choose from "
                     f"{SHAPES + EXTRA_SHAPES}")
stretch_end = os.environ.get("HYDROFOLD_DEMO_STRETCH_END")
TABLE_ONLY = os.environ.get("HYDROFOLD_DEMO_TABLE_ONLY", "") == "1"
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/polygon-plates"))
rank0 = MPI.COMM_WORLD.rank == 0

# ## The load path
#
# `EigenstretchLoading` is the `[loading] kind = "eigenstretch"` table of a scene: λs from
# `stretch_start` = 1 to `stretch_end` (None: Table 1's equilibrium swelling), first step
# 0.004, at most 0.02, critical points bisected to 1e-5 in λs.

loading = EigenstretchLoading(stretch_end=float(stretch_end) if stretch_end else None)

# ## Three runs per plate
#
# For each shape, `load_geometry(f"plate-{shape}", size=SIZE)` reads the geometry file from
# `geometries/` and `mesh_plate` meshes it (a structured mesh that keeps every symmetry of
# the plate, so symmetric bifurcations stay exact). `compare_axes` runs the plate free, then
# with bending imposed about each of two candidate axes: y (90°, a symmetry axis of every
# plate here: the rectangle's short axis, through a vertex of each polygon) and x (0°),
# perpendicular to it; each imposed run is then released. It returns the comparison
# (`AxisComparison`: the runs' paths, critical points, final and released states, and how
# the outline edges relax) and, on rank 0, the maps of elastic energy per area.
# `write_comparison` writes the plate's CSV paths, figures and summary (rank 0; call it on
# every rank). `progress` prints every converged state.

summaries, comparisons = [], []
if TABLE_ONLY:
    summaries = json.loads((OUT / "summary.json").read_text())["plates"]
    comparisons = [read_comparison(summary) for summary in summaries]
for shape in [] if TABLE_ONLY else shapes:
    plate = mesh_plate(load_geometry(f"plate-{shape}", size=SIZE))
    start = time.perf_counter()

    def progress(label, state, shape=shape, start=start):
        if rank0:
            print(f"{shape} {label}: λs {state.stretch:.5f} {state.kind:9s} "
                  f"negative {state.negative_eigenvalues} κ {state.curvatures[0]:+.4f} "
                  f"{state.curvatures[1]:+.4f}/mm axis {state.axis_deg:5.1f}° "
                  f"E {state.energy:.5f} mJ ({time.perf_counter() - start:.0f} s)", flush=True)

    comparison, maps = compare_axes(plate, axes=(90.0, 0.0), loading=loading,
                                    progress=progress)
    summary = write_comparison(OUT / shape, comparison, maps, outline_polygon(plate))
    summary["seconds"] = round(time.perf_counter() - start, 1)
    summaries.append(summary)
    comparisons.append(comparison)

# ## One table over the plates
#
# `comparison_table` tabulates, per plate: the free run's critical points and final state,
# the runs with bending imposed about y and about x (the paper's comparison: which is
# lower, by how much, and what the constraint itself costs), the same two cylinders
# released (free equilibria, with their negative eigenvalues) and how many edges relax
# (edge effect) in each run.

if rank0:
    table = comparison_table(comparisons)
    atomic.write_text(OUT / "table.md", table)
if rank0 and not TABLE_ONLY:
    atomic.write_text(OUT / "summary.json", json.dumps(
        {"size_mm": SIZE, "stretch_end": loading.end, "ranks": MPI.COMM_WORLD.size,
         "plates": summaries}, indent=2) + "\n")
    print(table)
