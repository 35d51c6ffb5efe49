"""Scenes on one rank and on N ranks to their ends: the same path, critical points and
tracked values (issue 14 §5), one JSON line per scene.

    env/run python3 benchmarks/mpi_equality.py [--ranks 2] [--out FILE.jsonl] SCENE...

Each scene runs twice as a user runs it, `hydrofold run SCENE --quiet` and `mpirun -n N
hydrofold run SCENE --quiet`, into temporary folders (no fields, no pictures). Compared:
the states' loads and kinds (path.csv), the largest relative difference of every numeric
column of path.csv and folds.csv (against the column's largest magnitude; the Newton
iteration counts apart: the rows where they differ are counted), the critical
points' loads, and the files each run wrote (the N-rank run must write the same files,
once). The lines are appended to --out as they finish.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

QUIET = ["--quiet", "--set", "output.fields=false", "--set", "output.animation=false",
         "--set", "output.snapshots=[]", "--set", "output.sequence=[]"]


def run(scene: str, out: Path, ranks: int) -> float:
    """Wall seconds of `hydrofold run` of ``scene`` into ``out`` on ``ranks`` ranks."""
    launcher = ["mpirun", "-n", str(ranks), "--bind-to", "none"] if ranks > 1 else []
    start = time.perf_counter()
    subprocess.run([*launcher, sys.executable, "-m", "hydrofold", "run", scene, "--out",
                    str(out), *QUIET], check=False, capture_output=True)
    return time.perf_counter() - start


def table(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    """(kind column, numeric columns) of a CSV file."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    kinds = [r.get("kind", "") for r in rows]
    numeric = {}
    for key in rows[0] if rows else []:
        try:
            numeric[key] = np.array([float(r[key]) if r[key] != "" else np.nan for r in rows])
        except ValueError:
            continue
    return kinds, numeric


def largest_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> tuple[float, str]:
    """The largest |a − b| / max|a| over the columns both have but the iteration counts
    (round-off may cost a rank count one Newton iteration more), and its column."""
    worst, where = 0.0, ""
    for key in sorted(a.keys() & b.keys()):
        if "iterations" in key:
            continue
        if a[key].shape != b[key].shape:
            return float("inf"), key
        scale = np.nanmax(np.abs(a[key]), initial=0.0) or 1.0
        difference = np.nanmax(np.abs(a[key] - b[key]), initial=0.0) / scale
        if difference > worst:
            worst, where = float(difference), key
    return worst, where


def compare(scene: str, ranks: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        serial, parallel = Path(tmp) / "serial", Path(tmp) / "parallel"
        walls = [run(scene, serial, 1), run(scene, parallel, ranks)]
        states = [json.loads((o / "status.json").read_text())["state"]
                  for o in (serial, parallel)]
        files = [sorted(p.name for p in o.iterdir()) for o in (serial, parallel)]
        result = {"scene": scene, "ranks": ranks, "states": states,
                  "wall_s": [round(w, 1) for w in walls], "same_files": files[0] == files[1]}
        for name in ("path.csv", "folds.csv"):
            if not (serial / name).exists():
                continue
            (kinds_1, one), (kinds_n, many) = table(serial / name), table(parallel / name)
            worst, column = largest_difference(one, many)
            result[name] = {"rows": [len(kinds_1), len(kinds_n)], "same_kinds": kinds_1 == kinds_n,
                            "largest_relative_difference": worst, "column": column}
            if "newton_iterations" in one and one["newton_iterations"].shape == many[
                    "newton_iterations"].shape:
                result[name]["rows_with_other_iterations"] = int(np.count_nonzero(
                    one["newton_iterations"] != many["newton_iterations"]))
        critical = [[c["mu_c"] if "mu_c" in c else c.get("load_c")
                     for c in json.loads((o / "critical.json").read_text())]
                    for o in (serial, parallel)]
        result["critical"] = critical
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--ranks", type=int, default=2, choices=range(2, 9), metavar="N")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    for scene in args.scenes:
        line = json.dumps(compare(scene, args.ranks))
        print(line, flush=True)
        if args.out:
            with open(args.out, "a") as f:
                f.write(line + "\n")


if __name__ == "__main__":
    main()
