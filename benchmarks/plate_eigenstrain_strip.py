"""The narrow PEGDA/PPGDMA strip on the plate model against Eq. (10) and the 3D solid.

A 20 × 0.635 mm strip, 51 µm PEGDA on 584 µm PPGDMA (Table 1's E1, E2, ν = 0.49), its PEGDA
swollen uniformly by λs (``--stretch``; default the paper's equilibrium (1 + ΩC0)^(1/3)) on
the plate model, for each through-thickness point count (``--z-points``) and metric order
(``--metric-orders``). The curvature is the circle fit of the deformed centre line; per
reference length it is the fitted circle's turn between the centre line's first and last
node over their reference distance, the measure of the 3D strip
FEM (benchmarks/results/bilayer_strip_fem.json, ``validation.paper.equilibrium``: the
rotation of the thickness fibres per reference length, 1.300 × Eq. 10).

    env/run python3 benchmarks/plate_eigenstrain_strip.py [--size 0.25] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, final_curvature
from hydrofold.bilayer.layers import LayerMaterials
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape
from hydrofold.io.atomic import atomic_path
from hydrofold.plate import mesh_midsurface
from hydrofold.problem import build_plate_problem
from hydrofold.scene import Support
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.settings import BlendControl, PlateSettings

H1, H2, LENGTH = 0.051, 0.584, 20.0
REFERENCE = Path(__file__).parent / "results" / "bilayer_strip_fem.json"


def curl(stretch: float, size: float, z_points: int, metric_order: int, width: float
         ) -> dict:
    """The strip (``width`` mm) swollen to ``stretch`` on the plate: its curvatures (of the
    centre line) and cost."""
    start = time.perf_counter()
    geometry = PlateGeometry(
        name="strip", outline=Shape(kind="rectangle", width=LENGTH, height=width),
        layers=[Layer("passive", "ppgdma", H2), Layer("active", "pegda", H1)],
        mesh=MeshSize(size=size, structured=False))
    problem = build_plate_problem(
        mesh_midsurface(geometry), LayerMaterials.of(TABLE1).by_name(), Support(kind="rigid"),
        "strip_", settings=PlateSettings(z_points=z_points, metric_order=metric_order))
    solid = problem.solid
    target = np.ones(solid.points)
    target[z_points:2 * z_points] = stretch  # the PEGDA slice's points
    solid.retarget({solid.groups[0]: target})
    path = Continuation(solid, problem.minimiser, BlendControl().continuation(),
                        length_scale=geometry.thickness, rigid_motions=problem.rigid_motions)
    result = path.run(start_converged=True)
    V, dofs = solid.W.sub(0).collapse()
    X = V.tabulate_dof_coordinates()[:, :2]
    u = solid.u.x.array[dofs].reshape(-1, 3)
    # The nodes within 1 % of the width of the centre line: an unstructured mesh may have
    # few nodes on it (the 0.5 mm strip: only its two ends).
    line = np.abs(X[:, 1]) < 0.02 * width
    order = np.argsort(X[line, 0])
    X0 = X[line, 0][order]
    x, z = (X[line, 0] + u[line, 0])[order], u[line, 2][order]
    c = np.linalg.lstsq(np.column_stack([x, z, np.ones_like(x)]), -(x**2 + z**2),
                        rcond=None)[0]
    kappa = 1.0 / np.sqrt(c[0] ** 2 / 4 + c[1] ** 2 / 4 - c[2])
    # The turn of the fitted circle's radius between the first and last node, per reference
    # length between them: the fibres' rotation per reference length.
    turn = np.unwrap(np.arctan2(z + 0.5 * c[1], x + 0.5 * c[0]))
    per_reference = abs(turn[-1] - turn[0]) / (X0[-1] - X0[0])
    stretch_mid = per_reference / kappa
    eq10 = final_curvature(H1, H2, TABLE1.E1, TABLE1.E2, stretch)
    row = {"width_mm": width, "z_points": z_points, "metric_order": metric_order,
           "size_mm": size,
           "converged": result.converged, "iterations": result.iterations,
           "dofs": solid.u.function_space.dofmap.index_map.size_global * 3,
           "circle_fit_per_mm": kappa, "centre_line_stretch": stretch_mid,
           "per_reference_length_per_mm": per_reference, "eq10_per_mm": eq10,
           "per_reference_length_over_eq10": per_reference / eq10,
           "wall_seconds": round(time.perf_counter() - start, 1)}
    path.destroy()
    problem.destroy()
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stretch", type=float, default=TABLE1.equilibrium_stretch)
    parser.add_argument("--size", type=float, default=0.25, help="triangle size (mm)")
    parser.add_argument("--z-points", type=int, nargs="+", default=[2, 4])
    parser.add_argument("--metric-orders", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--widths", type=float, nargs="+", default=[0.635],
                        help="strip widths (mm); the 3D width study: 0.5, 1, 2, 5")
    parser.add_argument("--out", type=Path, help="write the rows as JSON here")
    args = parser.parse_args(argv)
    if not args.stretch > 0 or not args.size > 0 or min(args.z_points) < 1 or not set(
            args.metric_orders) <= {1, 2} or not min(args.widths) > 0:
        print("plate_eigenstrain_strip: --stretch, --size and --widths must be > 0, "
              "--z-points >= 1, --metric-orders 1 or 2", file=sys.stderr)
        return 2
    reference = json.loads(REFERENCE.read_text())
    solid = reference["validation"]["paper"]["equilibrium"]
    rows = [curl(args.stretch, args.size, z, m, w) for w in args.widths for z in args.z_points
            for m in args.metric_orders]
    if MPI.COMM_WORLD.rank == 0:
        print(f"3D solid (bilayer_strip_fem.json): {solid['measures']['interior']:.4f}/mm per "
              f"reference length, {solid['fem_over_eq10']['interior']:.4f} x Eq. 10")
        for r in rows:
            print(f"width {r['width_mm']} mm, z_points {r['z_points']} metric_order "
                  f"{r['metric_order']}: "
                  f"{r['per_reference_length_per_mm']:.4f}/mm per reference length, "
                  f"{r['per_reference_length_over_eq10']:.4f} x Eq. 10 (circle fit "
                  f"{r['circle_fit_per_mm']:.4f}, centre line x{r['centre_line_stretch']:.4f}"
                  f"), {r['iterations']} Newton iterations, {r['wall_seconds']} s")
        if args.out is not None:
            with atomic_path(args.out) as tmp:
                tmp.write_text(json.dumps({"rows": rows, "solid": solid["fem_over_eq10"],
                                           "solid_widths": reference.get("widths"),
                                           "command": " ".join(sys.argv)}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
