# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
# ---

# # Square hydrogel bilayer with rolled edges (first paper, FIG. 2)
#
# A 10 × 10 × 0.2 mm bilayer, a swelling gel below and an inert film above, with a stiff
# rim (the rolled edge) along its outline. The solvent's chemical potential μ (divided by
# kT) sets how much the gel swells: lowering it from μ0 = −0.01, the stress-free swollen
# state, deswells the gel, and the film above resists, so the bilayer wants to bend. The
# rims hold it in a shallow dome until it buckles into a saddle (a bifurcation), the saddle
# gives way to an asymmetric fold (a second bifurcation) whose branch soon ends: the plate
# snaps (a jump at fixed μ) and rolls up into a tube by μ = −0.03.
#
# Everything here is also `hydrofold run square`; the script shows the Python API. Units:
# mm, MPa, mJ, μ in kT.
#
# ## Running it
#
# `env/run python3 demos/square.py`, on two ranks `env/run mpirun -n 2 python3
# demos/square.py`, or as a notebook (jupytext). The whole path to −0.03 takes minutes
# (benchmarks/RESULTS.md); a smoke run stops before the first bifurcation.
# Options are environment variables:
#
# - `HYDROFOLD_DEMO_SIZE`: in-plane element size (mm), default the geometry file's 0.5,
#   the coarsest structured grid that still has cells in the 0.5 mm rims (a coarser one is
#   refused);
# - `HYDROFOLD_DEMO_MU_END`: where the path stops, default the scene's −0.03 (the paper's);
#   −0.0102 is a smoke run before the first bifurcation at about −0.0104;
# - `HYDROFOLD_DEMO_OUT`: output folder, default `results/demo-square`.
#
# It writes what `hydrofold run` writes: `path.csv`, `critical.json`, `tracked.png`
# (FIG. 2(c)), `sequence.png` (FIG. 2(b)), `run.json`, `status.json`, VTX series for
# ParaView and snapshots.

# +
import json
import os
from pathlib import Path

import numpy as np
from mpi4py import MPI

from hydrofold.run import run_scene
from hydrofold.scene import load_scene

# -

size = os.environ.get("HYDROFOLD_DEMO_SIZE")
SIZE = float(size) if size else None  # mm; None: the geometry file's
mu_end = os.environ.get("HYDROFOLD_DEMO_MU_END")
MU_END = float(mu_end) if mu_end else None  # kT; None: the scene's
OUT = Path(os.environ.get("HYDROFOLD_DEMO_OUT", "results/demo-square"))

# ## The scene
#
# A scene file holds the geometry, the materials, the loading path, the support and the
# outputs (docs/scenes.md); `load_scene("square")` finds `scenes/square.toml`, reads its
# geometry file and checks both. The materials default to the first paper's parameters.
# A variant changes settings by their keys, as `hydrofold run square --set KEY=VALUE` does:
# here the element size of its geometry and the end of its path in μ (checked like the
# files: a key that does not exist is an error).

overrides = ([("geometry.mesh.size", SIZE)] if SIZE is not None else []) + (
    [("loading.mu_end", MU_END)] if MU_END is not None else [])
scene = load_scene("square", overrides)
loading = scene.settings.loading
if MPI.COMM_WORLD.rank == 0:
    print(f"{scene.name}: mu {loading.mu_start} -> {loading.mu_end}, "
          f"{scene.geometry.mesh.size} mm grid")

# ## The continuation
#
# `run_scene` meshes the plate, sets up the total energy (gel, film and rims) and a 3-2-1
# support at the centre, and follows the equilibrium path in μ with adaptive steps. At
# every state it checks the inertia of the tangent stiffness (how many negative
# eigenvalues); when the count changes, μ_c is bisected, the critical mode is computed and
# the solution is switched onto the stable branch (a descent along the mode); where the
# path ends at a fold, the plate jumps to the state it snaps to. It writes
# into `OUT` atomically (a `.partial` folder renamed when done) and returns the status.

status = run_scene(scene, OUT)

# ## Results
#
# The path and the critical points are plain files: `critical.json` lists each critical
# point (μ_c, kind, multiplicity, whether the switch succeeded), `path.csv` has one row per
# state with the tracked corner's displacement (mm).

if MPI.COMM_WORLD.rank == 0:
    print("status:", status["state"])
    critical = json.loads((OUT / "critical.json").read_text())
    for point in critical:
        print(f"critical point at mu = {point['mu_c']:.7f}: {point['kind']}, "
              f"multiplicity {point['multiplicity']}, switched: {point['switched']}")
    if not critical:
        print("no critical point on this path")
    data = np.genfromtxt(OUT / "path.csv", delimiter=",", names=True, dtype=None,
                         encoding="utf-8")
    print("corner u_z (mm) at the last state:", data["corner_uz_mm"][-1],
          data["corner2_uz_mm"][-1])
    print("jumps at mu =", list(data["mu"][data["kind"] == "jump"]))
    print(f"FIG. 2(c): {OUT / 'tracked.png'}; ParaView: {OUT / 'displacement.bp'}")
