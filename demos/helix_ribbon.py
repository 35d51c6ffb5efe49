# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Helix ribbon (second paper, Fig. 6B)
#
# A 25.5 × 3 mm PPGDMA ribbon, 0.3 mm thick, carries 1 mm wide PEGDA stripes (51 µm) on its
# top face at 45° to its axis (`geometries/helix-ribbon.toml`, which documents every
# choice). Each swelling stripe bends the ribbon about the stripe's own width direction,
# which, seen from the ribbon's axis, is bending and twist at once: the ribbon coils into a
# helix.
#
# The model is that of `demos/s_strip.py`: water diffuses in dolfinx into the PEGDA cells
# (one-way coupling), its concentration C (mol/L) sets the eigenstretch
# λs = (1 + ΩC)^(1/3), and the elastic ribbon (ν = 0.49, large rotations) is brought to
# equilibrium at each output time. Units: mm, MPa, s, mol/L, degrees.
#
# What is new here is the measure. The fibre-rotation curvature of a part
# (`Part.curvature`) only sees the rotation in the plane of the axis and the thickness; a
# coiling ribbon also turns about its axis. So the ribbon's frame is followed section by
# section (`Part.rates`: twist, bending and in-plane curvature per unit length) and turned
# into the helix they describe (`Part.helix`: radius, pitch, and the angle between the
# ribbon's axis and the helix's).
#
# ## Running it
#
# `env/run python3 demos/helix_ribbon.py`, on two ranks `env/run mpirun -n 2 python3
# demos/helix_ribbon.py`, or as a notebook (jupytext). Options are environment variables:
#
# - `HYDROFOLD_DEMO_MODEL`: `solid` (default: the 3D solid, the water diffusing in dolfinx)
#   or `plate` (the plate model, `hydrofold.plate`, the water across each PEGDA layer by Eq. 3):
#   on the plate the whole run takes about 4 min (0.5 mm), twist and bending 3-4 % above
#   the solid's, radius and pitch within 1 % (benchmarks/RESULTS.md, "Water on the plate");
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default 0.5 (the geometry file's);
#   `1` is the coarsest the helix measure holds. Coarser is not faster: the first output
#   time, the jump from the dry ribbon, costs hundreds of Newton iterations on any grid
#   (about 20 min at 1 mm to 5 s on the 2-core machine, 2026-12-16; 41 min for the whole
#   run at 0.5 mm, docs/bilayer.md);
# - `HYDROFOLD_DEMO_UNTIL`: last time in water (s), default 600;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/helix-ribbon`.
#
# It writes `helix.csv` (time, twist, bending, in-plane curvature, axial stretch, helix
# radius, pitch and angle), `actuation.csv` and `curvature.png` (the fibre-rotation
# curvature of the ribbon) and `snapshot_t<time>s.png` pictures of the deformed ribbon.

# +
import os
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.plate_water import water_actuation
from hydrofold.bilayer.sequential import write_actuation
from hydrofold.geometry import load_geometry
from hydrofold.io.render import gather_deformed_grid, render_snapshot
from hydrofold.io.tables import write_csv

# -

SIZE = float(os.environ.get("HYDROFOLD_DEMO_SIZE", "0.5"))  # mm
UNTIL = float(os.environ.get("HYDROFOLD_DEMO_UNTIL", "600"))  # s
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/helix-ribbon"))
MODEL = os.environ.get("HYDROFOLD_DEMO_MODEL", "solid")  # or "plate"
rank0 = MPI.COMM_WORLD.rank == 0

# ## The ribbon
#
# Eleven stripes, one region repeated along a row, turn the 51 µm top layer into PEGDA on a
# 250 µm PPGDMA support; the mesh follows the stripes' oblique boundaries
# (`mesh.conform_regions`). `load_geometry("helix-ribbon", size=SIZE)` reads the file from
# `geometries/` with the element size replaced; the actuation below meshes and distributes
# it (the plate's mid-surface in triangles, or the solid's hexahedra).

geometry = load_geometry("helix-ribbon", size=SIZE)

# ## What is measured
#
# One part: the ribbon's axis, 2 mm short of each end (four stripe periods either side of
# the centre), over the middle 2 mm of its 3 mm width. Sections are 0.5 mm apart, or half
# an element on grids coarser than 1 mm (each must hold two rows of nodes).

half = geometry.outline.width / 2 - 2.0  # mm
parts = {"ribbon": Part((-half, 0.0), (half, 0.0), half_width=1.0,
                        spacing=max(0.5, SIZE / 2))}

# ## Water uptake and the ribbon through time
#
# `water_actuation(geometry, parts, MODEL)` wets the top and bottom faces at t = 0, holds
# the rigid motions by a 3-2-1 support at the centre, and `advance_to(t)` brings the water to
# t, updates λs and finds the new equilibrium from the last one; it returns a record (mean
# concentration, Newton iterations, the parts' fibre-rotation curvatures; all measured on
# `displacement`, the solid's or the thin solid the plate describes). After each time the
# loop below also
# measures the frame's rates and the helix, and draws the ribbon at the snapshot times and
# at the last one: `gather_deformed_grid` is collective (every rank sends its cells to
# rank 0), `render_snapshot` draws on rank 0 only.

times = [t for t in [5.0, 10.0, 20.0, 40.0, 60.0, 120.0, 240.0] if t < UNTIL] + [UNTIL]  # s
snapshot_times = {20.0, 60.0, times[-1]}
ribbon = water_actuation(geometry, parts, MODEL)
rows = []

for t in times:
    start = time.perf_counter()
    record = ribbon.advance_to(t)
    twist, bending, in_plane = parts["ribbon"].rates(ribbon.displacement)  # 1/mm
    helix = parts["ribbon"].helix(ribbon.displacement)
    rows.append([t, twist, bending, in_plane, helix.stretch, helix.radius, helix.pitch,
                 helix.angle])
    if rank0:
        print(f"t = {t:6.1f} s: twist {twist:+.4f}/mm, bending {bending:+.4f}/mm, in-plane "
              f"{in_plane:+.4f}/mm -> helix radius {helix.radius:.2f} mm, pitch "
              f"{helix.pitch:.2f} mm, angle {helix.angle:.1f} deg; mean C "
              f"{record.mean_concentration:.3f} mol/L ({record.newton_iterations} Newton its, "
              f"{time.perf_counter() - start:.1f} s)", flush=True)
    if t in snapshot_times:
        grid = gather_deformed_grid(ribbon.displacement)
        if rank0:
            render_snapshot(OUT / f"snapshot_t{t:05.0f}s.png", grid, f"helix ribbon, t = {t:g} s")

# ## Results
#
# The helix through time (`write_csv`: every rank holds the same rows, rank 0 of the
# communicator writes), and the fibre-rotation curvature as for the other sequential demos
# (`write_actuation`, without a 1D model: the stripes are oblique).

header = ["time_s", "twist_per_mm", "bending_per_mm", "in_plane_curvature_per_mm",
          "axial_stretch", "helix_radius_mm", "helix_pitch_mm", "helix_angle_deg"]
write_csv(OUT / "helix.csv", header, rows, comm=MPI.COMM_WORLD)
write_actuation(OUT, ribbon.records, title="Helix ribbon: fibre-rotation curvature")
if rank0:
    print(f"wrote {OUT / 'helix.csv'}, {OUT / 'actuation.csv'}, {OUT / 'curvature.png'} "
          "and snapshots")
ribbon.destroy()
