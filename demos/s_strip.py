# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Sequential "S" strip (second paper, Fig. 7A)
#
# A 20 × 2 mm PPGDMA strip, 0.635 mm thick, carries PEGDA on the bottom of its left half
# (51 µm) and on the top of its right half (102 µm) (`geometries/s-strip.toml`, which
# documents every choice). PEGDA takes up water and swells; PPGDMA does not. Put into water,
# each half curls away from its PEGDA: the thin half one way within about a minute, the
# thick half the other way over several minutes, so the strip forms an S in sequence.
#
# This demo shows how hydrofold models that in three steps, each a class you can use on
# its own:
#
# - water diffuses into the PEGDA cells (dolfinx, implicit Euler; the concentration C in
#   mol/L does not depend on the deformation: one-way coupling);
# - C sets the PEGDA's swelling eigenstretch λs = (1 + ΩC)^(1/3) (Table 1: Ω = 0.18 L/mol);
# - the elastic strip (neo-Hookean PEGDA, E1 = 27 MPa, and PPGDMA, E2 = 10 MPa, both
#   ν = 0.49; large rotations) is brought to equilibrium at each output time.
#
# By default the strip is the plate model (`hydrofold.plate`: its mid-surface on triangles,
# the layers integrated through the thickness), and the water crosses each PEGDA layer by
# the exact 1D solution of Eq. 3 (`hydrofold.bilayer.plate_water`); `HYDROFOLD_DEMO_MODEL=
# solid` runs the 3D solid instead, with the water diffusing in dolfinx (implicit Euler).
# The two agree to 1.1 % in curvature at 600 s (benchmarks/RESULTS.md, "Water on the plate").
#
# Units throughout: mm, MPa, s, mol/L.
#
# ## Running it
#
# `env/run python3 demos/s_strip.py`, on two ranks `env/run mpirun -n 2 python3
# demos/s_strip.py`, or as a notebook (jupytext). About 1 min at the default 0.5 mm grid on
# one core (the first run compiles the plate's forms, about 2 min more; the 3D solid: 8-12
# min). Options are environment variables, so the script also runs unchanged in a
# notebook or under `mpirun`:
#
# - `HYDROFOLD_DEMO_MODEL`: `plate` (default) or `solid`;
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default the geometry file's 0.5;
#   `1` gives the same curvatures to 1 % (benchmarks/RESULTS.md), `2` with
#   `HYDROFOLD_DEMO_UNTIL=2` is a smoke run of well under a minute;
# - `HYDROFOLD_DEMO_UNTIL`: last time in water (s), default 600;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/s-strip`.
#
# It writes `actuation.csv` (time, curvature of each half, PEGDA mean concentration),
# `curvature.png` (FEM against the 1D model of Eq. 9 for each half) and
# `snapshot_t<time>s.png` pictures of the deformed strip.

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
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/s-strip"))
MODEL = os.environ.get("HYDROFOLD_DEMO_MODEL", "plate")
rank0 = MPI.COMM_WORLD.rank == 0

# ## The strip
#
# The geometry file is the whole description: outline, the three layers of the stack
# (bottom 51 µm, middle 482 µm, top 102 µm, all PPGDMA) and two regions that turn the bottom
# layer of the left half and the top layer of the right half into PEGDA.
# `load_geometry("s-strip", size=SIZE)` finds the file by name in `geometries/` and
# replaces only its in-plane element size. The actuation below meshes it with gmsh on rank 0
# and distributes it: the plate's mid-surface in triangles, each cell tagged by its stack
# (the solid: hexahedra, a structured grid here, tagged per layer and region).

geometry = load_geometry("s-strip", size=SIZE)

# ## What is measured
#
# A `Part` is a straight band of the reference plate (points in mm). Its curvature is the
# change of the thickness fibres' rotation from one end to the other per unit reference
# length (1/mm), each fibre fitted on the nodes of a section ±`spacing` mm wide
# (`hydrofold.bilayer.measure`). Each half is measured along its centre line, away from the
# 1 mm next to the middle where the two stacks meet and 0.5 mm from the ends. The sections
# are 0.5 mm apart; on a grid coarser than 1 mm they are made half an element apart, so that
# each still holds two rows of nodes.

spacing = max(0.5, SIZE / 2)  # mm
parts = {"thin half": Part((-9.5, 0.0), (-1.0, 0.0), half_width=1.0, spacing=spacing),
         "thick half": Part((1.0, 0.0), (9.5, 0.0), half_width=1.0, spacing=spacing)}

# ## Water uptake and the strip through time
#
# `water_actuation(geometry, parts, MODEL)` puts the plate into water at t = 0: both the top
# and the bottom face are wet (C = C0 = 4.2 mol/L there; no flux elsewhere, and the PPGDMA
# takes no water), and the rigid motions are removed by a 3-2-1 support at the centre. Its
# `advance_to(t)` brings the water to time t, then moves λs from its last value to the new
# one by continuation (Newton from the previous equilibrium: the strip has no inertia, it is
# quasi-static in t) and records each part's curvature (on the plate: of the thin solid its
# mid-surface describes). `run_with_snapshots` does that for every output time, prints a
# line per time and draws the deformed strip at the snapshot times (pyvista, off-screen).
#
# The output times are graded, since the uptake is fast at first; the run stops at `UNTIL`.
# The last state is always drawn.

times = [t for t in [2.0, 5.0, 10.0, 20.0, 40.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0]
         if t < UNTIL] + [UNTIL]  # s
snapshot_times = {20.0, 60.0, 240.0, times[-1]}
strip = water_actuation(geometry, parts, MODEL)
strip.run_with_snapshots(times, OUT, "S strip", snapshot_times)

# ## Results
#
# `write_actuation` writes the CSV and plots each half's curvature against time, each
# normalised by its last value, next to the 1D model of Eq. 9 for a strip with that half's
# stack (`curvature(t, h1, h2)`: PEGDA h1 on PPGDMA h2, in mm). The signs differ in the
# CSV: the halves bend to opposite sides. `destroy` frees the PETSc solvers.

analytic = {"thin half": (0.051, 0.584), "thick half": (0.102, 0.533)}  # h1, h2 (mm)
models = {name: (lambda t, h=h: curvature(t, *h)) for name, h in analytic.items()}
write_actuation(OUT, strip.records, models, "S strip: the thin half first")
if rank0:
    print(f"wrote {OUT / 'actuation.csv'}, {OUT / 'curvature.png'} and snapshots")
strip.destroy()
