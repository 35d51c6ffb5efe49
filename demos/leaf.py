# # Curved leaf with graded PEGDA (second paper, Fig. 6C)
#
# A PPGDMA leaf carries PEGDA on its top face whose thickness grows from the tip to the base
# in four steps, 25, 51, 76 and 102 µm (a grayscale gradient; `geometries/leaf.toml`, which
# documents every choice). In water the tip, with the thinnest PEGDA, curls first; the
# thicker steps follow one after the other and finally bend further: the leaf ends with a
# curvature that grows from tip to base. Water diffuses in dolfinx into the PEGDA cells
# (one-way coupling), its concentration sets the eigenstretch λs = (1 + ΩC)^(1/3), and the
# elastic leaf (ν = 0.49, large rotations) is solved at each output time.
#
# Run with `env/run python3 demos/leaf.py [--size MM] [--out DIR]` (`--size 1` for a quick
# look). Writes `actuation.csv` (time, curvature of each step, PEGDA mean concentration),
# `curvature.png` (FEM against the 1D model of Eq. 9 for each step) and snapshots.

# +
import argparse
import dataclasses
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import SequentialActuation, write_actuation
from hydrofold.geometry import load_geometry
from hydrofold.mesh import mesh_plate

# -

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--size", type=float, default=0.5, help="in-plane element size, mm")
parser.add_argument("--out", default="results/leaf")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0

# The geometry file is the whole description; only the element size is overridden here.

geometry = load_geometry(Path(__file__).parents[1] / "geometries" / "leaf.toml")
geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(geometry.mesh, size=args.size))
plate = mesh_plate(geometry)

# Each step's curvature: the change of the thickness fibres' rotation along the leaf's axis,
# 0.75 mm away from the steps' boundaries and 1 mm from the tip and the base (where the
# ellipse narrows), over the middle 1.5 mm of the width.

TOTAL = geometry.thickness  # mm, the same everywhere
steps = {"25 um (tip)": (-9.0, -5.75, 0.025), "51 um": (-4.25, -0.75, 0.051),
         "76 um": (0.75, 4.25, 0.076), "102 um (base)": (5.75, 9.0, 0.102)}  # x0, x1, h1 (mm)
parts = {name: Part((x0, 0.0), (x1, 0.0), half_width=0.75) for name, (x0, x1, _) in steps.items()}
leaf = SequentialActuation(plate, parts)
times = [2.0, 5.0, 10.0, 20.0, 40.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0, 600.0]
snapshot_times = {10.0, 60.0, 240.0, 600.0}

leaf.run_with_snapshots(times, out, "leaf", snapshot_times)

# Results: a CSV and the curvature of each step against time next to the 1D model (Eq. 9)
# of a strip with that step's stack (PEGDA h1 on PPGDMA TOTAL − h1).

models = {name: (lambda t, h=h: curvature(t, h, TOTAL - h)) for name, (_, _, h) in steps.items()}
write_actuation(out, leaf.records, models, "Graded leaf: the thin tip first")
if rank0:
    print(f"wrote {out / 'actuation.csv'}, {out / 'curvature.png'} and snapshots")
leaf.destroy()
