# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Two-set sequential flower (second paper, Fig. 7B)
#
# Eight petals on a PPGDMA sheet with PEGDA on top: 51 µm on the even petals, 102 µm on the
# odd ones (`geometries/flower.toml`, which documents every choice). In water the thin set
# curls first (its PEGDA saturates sooner: the uptake time grows like h1²/D) and to a
# smaller final curvature, the thick set later and further, so the flower closes in two
# movements.
#
# The machinery is that of `demos/s_strip.py`: water uptake in dolfinx (concentration C in
# mol/L, one-way coupling) → the PEGDA's eigenstretch λs = (1 + ΩC)^(1/3) → the elastic
# plate (neo-Hookean, ν = 0.49, large rotations) in equilibrium at each output time.
# Units: mm, MPa, s, mol/L.
#
# ## Running it
#
# `env/run python3 demos/flower.py`, on two ranks `env/run mpirun -n 2 python3
# demos/flower.py`, or as a notebook (jupytext). Options are environment variables:
#
# - `HYDROFOLD_DEMO_MODEL`: `plate` (default: the plate model, `hydrofold.plate`, the water
#   across each PEGDA layer by Eq. 3; the whole run about 30 s at 0.8 mm) or `solid` (the
#   3D solid, the water diffusing in dolfinx; 27 min at 0.8 mm). At 600 s the plate on
#   0.4 mm triangles is within 1.2 % of the solid on 0.5 mm with two cells through the
#   support, the finest pair run (benchmarks/RESULTS.md, "Water on the plate");
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default the geometry file's 0.8;
#   `1.5` gives the coarsest mesh gmsh makes of the petals, a smoke run to 1 s (30 s on the
#   plate, 2.5 min on the solid);
# - `HYDROFOLD_DEMO_UNTIL`: last time in water (s), default 600;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/flower`.
#
# It writes `actuation.csv` (time, curvature of one petal of each set, PEGDA mean
# concentration), `curvature.png` (each set's curvature against time, with the 1D model of
# Eq. 9 for its stack) and `snapshot_t<time>s.png` pictures of the deformed flower.

# +
import math
import os
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.plate_water import water_actuation
from hydrofold.bilayer.sequential import write_actuation
from hydrofold.geometry import load_geometry

# -

size = os.environ.get("HYDROFOLD_DEMO_SIZE")
SIZE = float(size) if size else None  # mm; None: the geometry file's
UNTIL = float(os.environ.get("HYDROFOLD_DEMO_UNTIL", "600"))  # s
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/flower"))
MODEL = os.environ.get("HYDROFOLD_DEMO_MODEL", "plate")  # or "solid"
rank0 = MPI.COMM_WORLD.rank == 0

# ## The flower
#
# The outline is one petal's corner points repeated eight times about the centre; one
# region per petal (a rotated pattern of the same shape) sets its stack: the top layer
# PEGDA on the even petals (51 µm), the top two layers on the odd ones (102 µm), on a
# 533 µm PPGDMA support. `load_geometry("flower", size=SIZE)` reads `geometries/flower.toml`
# (the element size replaced if SIZE is set); the actuation below meshes it (the plate's
# mid-surface in triangles; the solid: unstructured hexahedra) and distributes it.

geometry = load_geometry("flower", size=SIZE)

# ## What is measured
#
# One petal of each set, along its centre line from 3 mm (clear of the centre) to 8.5 mm
# (0.5 mm from its tip): petal 0 (thin PEGDA) at 0° and petal 1 (thick) at 45°, over the
# middle 1.2 mm of its 2 mm width. A `Part`'s curvature (1/mm) is the change of the
# thickness fibres' rotation along it per unit reference length. Sections are 0.5 mm apart,
# or half an element on grids coarser than 1 mm (each must hold two rows of nodes).

spacing = max(0.5, (SIZE or geometry.mesh.size) / 2)  # mm


def petal(k: int) -> Part:
    """Petal ``k``'s centre line, at k·45° from +x."""
    angle = k * math.pi / 4
    direction = (math.cos(angle), math.sin(angle))
    return Part((3.0 * direction[0], 3.0 * direction[1]),
                (8.5 * direction[0], 8.5 * direction[1]), half_width=0.6, spacing=spacing)


parts = {"thin petal": petal(0), "thick petal": petal(1)}

# ## Water uptake and the flower through time
#
# `water_actuation(geometry, parts, MODEL)` wets the top and bottom faces at t = 0 (only
# PEGDA takes up water), holds the rigid motions by a 3-2-1 support at the centre, and at
# each output time brings the water on, updates λs and finds the new equilibrium from the
# last one. The run stops at
# `UNTIL`; snapshots at 30 and 90 s and at the last time.

times = [t for t in [5.0, 15.0, 30.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0]
         if t < UNTIL] + [UNTIL]  # s
snapshot_times = {30.0, 90.0, times[-1]}
flower = water_actuation(geometry, parts, MODEL)
flower.run_with_snapshots(times, OUT, "flower", snapshot_times)

# ## Results
#
# The CSV and the plot of each set's curvature against time, next to the 1D model (Eq. 9,
# `curvature(t, h1, h2)` with PEGDA h1 on PPGDMA h2, in mm) of its stack.

stacks = {"thin petal": (0.051, 0.584), "thick petal": (0.102, 0.533)}  # h1, h2 (mm)
models = {name: (lambda t, h=h: curvature(t, *h)) for name, h in stacks.items()}
write_actuation(OUT, flower.records, models, "Flower: thin petals first, thick ones further")
if rank0:
    print(f"wrote {OUT / 'actuation.csv'}, {OUT / 'curvature.png'} and snapshots")
flower.destroy()
