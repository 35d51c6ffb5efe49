# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Curved leaf with graded PEGDA (second paper, Fig. 6C)
#
# An elliptic PPGDMA leaf (20 × 4 mm, 0.635 mm thick) carries PEGDA on its top face whose
# thickness grows from the tip to the base in four steps, 25, 51, 76 and 102 µm (a grayscale
# gradient; `geometries/leaf.toml`, which documents every choice). In water the tip, with
# the thinnest PEGDA, curls first: a thin active layer saturates sooner (the uptake time
# grows like h1²/D). The thicker steps follow one after the other and finally bend further,
# so the leaf ends with a curvature that grows from tip to base.
#
# The model is that of `demos/s_strip.py`: water diffuses in dolfinx into the PEGDA cells
# (one-way coupling), its concentration C (mol/L) sets the eigenstretch
# λs = (1 + ΩC)^(1/3), and the elastic leaf (ν = 0.49, large rotations) is brought to
# equilibrium at each output time. Units: mm, MPa, s, mol/L.
#
# ## Running it
#
# `env/run python3 demos/leaf.py`, on two ranks `env/run mpirun -n 2 python3 demos/leaf.py`,
# or as a notebook (jupytext). Options are environment variables:
#
# - `HYDROFOLD_DEMO_MODEL`: `solid` (default: the 3D solid, the water diffusing in dolfinx)
#   or `plate` (the plate model, `hydrofold.plate`, the water across each PEGDA layer by Eq. 3):
#   on the plate the whole run takes about 2 min (0.5 mm), its middle steps 9-10 % less
#   curved than the solid's at 600 s (benchmarks/RESULTS.md, "Water on the plate");
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default 0.5 (the geometry file's);
#   `1` for a quick look (4.5 min for the whole run, docs/bilayer.md), `1.5` with
#   `HYDROFOLD_DEMO_UNTIL=0.5` is a smoke run of about a minute;
# - `HYDROFOLD_DEMO_UNTIL`: last time in water (s), default 600;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/leaf`.
#
# It writes `actuation.csv` (time, curvature of each step, PEGDA mean concentration),
# `curvature.png` (FEM against the 1D model of Eq. 9 for each step) and
# `snapshot_t<time>s.png` pictures of the deformed leaf.

# +
import os
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.plate_water import water_actuation
from hydrofold.bilayer.sequential import write_actuation
from hydrofold.geometry import load_geometry

# -

SIZE = float(os.environ.get("HYDROFOLD_DEMO_SIZE", "0.5"))  # mm
UNTIL = float(os.environ.get("HYDROFOLD_DEMO_UNTIL", "600"))  # s
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/leaf"))
MODEL = os.environ.get("HYDROFOLD_DEMO_MODEL", "solid")  # or "plate"
rank0 = MPI.COMM_WORLD.rank == 0

# ## The leaf
#
# The stack is a 533 µm PPGDMA support and four thin layers on top (26, 25, 26, 25 µm);
# four regions, one per step, turn the top one to four of those thin layers into PEGDA.
# The mesh follows the regions' boundaries (`mesh.conform_regions` in the file), so every
# cell lies in one step. `load_geometry("leaf", size=SIZE)` reads the file from
# `geometries/` with the element size replaced; the actuation below meshes and distributes
# it (the plate's mid-surface in triangles, or the solid's hexahedra).

geometry = load_geometry("leaf", size=SIZE)

# ## What is measured
#
# Each step's curvature (1/mm) is the change of the thickness fibres' rotation along the
# leaf's axis per unit reference length (`Part`, `hydrofold.bilayer.measure`): 0.75 mm
# away from the steps' boundaries and 1 mm from the tip and the base (where the ellipse
# narrows), over the middle 1.5 mm of the width. Sections are 0.5 mm apart, or half an
# element on grids coarser than 1 mm (each must hold two rows of nodes).

TOTAL = geometry.thickness  # mm, the same everywhere
steps = {"25 um (tip)": (-9.0, -5.75, 0.025), "51 um": (-4.25, -0.75, 0.051),
         "76 um": (0.75, 4.25, 0.076), "102 um (base)": (5.75, 9.0, 0.102)}  # x0, x1, h1 (mm)
spacing = max(0.5, SIZE / 2)  # mm
parts = {name: Part((x0, 0.0), (x1, 0.0), half_width=0.75, spacing=spacing)
         for name, (x0, x1, _) in steps.items()}

# ## Water uptake and the leaf through time
#
# `water_actuation(geometry, parts, MODEL)` wets the top and bottom faces at t = 0 (only
# PEGDA takes up water), removes the rigid motions by a 3-2-1 support at the centre, and at
# each output time brings the water on, updates λs and finds the new equilibrium from the
# last one
# (`advance_to`). `run_with_snapshots` prints a line per time and draws the deformed leaf at
# the snapshot times and at the last one.

times = [t for t in [2.0, 5.0, 10.0, 20.0, 40.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0]
         if t < UNTIL] + [UNTIL]  # s
snapshot_times = {10.0, 60.0, 240.0, times[-1]}
leaf = water_actuation(geometry, parts, MODEL)
leaf.run_with_snapshots(times, OUT, "leaf", snapshot_times)

# ## Results
#
# A CSV, and the curvature of each step against time next to the 1D model (Eq. 9) of a
# strip with that step's stack: PEGDA h1 on PPGDMA TOTAL − h1 (`curvature(t, h1, h2)`,
# thicknesses in mm).

models = {name: (lambda t, h=h: curvature(t, h, TOTAL - h)) for name, (_, _, h) in steps.items()}
write_actuation(OUT, leaf.records, models, "Graded leaf: the thin tip first")
if rank0:
    print(f"wrote {OUT / 'actuation.csv'}, {OUT / 'curvature.png'} and snapshots")
leaf.destroy()
