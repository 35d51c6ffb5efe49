# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # A paper airplane (first paper, FIG. 5)
#
# A flat 16 × 12 mm dart whose folds come from the material distribution alone: the panels are
# inert (film in both layers), the creases are 1 mm strips of the swelling bilayer. A bilayer
# bends towards its gel as the gel deswells, so a crease with the gel below (the paper's
# stack) folds as a mountain seen from the top and one with the layers swapped (gel on top:
# the paper's top and bottom views differ there) as a valley. The keel is a valley, the two
# wing creases are mountains: lowering μ, the dart folds its body up and its wings back down,
# as a paper airplane is folded.
#
# Geometry and every value the paper leaves open: geometries/airplane.toml (outline, crease
# width and places, why there are no rims). Units: mm, MPa, mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/airplane.py` (the whole path to μ = −0.03, minutes:
# benchmarks/RESULTS.md), or `hydrofold run airplane`; on two ranks `env/run mpirun -n 2
# python3 demos/airplane.py`. Environment variables (hydrofold/demo.py): `HYDROFOLD_DEMO_CI=1`
# runs the coarse CI scene (scenes/airplane-ci.toml), `HYDROFOLD_DEMO_MU_END` stops the path
# earlier, `HYDROFOLD_DEMO_OUT` the folder (default `results/demo-airplane`).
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
# The scene (scenes/airplane.toml) lowers μ from −0.01 to −0.03 with the centre held by a
# support that leaves the plate's mirrors free (`midplanes`); every state it keeps is checked
# for stability (no negative eigenvalue of the tangent stiffness).

scene, out = demo_scene("airplane")
status = run_scene(scene, out)

# ## The signs of the creases
#
# Positive angles in `folds.csv` are valleys seen from the top face.

if MPI.COMM_WORLD.rank == 0:
    print(run_summary(out))
    angles = final_fold_angles(out)
    kinds = {name: "valley" if a > 0 else "mountain" for name, a in angles.items()}
    print(", ".join(f"{n}: {kinds[n]} {a:+.1f}°" for n, a in angles.items())
          + f"; results in {out}")
