# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A square with one corner hole (first paper, FIG. 3, third configuration)
#
# The 10 × 10 × 0.2 mm gel/film square of FIG. 2 (demos/square.py) with a 1 mm hole near one
# corner (3.5, 3.5), rims along the outline and around the hole. The paper: one predetermined
# folding line. The pattern's only mirror is the diagonal through the hole, which maps neither
# diagonal onto the other, so nothing makes the choice a coin toss: a tiny force at the corner
# (−5, 5) breaks that mirror too, and the plate folds along the same diagonal whichever its
# sign (tests/test_machines.py runs both).
#
# Geometry and every value the paper leaves open: geometries/corner-holes-1.toml. Units: mm,
# MPa, mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/corner_holes_1.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run corner-holes-1`; on two ranks `env/run mpirun
# -n 2 python3 demos/corner_holes_1.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene, `HYDROFOLD_DEMO_MU_END` stops the path
# earlier, `HYDROFOLD_DEMO_OUT` the folder (default `results/demo-corner-holes-1`).
#
# It writes what `hydrofold run` writes: `path.csv` and `tracked.png` (the four corners' u_z,
# μ_c marked), `critical.json`, `folds.csv` and `folds.png` (the dihedral angle along each
# diagonal), `sequence.png` (four μ side by side), `folding.gif`, VTX series for ParaView.

# +
from mpi4py import MPI

from hydrofold.demo import demo_scene
from hydrofold.io.summary import final_fold_angles, run_summary
from hydrofold.run import run_scene

# -

# ## The run
#
# The scene (scenes/corner-holes-1.toml) lowers μ from −0.01 to −0.03 with the centre held by
# a support that keeps both mirrors of the plate free (`midplanes`). At each critical point
# the path is bracketed, the critical mode computed and the run switches onto the stable
# branch; every state it keeps has no negative eigenvalue.

scene, out = demo_scene("corner-holes-1")
status = run_scene(scene, out)

# ## Which diagonal folded
#
# `folds.csv` has, per state, the dihedral angle across each designed fold line (positive: a
# valley seen from the film side). The diagonal that folded is the one with the larger angle
# at the end; the other stays nearly flat.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    folded = max(angles, key=lambda name: abs(angles[name]))
    print(f"folded along the {folded} ({angles[folded]:+.1f}°); results in {out}")
