"""The rimmed (or rimless) square of FIG. 2 on the plate model (hydrofold.plate): the first
critical points of its path, to compare with the 3D solid's (benchmarks/RESULTS.md).

    env/run python3 benchmarks/plate_square.py SIZE RIM_SIZE [--norim] [--mu-end MU]
        [--z-points N] [--penalty BETA] [--quadrature-degree Q]

The geometry of geometries/square.toml (the scene square-ci: its materials, steps and
tolerances) meshed with triangles of SIZE mm, RIM_SIZE mm near the rims, keeping the
square's D4 symmetry (one eighth meshed and copied), held by the 3-2-1 support
(hydrofold.model.rigid_support: no reaction to the swelling). The rim band's inner edge is
a mesh line, so the band is exactly 0.5 mm wide as on the solid's structured grid. Prints
one JSON line: the
mesh, the dofs, the set-up time (form compilation included) and the path's time, the
critical points (mu_c, type, multiplicity, switched) and the path's rows.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np
from mpi4py import MPI

from hydrofold.model import owned_node
from hydrofold.plate import PlateSettings, mesh_midsurface
from hydrofold.problem import build_plate_problem
from hydrofold.scene import load_scene
from hydrofold.solver.continuation import Continuation

#: Points of the square (mm) whose displacement the runs report: corners and side midpoints,
#: a set the square's D4 maps onto itself.
SAMPLES = [(5.0, 5.0), (-5.0, 5.0), (-5.0, -5.0), (5.0, -5.0),
           (5.0, 0.0), (0.0, 5.0), (-5.0, 0.0), (0.0, -5.0)]


def run_plate(size: float, rim_size: float, mu_end: float, settings: PlateSettings,
              rims: bool = True) -> dict:
    """The square of square-ci on the plate model to ``mu_end``: the mesh, dofs, set-up and
    path times (s), the critical points, the rows and the mid-surface displacement (mm) at
    the nodes nearest the SAMPLES at the last state."""
    scene = load_scene("square-ci")
    geometry = scene.geometry if rims else dataclasses.replace(scene.geometry, rims=[])
    geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
        geometry.mesh, structured=False, size=size, rim_size=rim_size,
        symmetry=["x=0", "y=x"]))
    start = time.perf_counter()
    problem = build_plate_problem(mesh_midsurface(geometry), scene.materials,
                                  scene.settings.support, prefix="plate_", settings=settings)
    solid = problem.solid
    ready = time.perf_counter()
    continuation = dataclasses.replace(scene.settings.loading.continuation(), load_end=mu_end)
    path = Continuation(solid, problem.minimiser, continuation,
                        length_scale=geometry.thickness,
                        rigid_motions=problem.rigid_motions).run()
    done = time.perf_counter()
    dofs = solid.W.dofmap.index_map.size_global * solid.W.dofmap.index_map_bs
    return {
        "size": size, "rim_size": rim_size, "rims": rims, "z_points": settings.z_points,
        "penalty": settings.penalty, "quadrature_degree": settings.quadrature_degree,
        "cells": problem.plate.mesh.topology.index_map(2).size_global, "dofs": dofs,
        "setup_s": round(ready - start, 1), "path_s": round(done - ready, 1),
        "failure": path.failure.reason if path.failure else None,
        "critical": [[c.load_c, c.kind, c.multiplicity, c.switched]
                     for c in path.critical_points],
        "rows": [[r.kind, r.load, r.iterations, r.negative_eigenvalues]
                 for r in path.records],
        "tracked": [displacement_near(solid.displacement(), (*p, 0.0)).tolist()
                    for p in SAMPLES]}


def displacement_near(u, point) -> np.ndarray:
    """The displacement (mm) of ``u`` at its node nearest ``point``, on every rank."""
    _, i = owned_node(u.function_space, point)
    value = np.zeros(3) if i is None else u.x.array[3 * i: 3 * i + 3].copy()
    return u.function_space.mesh.comm.allreduce(value, op=MPI.SUM)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("size", type=float)
    parser.add_argument("rim_size", type=float)
    parser.add_argument("--norim", action="store_true", help="the square without rims")
    parser.add_argument("--mu-end", type=float, default=-0.0106)
    parser.add_argument("--z-points", type=int, default=PlateSettings.z_points)
    parser.add_argument("--penalty", type=float, default=PlateSettings.penalty)
    parser.add_argument("--quadrature-degree", type=int,
                        default=PlateSettings.quadrature_degree)
    args = parser.parse_args()
    settings = PlateSettings(z_points=args.z_points, penalty=args.penalty,
                             quadrature_degree=args.quadrature_degree)
    print(json.dumps(run_plate(args.size, args.rim_size, args.mu_end, settings,
                               rims=not args.norim)))


if __name__ == "__main__":
    main()
