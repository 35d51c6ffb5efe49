"""The one-line summary of a finished run, read back from its results folder.

`hydrofold run` prints it and the demos print it: the state, the path's range, how many
states (and whether all are stable), the critical points, the designed folds' angles at the
last state and the wall time. Reads only the files a run wrote (path.csv, critical.json,
folds.csv, run.json, status.json); NumPy only.
"""

from __future__ import annotations

import json
from pathlib import Path

from hydrofold.io.tables import read_rows


def _critical_load_text(point: dict, load_name: str) -> str:
    """Where a critical point lies: its load, or its bracket where the run located it no
    closer than that (a failed step of min_step passed by a jump: the load is the bracket's
    end, not an estimate)."""
    load, bracket = point[f"{load_name}_c"], point.get("bracket")
    if bracket and load in bracket and bracket[0] != bracket[1]:
        return f"between {bracket[0]:.7g} and {bracket[1]:.7g}"
    return f"{load:.7g}"


def _critical_text(points: list[dict], load_name: str) -> str:
    if not points:
        return "no critical point"
    parts = [f"{_critical_load_text(p, load_name)} ({p['kind']}"
             + (f", ×{p['multiplicity']}" if p.get("multiplicity", 1) > 1 else "") + ")"
             for p in points]
    return f"critical {load_name} = " + ", ".join(parts)


def final_fold_angles(out: str | Path) -> dict[str, float]:
    """Each designed fold's dihedral angle (°) at the last state of ``out``/folds.csv
    (empty without folds)."""
    rows = read_rows(Path(out) / "folds.csv")
    if not rows:
        return {}
    last = rows[-1]["step"], rows[-1]["kind"]
    return {r["fold"]: float(r["angle_deg"]) for r in rows if (r["step"], r["kind"]) == last}


def run_summary(out: str | Path) -> str:
    """One line on the run in ``out``: e.g. ``corner-holes-4 complete: mu -0.01 → -0.03,
    57 states, all stable; critical mu = -0.0104078 (bifurcation), ...; folds at the end:
    diagonal -71.3°, antidiagonal +2.0°; 612 s``."""
    out = Path(out)
    status = json.loads((out / "status.json").read_text(encoding="utf-8"))
    path = read_rows(out / "path.csv")
    load_name = list(path[0])[2] if path else "load"  # step, kind, the load, ...
    parts = [f"{status.get('scene', out.name)} {status['state']}"]
    if path:
        loads = [float(r[load_name]) for r in path]
        unstable = sum(1 for r in path if r["negative_eigenvalues"] != "0")
        checked = any(r["lowest_eigenvalue_MPa_per_mm2"] != "nan" for r in path)
        stability = ("stability not checked" if not checked else
                     "all stable" if unstable == 0 else f"{unstable} unstable")
        parts.append(f"{load_name} {loads[0]:.6g} → {loads[-1]:.6g}, {len(path)} states, "
                     f"{stability}")
    critical = out / "critical.json"
    if critical.exists():
        parts.append(_critical_text(json.loads(critical.read_text(encoding="utf-8")),
                                    load_name))
    if folds := final_fold_angles(out):
        parts.append("folds at the end: "
                     + ", ".join(f"{name} {a:+.1f}°" for name, a in folds.items()))
    run = out / "run.json"
    if run.exists():
        seconds = json.loads(run.read_text(encoding="utf-8"))["size"].get("wall_seconds")
        if seconds is not None:
            parts.append(f"{seconds:.0f} s")
    if status["state"] != "complete" and status.get("reason"):
        parts.append(f"reason: {status['reason']}")
    head, *rest = parts
    return f"{head}: " + "; ".join(rest) if rest else head
