"""The machines' CI scenes on the plate model and on the 3D solid: wall time (and of it the
forms' compilation), critical points and the designed folds' final angles of each, one
JSON line per scene and model.

    env/run python3 benchmarks/machines_plate_vs_solid.py [--model plate|solid|both]
        [--set KEY=VALUE ...] [--out FILE.jsonl] SCENE...

Each scene runs as `hydrofold run` would (its own mesh, support and imperfection); on the
plate model with `model.kind = "plate"` and `geometry.mesh.structured = false` (the plate
meshes triangles with the geometry's sizes and symmetry); `--set` changes a setting of every
scene as `hydrofold run --set` does (e.g. `geometry.mesh.size=0.5` for a finer run). Results
go to temporary folders; the lines are appended to --out as they finish (a scene that fails
says so).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from hydrofold.overrides import parse_setting
from hydrofold.run import run_scene
from hydrofold.scene import load_scene

PLATE = [("model.kind", "plate"), ("geometry.mesh.structured", False)]
SOLID = [("model.kind", "solid")]  # the scenes name the plate


def run_one(name: str, model: str, settings: list[tuple[str, object]]) -> dict:
    """One scene on one model (with ``settings`` on top): state, dofs, wall (s), critical
    points, final fold angles."""
    overrides = [("output.animation", False), *(PLATE if model == "plate" else SOLID), *settings]
    scene = load_scene(name, overrides)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / name
        start = time.perf_counter()
        status = run_scene(scene, out, progress=False)
        wall = time.perf_counter() - start
        run = json.loads((out / "run.json").read_text())
        critical = json.loads((out / "critical.json").read_text())
        folds = {}
        if (out / "folds.csv").exists():
            rows = np.atleast_1d(np.genfromtxt(out / "folds.csv", delimiter=",", names=True,
                                               dtype=None, encoding="utf-8"))
            last = rows["step"] == rows["step"][-1]
            folds = {str(f): round(float(a), 2)
                     for f, a in zip(rows["fold"][last], rows["angle_deg"][last])}
    return {"scene": name, "model": model, "settings": dict(settings), "state": status["state"],
            "dofs": run["size"].get("dofs"), "wall_s": round(wall, 1),
            "jit_s": run["timings"].get("jit", {}).get("seconds"),
            "mu_end": run["settings"]["loading"]["mu_end"],
            "critical": [[c["mu_c"], c["kind"]] for c in critical], "folds": folds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--model", choices=("plate", "solid", "both"), default="both")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    settings = [(key, values[0]) for key, values in map(parse_setting, args.set)]
    models = ["plate", "solid"] if args.model == "both" else [args.model]
    for name in args.scenes:
        for model in models:
            try:
                result = run_one(name, model, settings)
            except Exception as err:  # one scene's failure does not stop the study
                result = {"scene": name, "model": model, "state": "error",
                          "reason": f"{type(err).__name__}: {err}"}
            line = json.dumps(result)
            print(line, flush=True)
            if args.out:
                with args.out.open("a") as f:
                    f.write(line + "\n")


if __name__ == "__main__":
    main()
