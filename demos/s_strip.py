# # Sequential "S" strip (second paper, Fig. 7A)
#
# A PPGDMA strip carries PEGDA on the bottom of its left half (51 µm) and on the top of its
# right half (102 µm) (`geometries/s-strip.toml`, which documents every choice). In water the
# thin half curls one way within about a minute, the thick half the other way over several
# minutes: an S that forms in sequence. Water diffuses in dolfinx into the PEGDA cells
# (one-way coupling), its concentration sets the eigenstretch λs = (1 + ΩC)^(1/3), and the
# elastic strip (ν = 0.49, large rotations) is solved at each output time.
#
# Run with `env/run python3 demos/s_strip.py [--size MM] [--out DIR]` (about 10 min at the
# default 0.5 mm grid on 2 cores; `--size 1` for a quick look). Writes `actuation.csv`
# (time, curvature of each half, PEGDA mean concentration), `curvature.png` (FEM against the
# 1D model of Eq. 9 for each half) and snapshots.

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
parser.add_argument("--out", default="results/s-strip")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0

# The geometry file is the whole description; only the element size is overridden here.

geometry = load_geometry(Path(__file__).parents[1] / "geometries" / "s-strip.toml")
geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(geometry.mesh, size=args.size))
plate = mesh_plate(geometry)

# Each half's curvature: the change of the thickness fibres' rotation along its centre line,
# away from the 1 mm next to the middle where the two stacks meet and 0.5 mm from the ends.

parts = {"thin half": Part((-9.5, 0.0), (-1.0, 0.0), half_width=1.0),
         "thick half": Part((1.0, 0.0), (9.5, 0.0), half_width=1.0)}
analytic = {"thin half": (0.051, 0.584), "thick half": (0.102, 0.533)}  # h1, h2 (mm)
strip = SequentialActuation(plate, parts)
times = [2.0, 5.0, 10.0, 20.0, 40.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0, 600.0]
snapshot_times = {20.0, 60.0, 240.0, 600.0}

strip.run_with_snapshots(times, out, "S strip", snapshot_times)

# Results: a CSV and the curvature of each half against time next to the 1D model (Eq. 9)
# of a strip with that half's stack. The signs differ: the halves bend to opposite sides.

models = {name: (lambda t, h=h: curvature(t, *h)) for name, h in analytic.items()}
write_actuation(out, strip.records, models, "S strip: the thin half first")
if rank0:
    print(f"wrote {out / 'actuation.csv'}, {out / 'curvature.png'} and snapshots")
strip.destroy()
