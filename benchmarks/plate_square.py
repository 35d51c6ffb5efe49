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

from hydrofold.model import rigid_support
from hydrofold.plate import PlateSettings, PlateSolid, mesh_midsurface
from hydrofold.scene import load_scene
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.snes import EnergyMinimiser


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

    scene = load_scene("square-ci")
    geometry = scene.geometry
    if args.norim:
        geometry = dataclasses.replace(geometry, rims=[])
    geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
        geometry.mesh, structured=False, size=args.size, rim_size=args.rim_size,
        symmetry=["x=0", "y=x"]))
    start = time.perf_counter()
    surface = mesh_midsurface(geometry)
    solid = PlateSolid(surface, scene.materials,
                       PlateSettings(z_points=args.z_points, penalty=args.penalty,
                                     quadrature_degree=args.quadrature_degree))
    minimiser = EnergyMinimiser(solid.energy, solid.u,
                                rigid_support(solid.V, (0.0, 0.0, 0.0), 1.0), prefix="plate_")
    ready = time.perf_counter()
    settings = dataclasses.replace(scene.settings.loading.continuation(), load_end=args.mu_end)
    path = Continuation(solid, minimiser, settings, length_scale=geometry.thickness).run()
    done = time.perf_counter()
    dofs = solid.W.dofmap.index_map.size_global * solid.W.dofmap.index_map_bs
    print(json.dumps({
        "size": args.size, "rim_size": args.rim_size, "rims": not args.norim,
        "z_points": args.z_points, "penalty": args.penalty,
        "quadrature_degree": args.quadrature_degree,
        "cells": surface.mesh.topology.index_map(2).size_global, "dofs": dofs,
        "setup_s": round(ready - start, 1), "path_s": round(done - ready, 1),
        "failure": path.failure.reason if path.failure else None,
        "critical": [[c.load_c, c.kind, c.multiplicity, c.switched]
                     for c in path.critical_points],
        "rows": [[r.kind, r.load, r.iterations, r.negative_eigenvalues]
                 for r in path.records]}))


if __name__ == "__main__":
    main()
