"""Refinement study of the square's first buckling threshold mu_c (inertia change).

    env/run python3 benchmarks/square_refinement.py [--levels 0.5x1 0.25x1 ...]
        [--scene square-ci|square-beam-ci] [--out FILE]

Each level "SIZExCELLS" meshes the square of the scene's geometry (square-ci:
geometries/square.toml, band rims; square-beam-ci: geometries/square-beam.toml) with a
structured grid of SIZE mm and CELLS hexahedra through each layer, follows the symmetric
path from mu0 without branch switching until the first inertia change, and bisects mu_c to
1e-7. Results (mu_c, dofs, Newton iterations, wall time) go to --out (default
benchmarks/results/square_refinement.json) and are summarised in benchmarks/RESULTS.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.io import atomic
from hydrofold.mesh import mesh_plate
from hydrofold.problem import build_problem
from hydrofold.scene import load_scene
from hydrofold.solver.continuation import Continuation
from hydrofold.timing import TIMINGS


def threshold(size: float, cells: int, mu_end: float, scene_name: str = "square-ci") -> dict:
    scene = load_scene(scene_name)
    geometry = scene.geometry
    geometry = dataclasses.replace(
        geometry,
        mesh=dataclasses.replace(geometry.mesh, size=size),
        layers=[dataclasses.replace(layer, cells=cells) for layer in geometry.layers],
    )
    TIMINGS.seconds.clear()
    start = time.perf_counter()
    problem = build_problem(mesh_plate(geometry), scene.materials, scene.settings.support,
                            prefix=f"ref{size}x{cells}_")
    solid, minimiser = problem.solid, problem.minimiser
    settings = dataclasses.replace(scene.settings.loading.continuation(), load_end=mu_end,
                                   switch_branch=False, bisection_tol=1e-7)
    path = Continuation(solid, minimiser, settings, length_scale=geometry.thickness,
                        rigid_motions=problem.rigid_motions)
    first = {}

    def stop_after_first(point, modes):
        first.update(dataclasses.asdict(point))
        raise StopIteration

    path.on_critical = stop_after_first
    try:
        path.run()
    except StopIteration:
        pass
    return {
        "size_mm": size, "cells_per_layer": cells,
        "dofs": solid.V.dofmap.index_map.size_global * 3,
        "mu_c": first.get("load_c"), "bracket": first.get("bracket"),
        "kind": first.get("kind"), "multiplicity": first.get("multiplicity"),
        "newton_iterations": path.total_iterations,
        "wall_seconds": round(time.perf_counter() - start, 1),
        "timings": TIMINGS.as_dict(),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--levels", nargs="+", default=["0.5x1", "0.5x2", "0.25x1", "0.25x2"])
    parser.add_argument("--mu-end", type=float, default=-0.0107)
    parser.add_argument("--scene", default="square-ci",
                        help="the square scene whose geometry is refined (square-beam-ci: "
                             "beam rims, whose own mesh is the grid along the outline)")
    parser.add_argument("--out", default="benchmarks/results/square_refinement.json")
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    out = Path(args.out)
    results = json.loads(out.read_text())["levels"] if out.exists() else []
    for level in args.levels:
        size, cells = level.split("x")
        result = threshold(float(size), int(cells), args.mu_end, args.scene)
        results = [r for r in results
                   if (r["size_mm"], r["cells_per_layer"]) != (float(size), int(cells))]
        results.append(result)
        if comm.rank == 0:
            print(json.dumps({k: v for k, v in result.items() if k != "timings"}), flush=True)
            atomic.write_text(out, json.dumps({
                "command": "env/run python3 benchmarks/square_refinement.py --levels "
                           + " ".join(args.levels) + f" --scene {args.scene} --out {args.out}",
                "machine": f"{platform.node()} ({platform.machine()}), {comm.size} rank(s)",
                "date": time.strftime("%Y-%m-%d"),
                "levels": results,
            }, indent=2) + "\n")


if __name__ == "__main__":
    main()
