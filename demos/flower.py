# # Two-set sequential flower (second paper, Fig. 7B)
#
# Eight petals on a PPGDMA sheet with PEGDA on top: 51 µm on the even petals, 102 µm on the
# odd ones (`geometries/flower.toml`, which documents every choice). In water the thin set
# curls first and to a smaller final curvature, the thick set later and further. Same
# machinery as `demos/s_strip.py`: water uptake in dolfinx → eigenstretch → elastic plate.
#
# Run with `env/run python3 demos/flower.py [--size MM] [--out DIR]`. Writes
# `actuation.csv`, `curvature.png` (each set's mean curvature against time, with the 1D model
# of Eq. 9 for its stack) and snapshots.

# +
import argparse
import dataclasses
import math
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import SequentialActuation, write_actuation
from hydrofold.geometry import load_geometry
from hydrofold.mesh import mesh_plate

# -

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--size", type=float, default=None, help="in-plane element size, mm")
parser.add_argument("--out", default="results/flower")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0

geometry = load_geometry(Path(__file__).parents[1] / "geometries" / "flower.toml")
if args.size:
    geometry = dataclasses.replace(geometry,
                                   mesh=dataclasses.replace(geometry.mesh, size=args.size))
plate = mesh_plate(geometry)

# One petal of each set is measured along its centre line, from 3 mm (clear of the centre)
# to 8.5 mm (0.5 mm from its tip): petal 0 (thin PEGDA) and petal 1 (thick), at 0° and 45°.


def petal(k: int) -> Part:
    angle = k * math.pi / 4
    direction = (math.cos(angle), math.sin(angle))
    return Part((3.0 * direction[0], 3.0 * direction[1]),
                (8.5 * direction[0], 8.5 * direction[1]), half_width=0.6)


parts = {"thin petal": petal(0), "thick petal": petal(1)}
stacks = {"thin petal": (0.051, 0.584), "thick petal": (0.102, 0.533)}  # h1, h2 (mm)
flower = SequentialActuation(plate, parts)
times = [5.0, 15.0, 30.0, 60.0, 90.0, 120.0, 180.0, 240.0, 360.0, 600.0]
snapshot_times = {30.0, 90.0, 600.0}

flower.run_with_snapshots(times, out, "flower", snapshot_times)

models = {name: (lambda t, h=h: curvature(t, *h)) for name, h in stacks.items()}
write_actuation(out, flower.records, models, "Flower: thin petals first, thick ones further")
if rank0:
    print(f"wrote {out / 'actuation.csv'}, {out / 'curvature.png'} and snapshots")
flower.destroy()
