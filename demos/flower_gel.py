# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A closing hydrogel flower (first paper, FIG. 6)
#
# Six petals around a centre, a hinge across each petal's root: the fold line of FIG. 6(a).
# The centre and the petals are inert (film in both layers), each hinge is a 0.8 mm strip of
# the swelling bilayer with its gel on top, so that as μ is lowered each hinge bends upwards
# and the petals rise: the flower closes. The mesh keeps the six-fold symmetry, so every petal
# closes by the same angle (`folds.csv` measures two of them).
#
# Geometry and every value the paper leaves open (how "multilayer" is read):
# geometries/flower-gel.toml. Units: mm, MPa, mJ, μ in kT. (`flower` is the second paper's
# PEGDA flower, demos/flower.py.)
#
# ## Running it
#
# `env/run python3 demos/flower_gel.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run flower-gel`; on two ranks `env/run mpirun -n 2
# python3 demos/flower_gel.py`. Environment variables (hydrofold/demo.py):
# `HYDROFOLD_DEMO_CI=1` runs the coarse CI scene (scenes/flower-gel-ci.toml),
# `HYDROFOLD_DEMO_MU_END` stops the path earlier, `HYDROFOLD_DEMO_OUT` the folder (default
# `results/demo-flower-gel`).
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
# The scene (scenes/flower-gel.toml) lowers μ from −0.01 to −0.03 with the centre held by a
# support that leaves the plate's mirrors free (`midplanes`); every state it keeps is checked
# for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("flower-gel")
status = run_scene(scene, out)

# ## The closing angle
#
# The petals' dihedral angle across their hinges against μ is `folds.png`; positive is a
# valley seen from the top face: the petal rising.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    print(f"petals closed by {angles['petal0']:+.1f}° (and {angles['petal1']:+.1f}°); "
          f"results in {out}")
