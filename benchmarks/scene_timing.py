"""Wall time and its split for scenes, from their run.json (run them first, or pass --run).

    env/run python3 benchmarks/scene_timing.py --run square-ci square
    env/run mpirun -n 2 python3 benchmarks/scene_timing.py --run square-ci --out-suffix -np2

Prints one markdown row per scene: dofs, ranks, Newton iterations (total and per path
state), and seconds in mesh, JIT, Newton (of which assembly), stability assembly and
factorisation, eigen-solves, output, wall.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from mpi4py import MPI


def row(name: str, out: Path) -> str:
    run = json.loads((out / "run.json").read_text())
    status = json.loads((out / "status.json").read_text())["state"]
    t = {k: v["seconds"] for k, v in run["timings"].items()}
    states = (out / "path.csv").read_text().count("\n") - 1
    size = run["size"]
    its = size.get("iterations", {}).get("all", size.get("newton_iterations", 0))
    cells = [name, status, size["dofs"], size["ranks"], f"{its} ({its / max(states - 1, 1):.1f})",
             t.get("mesh", 0), t.get("jit", 0), t.get("newton", 0), t.get("newton_assembly", 0),
             t.get("stability_assembly", 0) + t.get("stability_factorisation", 0),
             t.get("eigen", 0), t.get("output", 0), size["wall_seconds"]]
    return "| " + " | ".join(f"{c:.1f}" if isinstance(c, float) else str(c) for c in cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--run", action="store_true", help="run the scenes first")
    parser.add_argument("--out-suffix", default="")
    args = parser.parse_args()
    rows = []
    for name in args.scenes:
        out = Path("results") / f"{name}{args.out_suffix}"
        if args.run:
            from hydrofold.run import run_scene
            from hydrofold.scene import load_scene

            run_scene(load_scene(name), out, progress=False)
        rows.append(row(name, out))
    if MPI.COMM_WORLD.rank == 0:
        print("| scene | status | dofs | ranks | Newton its (per state) | mesh | jit | newton"
              " | of which assembly | stability assembly+factor | eigen | output | wall (s) |")
        print("|" + " --- |" * 13)
        print("\n".join(rows))


if __name__ == "__main__":
    main()
