# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A butterfly (first paper, FIG. 4)
#
# A 15 × 12 mm gel/film butterfly: a body and two pairs of wings, joined along two rows of
# small holes, with rolled edges (rims) along the outline and around every hole. The paper:
# "one programmed folding line was attained by generating a number of holes along a
# predetermined path. The holes along the line enhance the stiffness along the line and only
# folding along line is permitted." Lowering μ from −0.01 to −0.03 (FIG. 4(b)), the wings fold
# down about the rows; the mesh keeps the butterfly's mirror, so both by the same angle.
#
# Geometry and every value the paper leaves open: geometries/butterfly.toml. Units: mm, MPa,
# mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/butterfly.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run butterfly`; on two ranks `env/run mpirun -n 2
# python3 demos/butterfly.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene (scenes/butterfly-ci.toml),
# `HYDROFOLD_DEMO_MU_END` stops the path earlier, `HYDROFOLD_DEMO_OUT` the folder (default
# `results/demo-butterfly`).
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
# The scene (scenes/butterfly.toml) lowers μ from −0.01 to −0.03 with the centre held by a
# support that leaves the plate's mirrors free (`midplanes`); every state it keeps is checked
# for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("butterfly")
status = run_scene(scene, out)

# ## Both wings
#
# `folds.csv` has the dihedral angle across each row (negative: a mountain seen from the film
# side, the wings go down).

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    print(f"wings {angles['wing_left']:+.1f}° and {angles['wing_right']:+.1f}°; "
          f"results in {out}")
