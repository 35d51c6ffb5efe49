"""The rimmed square on the plate model and on the 3D solid, side by side in one run: the
first critical point, the folded corner and the wall time of each.

    env/run python3 benchmarks/plate_vs_solid.py [--mu-end MU] [--plate SIZE RIM_SIZE]
        [--solid SIZE] [--solid-rim-size RIM_SIZE] [--out FILE]

Both run the scene square-ci (its materials, steps, 3-2-1 support) to ``--mu-end`` on meshes
that keep the square's D4 symmetry: the plate (benchmarks/plate_square.py) on triangles of
SIZE mm, RIM_SIZE near the rims; the solid (`hydrofold run`, one Q2 hexahedron per layer)
on the structured grid of SIZE mm (the rim band exactly its cells), or with
--solid-rim-size on an unstructured D4 mesh of SIZE, RIM_SIZE at the rims (its band the
cells whose midpoints lie in it). The error of μ_c − μ0 is
against the 3D solid's converged value (REFERENCE_DMU_C, benchmarks/RESULTS.md, first
table: Richardson over the structured grids); the folded shape is compared at the corners
and side midpoints of the mid-surface (the solid's nodes at mid-thickness): the largest
distance between the two deformed positions, under the D4 image of the plate's state
closest to the solid's (both break the square's symmetry the same way up to the group),
relative to the plate's size (10 mm). Prints one JSON object (and writes it to --out).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from plate_square import SAMPLES, run_plate

from hydrofold.io.atomic import write_text
from hydrofold.plate import PlateSettings
from hydrofold.run import run_scene
from hydrofold.scene import load_scene
from hydrofold.symmetry import symmetry_group

#: μ_c − μ0 of the rimmed square on the 3D solid, converged in the mesh (RESULTS.md).
REFERENCE_DMU_C = -3.828e-4
MU0 = -0.01
PLATE_SIZE = 10.0  # mm


def run_solid(size: float, rim_size: float | None, mu_end: float) -> dict:
    """square-ci on the 3D solid to ``mu_end`` (a temporary results folder) on the
    structured grid of ``size`` (mm) or, with a ``rim_size``, the unstructured D4 mesh: dofs,
    wall time (s), critical points and the corner's mid-thickness displacement at the end."""
    mesh = [("geometry.mesh.size", size)]
    if rim_size is not None:
        mesh += [("geometry.mesh.structured", False), ("geometry.mesh.rim_size", rim_size),
                 ("geometry.mesh.symmetry", ["x=0", "y=x"])]
    points = {f"p{i}": list(p) for i, p in enumerate(SAMPLES)}
    scene = load_scene("square-ci", [*mesh, ("loading.mu_end", mu_end),
                                     ("output.animation", False), ("geometry.points", points),
                                     ("output.track", list(points))])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "solid"
        start = time.perf_counter()
        status = run_scene(scene, out, progress=False)
        wall = time.perf_counter() - start
        run = json.loads((out / "run.json").read_text())
        critical = json.loads((out / "critical.json").read_text())
        rows = np.genfromtxt(out / "path.csv", delimiter=",", names=True, dtype=None,
                             encoding="utf-8")
    last = rows[-1]
    return {"size": size, "rim_size": rim_size, "structured": rim_size is None,
            "state": status["state"],
            "dofs": run["size"]["dofs"], "wall_s": round(wall, 1),
            "critical": [[c["mu_c"], c["kind"], c["multiplicity"], c["switched"]]
                         for c in critical],
            "tracked": [[float(last[f"{name}_u{c}_mm"]) for c in "xyz"] for name in points]}


def shape_gap(plate: list, solid: list) -> float:
    """The largest distance (mm) between the deformed SAMPLES of two states, the first
    replaced by its D4 image (g φ(g⁻¹ X)) that comes closest to the second."""
    X = np.array(SAMPLES)
    plate_x = np.column_stack([X, np.zeros(len(X))]) + np.array(plate)
    solid_x = np.column_stack([X, np.zeros(len(X))]) + np.array(solid)
    gaps = []
    for g in symmetry_group(["x=0", "y=x"]).elements:
        G = np.eye(3)
        G[:2, :2] = g.matrix
        source = [int(np.argmin(np.linalg.norm(X - p @ g.matrix, axis=1))) for p in X]
        image = plate_x[source] @ G.T  # the image state at p is g φ(g⁻¹ p)
        gaps.append(np.linalg.norm(image - solid_x, axis=1).max())
    return float(min(gaps))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mu-end", type=float, default=-0.0112)
    parser.add_argument("--plate", type=float, nargs=2, default=(1.0, 0.5),
                        metavar=("SIZE", "RIM_SIZE"))
    parser.add_argument("--solid", type=float, default=0.25, metavar="SIZE")
    parser.add_argument("--solid-rim-size", type=float, metavar="RIM_SIZE")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    if not args.mu_end < MU0:
        parser.error(f"--mu-end must be below mu0 = {MU0}, got {args.mu_end}")

    start = time.perf_counter()
    plate = run_plate(*args.plate, args.mu_end, PlateSettings())
    plate["wall_s"] = round(time.perf_counter() - start, 1)
    solid = run_solid(args.solid, args.solid_rim_size, args.mu_end)
    for result in (plate, solid):
        first = result["critical"][0][0] if result["critical"] else None
        result["dmu_c_error"] = (None if first is None
                                 else (first - MU0) / REFERENCE_DMU_C - 1)
    report = {"mu_end": args.mu_end, "plate": plate, "solid": solid,
              "shape_gap_over_size": shape_gap(plate["tracked"], solid["tracked"]) / PLATE_SIZE,
              "speedup": solid["wall_s"] / plate["wall_s"]}
    text = json.dumps(report)
    print(text)
    if args.out:
        write_text(args.out, text + "\n")


if __name__ == "__main__":
    main()
