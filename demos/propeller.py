# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A self-folding propeller (first paper, FIG. 7)
#
# Three 4 mm wide gel/film blades around a hub. Across the middle of each blade runs a fold
# line inclined to the blade's axis, made not of holes but of "a pair of rigid beams with a
# small gap" beside it (two narrow bands of the stiff rim material; the 0.6 mm of plain
# bilayer between them is the hinge). Lowering μ, every blade folds its tip down along its
# inclined hinge, all three the same way round: one handedness. The mirror image
# (geometries/propeller-left.toml, `hydrofold run propeller-left`) folds the other way round
# (tests/test_machines.py). The mesh keeps the design's three-fold rotation, so the blades
# first fold alike; at μ ≈ −0.0133 that folding loses its stability to a pair of modes that
# break the rotation, and the blades part, all still folding one way (benchmarks/RESULTS.md).
#
# Geometry and every value the paper leaves open: geometries/propeller.toml. Units: mm, MPa,
# mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/propeller.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run propeller`; on two ranks `env/run mpirun -n 2
# python3 demos/propeller.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene (scenes/propeller-ci.toml),
# `HYDROFOLD_DEMO_MU_END` stops the path earlier, `HYDROFOLD_DEMO_OUT` the folder (default
# `results/demo-propeller`).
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
# The scene (scenes/propeller.toml) lowers μ from −0.01 to −0.03 with the centre held by a
# support that leaves the plate's mirrors free (`midplanes`); every state it keeps is checked
# for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("propeller")
status = run_scene(scene, out)

# ## The blades
#
# `folds.csv` has each blade's dihedral angle across its hinge and the fitted hinge line
# against the designed one.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    print(", ".join(f"{name} {a:+.1f}°" for name, a in angles.items())
          + f"; results in {out}")
