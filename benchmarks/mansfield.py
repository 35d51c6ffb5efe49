"""Mansfield's lenticular disc on the plate model: the threshold's error against the mesh
and against the thickness (where the finite-rotation plate leaves von Kármán's range).

    env/run python3 benchmarks/mansfield.py OUT

Runs `scenes/mansfield-disc-ci.toml` (the spherical branch through its bifurcation, no
switch) as `hydrofold run` does, into OUT/<case>: 2, 1, 0.5 and 0.25 mm triangles at
h0/R = 0.01, then h0/R = 0.05 and 0.1 on 0.5 mm (the load's steps scaled with (h0/R)², the
threshold's λs − 1). Prints per case the dofs, the wall time of the run and the errors of
the critical natural curvature κ̄_cr and of the cap's curvature there κ_cr against
:mod:`hydrofold.mansfield` (κ_cr: the centre fit of the bracket's stable end).
"""

import json
import math
import sys
from pathlib import Path

from hydrofold.cli import main
from hydrofold.io.tables import read_rows
from hydrofold.mansfield import critical_cap_curvature, critical_natural_curvature
from hydrofold.materials import linear_natural_curvature

NU, RADIUS, THIN = 0.3, 5.0, 0.05  # the scene's ν, the disc's R and h0
CASES = [(size, THIN) for size in (2.0, 1.0, 0.5, 0.25)] + [(0.5, 0.25), (0.5, 0.5)]


def run_case(out: Path, size: float, thickness: float) -> dict:
    """Run one case and return its row of the report."""
    scale = (thickness / THIN) ** 2  # λs − 1 at the threshold grows with h0²
    log_end = 1.16 * critical_natural_curvature(NU, thickness, RADIUS) * thickness / 2
    options = {"mesh.size": size, "geometry.layers.plate.thickness": thickness,
               "loading.step": 2e-5 * scale, "loading.max_step": 4e-5 * scale,
               "loading.min_step": 1e-8 * scale, "loading.bisection_tol": 1e-9 * scale,
               "loading.stretch_end": math.exp(log_end), "output.snapshots": "[]",
               "output.animation": "false"}
    arguments = [item for key, value in options.items() for item in ("--set", f"{key}={value}")]
    if main(["run", "mansfield-disc-ci", "--out", str(out), "--quiet", *arguments]) != 0:
        raise SystemExit(f"mansfield: the run in {out} failed")
    run = json.loads((out / "run.json").read_text())
    critical = json.loads((out / "critical.json").read_text())[0]
    rows = read_rows(out / "measures.csv")
    kinds = [r["kind"] for r in read_rows(out / "path.csv")]
    cap = abs(float(rows[kinds.index("bisection")]["centre_kappa1_per_mm"]))
    natural = linear_natural_curvature(critical["stretch_c"], thickness)
    return {"size_mm": size, "h0_over_R": thickness / RADIUS, "dofs": run["size"]["dofs"],
            "wall_s": run["size"]["wall_seconds"], "multiplicity": critical["multiplicity"],
            "natural_error": natural / critical_natural_curvature(NU, thickness, RADIUS) - 1,
            "cap_error": cap / critical_cap_curvature(NU, thickness, RADIUS) - 1}


if __name__ == "__main__":
    base = Path(sys.argv[1])
    print("size_mm  h0/R   dofs  wall_s  mult  kbar_cr_error  kappa_cr_error")
    for size, thickness in CASES:
        row = run_case(base / f"size{size}-h{thickness}", size, thickness)
        print(f"{row['size_mm']:7.2f}  {row['h0_over_R']:.2f}  {row['dofs']:6d}  "
              f"{row['wall_s']:6.1f}  {row['multiplicity']:4d}  "
              f"{100 * row['natural_error']:+12.3f} %  {100 * row['cap_error']:+12.3f} %",
              flush=True)
