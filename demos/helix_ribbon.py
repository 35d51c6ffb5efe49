# # Helix ribbon (second paper, Fig. 6B)
#
# A PPGDMA ribbon carries PEGDA stripes on its top face at 45° to its axis
# (`geometries/helix-ribbon.toml`, which documents every choice). Each swelling stripe bends
# the ribbon about the stripe's own width direction, which, seen from the ribbon's axis, is
# bending and twist at once: the ribbon coils into a helix. Water diffuses in dolfinx into the
# PEGDA cells (one-way coupling), its concentration sets the eigenstretch
# λs = (1 + ΩC)^(1/3), and the elastic ribbon (ν = 0.49, large rotations) is solved at each
# output time.
#
# The fibre-rotation curvature of a part (`Part.curvature`) only sees the rotation in the
# plane of the axis and the thickness; a coiling ribbon also turns about its axis. So the
# ribbon's frame is followed section by section (`Part.rates`: twist, bending, in-plane
# curvature per unit length) and turned into the helix they describe (`Part.helix`: radius,
# pitch, angle between the axis of the ribbon and that of the helix).
#
# Run with `env/run python3 demos/helix_ribbon.py [--size MM] [--out DIR]` (`--size 1` for a
# quick look). Writes `helix.csv` (time, twist, bending, in-plane curvature, axial stretch,
# helix radius, pitch and angle), `actuation.csv` and `curvature.png` (the fibre-rotation
# curvature of the ribbon) and snapshots.

# +
import argparse
import dataclasses
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import SequentialActuation, write_actuation
from hydrofold.geometry import load_geometry
from hydrofold.io import atomic
from hydrofold.io.render import gather_deformed_grid, render_snapshot
from hydrofold.mesh import mesh_plate

# -

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--size", type=float, default=0.5, help="in-plane element size, mm")
parser.add_argument("--out", default="results/helix-ribbon")
args = parser.parse_args()
out = Path(args.out)
rank0 = MPI.COMM_WORLD.rank == 0

# The geometry file is the whole description; only the element size is overridden here.

geometry = load_geometry(Path(__file__).parents[1] / "geometries" / "helix-ribbon.toml")
geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(geometry.mesh, size=args.size))
plate = mesh_plate(geometry)

# One part: the ribbon's axis, 2 mm short of each end (four stripe periods either side of the
# centre), over the middle 2 mm of its 3 mm width.

half = geometry.outline.width / 2 - 2.0
parts = {"ribbon": Part((-half, 0.0), (half, 0.0), half_width=1.0)}
ribbon = SequentialActuation(plate, parts)
times = [5.0, 10.0, 20.0, 40.0, 60.0, 120.0, 240.0, 600.0]
snapshot_times = {20.0, 60.0, 600.0}
rows = []

for t in times:
    start = time.perf_counter()
    record = ribbon.advance_to(t)
    twist, bending, in_plane = parts["ribbon"].rates(ribbon.solid.u)
    helix = parts["ribbon"].helix(ribbon.solid.u)
    rows.append([t, twist, bending, in_plane, helix.stretch, helix.radius, helix.pitch,
                 helix.angle])
    if rank0:
        print(f"t = {t:6.1f} s: twist {twist:+.4f}/mm, bending {bending:+.4f}/mm, in-plane "
              f"{in_plane:+.4f}/mm -> helix radius {helix.radius:.2f} mm, pitch "
              f"{helix.pitch:.2f} mm, angle {helix.angle:.1f} deg; mean C "
              f"{record.mean_concentration:.3f} mol/L ({record.newton_iterations} Newton its, "
              f"{time.perf_counter() - start:.1f} s)", flush=True)
    if t in snapshot_times:
        grid = gather_deformed_grid(ribbon.solid.u)
        if rank0:
            render_snapshot(out / f"snapshot_t{t:05.0f}s.png", grid, f"helix ribbon, t = {t:g} s")

# Results: the helix through time, and the fibre-rotation curvature as for the other scenes.

header = ("time_s,twist_per_mm,bending_per_mm,in_plane_curvature_per_mm,axial_stretch,"
          "helix_radius_mm,helix_pitch_mm,helix_angle_deg")
if rank0:
    atomic.write_text(out / "helix.csv", "\n".join(
        [header, *(",".join(f"{v:.8g}" for v in row) for row in rows)]) + "\n")
write_actuation(out, ribbon.records, title="Helix ribbon: fibre-rotation curvature")
if rank0:
    print(f"wrote {out / 'helix.csv'}, {out / 'actuation.csv'}, {out / 'curvature.png'} "
          "and snapshots")
ribbon.destroy()
