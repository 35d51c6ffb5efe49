"""Scenes on one rank and on N ranks to their ends: the same path, critical points and
tracked values (issue 14 §5), one JSON line per scene.

    env/run python3 benchmarks/mpi_equality.py [--ranks 2] [--out FILE.jsonl] SCENE...

Each scene runs twice as a user runs it, `hydrofold run SCENE --quiet` and `mpirun -n N
hydrofold run SCENE --quiet`, into temporary folders (no fields, no pictures), and the two
folders are compared by :func:`hydrofold.io.compare.compare_results` (states and kinds,
path.csv and folds.csv value by value, the critical points, the files written); each line
also holds its ``problems``, what differs beyond its default tolerances. The lines are
appended to --out as they finish.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hydrofold.io.compare import compare_results

QUIET = ["--quiet", "--set", "output.fields=false", "--set", "output.animation=false",
         "--set", "output.snapshots=[]", "--set", "output.sequence=[]"]


def run(scene: str, out: Path, ranks: int) -> float:
    """Wall seconds of `hydrofold run` of ``scene`` into ``out`` on ``ranks`` ranks."""
    launcher = ["mpirun", "-n", str(ranks), "--bind-to", "none"] if ranks > 1 else []
    start = time.perf_counter()
    subprocess.run([*launcher, sys.executable, "-m", "hydrofold", "run", scene, "--out",
                    str(out), *QUIET], check=False, capture_output=True)
    return time.perf_counter() - start


def compare(scene: str, ranks: int) -> dict:
    """Run ``scene`` on one rank and on ``ranks``; how the two results differ
    (:func:`hydrofold.io.compare.compare_results`), as a JSON-ready dict."""
    with tempfile.TemporaryDirectory() as tmp:
        serial, parallel = Path(tmp) / "serial", Path(tmp) / "parallel"
        walls = [run(scene, serial, 1), run(scene, parallel, ranks)]
        difference = compare_results(serial, parallel)
    result = {"scene": scene, "ranks": ranks, "states": list(difference.states),
              "wall_s": [round(w, 1) for w in walls],
              "same_files": difference.files[0] == difference.files[1]}
    for name, table in difference.tables.items():
        result[name] = {"rows": list(table.rows), "same_kinds": table.same_text,
                        "largest_relative_difference": table.largest,
                        "column": table.column,
                        "rows_with_other_iterations": table.other_iterations}
    result["critical"] = [[load for _, load in points] for points in difference.critical]
    result["problems"] = difference.problems()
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
