# # Square hydrogel bilayer with rolled edges (first paper, FIG. 2)
#
# A 10 × 10 × 0.2 mm bilayer (gel below, inert film above) with a stiff rim along its
# outline. Lowering the solvent chemical potential mu deswells the gel; the rims keep the
# plate nearly flat until it buckles and folds along a diagonal.
#
# Run with `env/run python3 demos/square.py` (or `env/run mpirun -n 2 python3 demos/square.py`).
# Everything here is also `hydrofold run square`; the script shows the Python API.

# +
from pathlib import Path

import numpy as np
from mpi4py import MPI

from hydrofold.run import run_scene
from hydrofold.scene import load_scene

# -

# The scene file holds geometry, materials, loading path, support and outputs
# (see docs/scenes.md); the defaults are the paper's parameters.

scene = load_scene("square")
print(f"{scene.name}: mu {scene.settings.loading.mu_start} -> {scene.settings.loading.mu_end}")

# Run the continuation: the inertia of the tangent is checked at every state; when it
# changes, mu_c is bisected, the critical mode is computed and the solution is switched
# onto the stable branch.

out = Path("results/demo-square")
status = run_scene(scene, out)

# The path and the critical points are plain files.

if MPI.COMM_WORLD.rank == 0:
    import json

    print("status:", status["state"])
    for point in json.loads((out / "critical.json").read_text()):
        print(f"critical point at mu = {point['mu_c']:.7f}: {point['kind']}, "
              f"multiplicity {point['multiplicity']}, switched: {point['switched']}")
    data = np.genfromtxt(out / "path.csv", delimiter=",", names=True, dtype=None,
                         encoding="utf-8")
    print("corner u_z (mm) at the last state:", data["corner_uz_mm"][-1])
    print(f"plot of FIG. 2(c): {out / 'tracked.png'}; ParaView: {out / 'displacement.bp'}")
