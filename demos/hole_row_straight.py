# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A row of holes as a fold line (first paper, FIG. 4(a))
#
# The rimmed 10 × 10 × 0.2 mm square of FIG. 2 with a row of ten small holes across its middle
# (x = 0), each with its own rolled edge. Without holes the square buckles into a saddle and
# rolls into a tube about an axis parallel to one of its sides (demos/square.py). The row
# decides the axis and the place: the paper's "holes along the line ... only folding along
# line is permitted". Lowering μ, the square folds suddenly along the row (a mountain seen
# from the film: the gel below shrinks) while the two panels stay nearly flat.
#
# Geometry and every value the paper leaves open: geometries/hole-row-straight.toml (hole size
# and spacing, rim widths, mesh). Units: mm, MPa, mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/hole_row_straight.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run hole-row-straight`; on two ranks `env/run mpirun
# -n 2 python3 demos/hole_row_straight.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene (scenes/hole-row-straight-ci.toml),
# `HYDROFOLD_DEMO_MU_END` stops the path earlier, `HYDROFOLD_DEMO_OUT` the folder (default
# `results/demo-hole-row-straight`).
#
# It writes what `hydrofold run` writes: `path.csv` and `tracked.png` (μ_c marked),
# `critical.json`, `folds.csv` and `folds.png` (the dihedral angle across each fold line
# against μ), `sequence.png` (four μ side by side), `folding.gif`, VTX series for ParaView.

# +
from mpi4py import MPI

from hydrofold.demo import demo_scene
from hydrofold.io.summary import final_fold_angles, run_summary
from hydrofold.run import run_scene

# -

# ## The run
#
# The scene (scenes/hole-row-straight.toml) lowers μ from −0.01 to −0.03 with the centre held
# by a support that leaves the plate's mirrors free (`midplanes`); every state it keeps is
# checked for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("hole-row-straight")
status = run_scene(scene, out)

# ## How sharp the fold is
#
# `folds.csv` measures the dihedral angle across the row and across two control lines in the
# middle of the panels: the row's angle grows to tens of degrees, the panels' stay a small
# fraction of it. Its hinge columns give the fitted hinge line against the row.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    print(f"row {angles['row']:+.1f}°, panels {angles['panel_left']:+.1f}° and "
          f"{angles['panel_right']:+.1f}°; results in {out}")
