# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A bent row of holes as a bent fold line
#
# The square of demos/hole_row_straight.py with its row of holes bent into a shallow V (two
# legs 12.4° off the y axis meeting at x = 0.9 mm). A crease with a kink cannot fold with flat
# panels on both sides of it; this demo shows what the plate does with such a design: the
# dihedral still concentrates along the bent row.
#
# Geometry and every value the paper leaves open: geometries/hole-row-bent.toml. Units: mm,
# MPa, mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/hole_row_bent.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run hole-row-bent`; on two ranks `env/run mpirun -n 2
# python3 demos/hole_row_bent.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene (scenes/hole-row-bent-ci.toml),
# `HYDROFOLD_DEMO_MU_END` stops the path earlier, `HYDROFOLD_DEMO_OUT` the folder (default
# `results/demo-hole-row-bent`).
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
# The scene (scenes/hole-row-bent.toml) lowers μ from −0.01 to −0.03 with the centre held by a
# support that leaves the plate's mirrors free (`midplanes`); every state it keeps is checked
# for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("hole-row-bent")
status = run_scene(scene, out)

# ## Where it folds
#
# `folds.csv` measures the dihedral across the bent row (a polyline fold) and across two
# control lines in the panels; its hinge columns give the fitted hinge against the row.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    print(f"bent row {angles['row']:+.1f}°, panels {angles['panel_left']:+.1f}° and "
          f"{angles['panel_right']:+.1f}°; results in {out}")
