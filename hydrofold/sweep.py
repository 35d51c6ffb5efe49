"""Design sweeps: one scene run for every combination of a few changed settings.

``hydrofold sweep SCENE --set KEY=V1,V2 [--set ...]`` checks every variant first (a bad key
or value stops the sweep before anything runs), then runs each as ``hydrofold run SCENE
--set KEY=V ... --quiet`` in its own process (``--jobs`` at a time), into
``<out>/points/<index>/``. A finished point (its folder exists with a state other than
``interrupted``: runs move their ``.partial`` folder into place only at the end) is never
run again, and a point that was interrupted or killed goes on from its checkpoint
(``hydrofold run --resume``), so an interrupted sweep resumes where it stopped;
``--shard I/N`` runs the points with index ≡ I − 1 (mod N), so a cluster job array can
spread a sweep over N jobs writing into one folder. After every finished point
``sweep.csv`` and ``sweep.png`` are rewritten (atomically) from all finished points found:
the settings, the state, the first critical load and type, the number of jumps, the
path.csv columns chosen by ``--track`` (default: every tracked u_z) at the ``--at`` loads
and, for a geometry with designed folds, each fold's angle at the end and at the ``--at``
loads and the fold selected (the largest |angle| at the end). FE-free (the runs are
subprocesses).
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hydrofold.config import ConfigError
from hydrofold.io import atomic
from hydrofold.io.tables import read_rows, write_csv
from hydrofold.scene import load_scene


@dataclass(frozen=True)
class SweepPoint:
    """One variant: its index and its (key, value) settings."""

    index: int
    settings: tuple[tuple[str, Any], ...]

    @property
    def folder_name(self) -> str:
        return f"{self.index:04d}"

    def arguments(self) -> list[str]:
        """The ``--set KEY=VALUE`` arguments of its run."""
        return [a for key, value in self.settings for a in ("--set", f"{key}={_toml(value)}")]


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def sweep_points(settings: Sequence[tuple[str, list[Any]]], zipped: bool = False
                 ) -> list[SweepPoint]:
    """Every combination of the values, the first key varying slowest; with ``zipped`` the
    i-th values of every key together (equally many values per key; a key with one value
    keeps it throughout), e.g. a thickness split with a fixed total."""
    keys = [key for key, _ in settings]
    if len(set(keys)) != len(keys):
        raise ConfigError(f"--set: a key is given twice: {', '.join(keys)}")
    values = [values for _, values in settings]
    if zipped:
        counts = {len(v) for v in values} - {1}
        if len(counts) > 1:
            raise ConfigError("--zip: every --set needs as many values (or one); got "
                              + ", ".join(f"{k}: {len(v)}" for k, v in settings))
        n = counts.pop() if counts else 1
        values = [v * n if len(v) == 1 else v for v in values]
    combinations = zip(*values) if zipped else itertools.product(*values)
    return [SweepPoint(i, tuple(zip(keys, combo))) for i, combo in enumerate(combinations)]


def parse_shard(text: str | None) -> tuple[int, int]:
    """``I/N`` (1 ≤ I ≤ N) → (I − 1, N); None → (0, 1)."""
    if text is None:
        return 0, 1
    try:
        i, n = (int(p) for p in text.split("/"))
    except ValueError:
        raise ConfigError(f"--shard {text!r}: expected I/N, e.g. 2/8") from None
    if not 1 <= i <= n:
        raise ConfigError(f"--shard {text!r}: need 1 <= I <= N")
    return i - 1, n


def check_points(scene: str, points: list[SweepPoint], track: Sequence[str] = ()) -> str:
    """Load every variant (no meshing): the first bad one raises, as does a ``track`` column
    that a variant's path.csv would not have; returns the scene name."""
    name = ""
    for point in points:
        loaded = load_scene(scene, point.settings)
        name = loaded.name
        columns = path_columns(loaded.settings.output.track)
        bad = [c for c in track if c not in columns]
        if bad:
            raise ConfigError(f"--track {', '.join(bad)}: not a path.csv column of {name}; "
                              f"one of {', '.join(columns)}")
    return name


def path_columns(points: Sequence[str]) -> list[str]:
    """The path.csv columns a sweep can report at a load, for the tracked ``points``."""
    return ["energy_mJ", "lowest_eigenvalue_MPa_per_mm2",
            *(f"{p}_{c}_mm" for p in points for c in ("ux", "uy", "uz"))]


def run_sweep(scene: str, settings: Sequence[tuple[str, list[Any]]], out: Path | None = None,
              jobs: int = 1, shard: tuple[int, int] = (0, 1), at: Sequence[float] = (),
              progress: bool = True, zipped: bool = False, track: Sequence[str] = ()
              ) -> tuple[str, Path, int]:
    """Check every point, then run the sweep's (shard of) unfinished ones into ``out``
    (default results/<scene name>-sweep); returns the scene name, ``out`` and how many of
    the shard's points failed. ``zipped``: see :func:`sweep_points`; ``track``: the
    path.csv columns reported at the ``at`` loads (default: every ``*_uz_mm``)."""
    points = sweep_points(settings, zipped)
    name = check_points(scene, points, track)
    out = out if out is not None else Path("results") / f"{name}-sweep"
    out.mkdir(parents=True, exist_ok=True)
    _check_same_sweep(out, scene, points)
    mine = [p for p in points if p.index % shard[1] == shard[0]]
    todo = [p for p in mine if not finished(out / "points" / p.folder_name)]
    failed = 0
    with _Bar(progress, len(mine), len(mine) - len(todo)) as bar, \
            ThreadPoolExecutor(max_workers=max(jobs, 1)) as pool:
        futures = {pool.submit(_run_point, scene, p, out): p for p in todo}
        for future in as_completed(futures):
            failed += future.result() != "complete"
            write_summary(out, points, settings, at, track)
            bar.advance(futures[future])
    write_summary(out, points, settings, at, track)
    return name, out, failed


def _check_same_sweep(out: Path, scene: str, points: list[SweepPoint]) -> None:
    """A folder holds one sweep: its points are recorded in sweep.json on first use."""
    record = {"scene": scene, "points": [[list(kv) for kv in p.settings] for p in points]}
    path = out / "sweep.json"
    if path.exists():
        if json.loads(path.read_text()) != json.loads(json.dumps(record)):
            raise ConfigError(f"{out}: holds another sweep (sweep.json); give another --out")
        return
    atomic.write_text(path, json.dumps(record, indent=1) + "\n")


def finished(folder: Path) -> bool:
    """Whether a point's run is over: its folder is in place and not ``interrupted``."""
    status = folder / "status.json"
    return folder.is_dir() and not (
        status.exists() and json.loads(status.read_text())["state"] == "interrupted")


def resumable(folder: Path) -> bool:
    """Whether a point's run left a checkpoint to go on from (interrupted, or killed: then
    in its ``.partial`` folder)."""
    return any((f / "checkpoint" / "cursor.json").exists()
               for f in (folder, folder.with_name(folder.name + ".partial")))


def _run_point(scene: str, point: SweepPoint, out: Path) -> str:
    """``hydrofold run`` of one point in a subprocess (``--resume`` from a checkpoint an
    interrupted or killed run of it left); its state (complete, failed, interrupted)."""
    folder = out / "points" / point.folder_name
    log = out / "logs" / f"{point.folder_name}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    resume = ["--resume"] if resumable(folder) else []
    with open(log, "a" if resume else "w") as f:
        subprocess.run([sys.executable, "-m", "hydrofold", "run", scene, *point.arguments(),
                        "--out", str(folder), "--quiet", *resume], stdout=f,
                       stderr=subprocess.STDOUT)
    status = folder / "status.json"
    return json.loads(status.read_text())["state"] if status.exists() else "failed"


def point_summary(folder: Path, at: Sequence[float], track: Sequence[str] = ()
                  ) -> dict[str, Any]:
    """What sweep.csv says of one finished run: ``track`` columns (default every
    ``*_uz_mm``) at the ``at`` loads, and its folds (:func:`fold_summary`)."""
    status = json.loads((folder / "status.json").read_text())
    critical = json.loads((folder / "critical.json").read_text()) if (
        folder / "critical.json").exists() else []
    rows = read_rows(folder / "path.csv")
    load_name = next((k[:-2] for k in (critical[0] if critical else {}) if k.endswith("_c")),
                     None) or (list(rows[0])[2] if rows else "load")
    summary: dict[str, Any] = {
        "state": status["state"],
        f"first_{load_name}_c": critical[0][f"{load_name}_c"] if critical else "",
        "first_critical_kind": critical[0]["kind"] if critical else "",
        "critical_points": len(critical),
        "jumps": sum(r["kind"] == "jump" for r in rows),
    }
    tracked = list(track) or [k for k in (rows[0] if rows else {}) if k.endswith("_uz_mm")]
    loads = np.array([float(r[load_name]) for r in rows]) if rows else np.array([])
    for target in at:
        for column in tracked:
            values = np.array([float(r[column]) for r in rows])
            summary[f"{column}_at_{target:g}"] = _value_at(loads, values, target)
    if (folder / "folds.csv").exists():
        summary.update(fold_summary(read_rows(folder / "folds.csv"), load_name, at))
    return summary


def fold_summary(rows: list[dict[str, str]], load_name: str, at: Sequence[float]
                 ) -> dict[str, Any]:
    """From folds.csv's rows: the fold selected (largest |angle| at the last state), each
    fold's angle (degrees) there and at the ``at`` loads."""
    if not rows:
        return {}
    names = list(dict.fromkeys(r["fold"] for r in rows))
    summary: dict[str, Any] = {}
    final = {}
    for name in names:
        mine = [r for r in rows if r["fold"] == name]
        loads = np.array([float(r[load_name]) for r in mine])
        angles = np.array([float(r["angle_deg"]) for r in mine])
        final[name] = float(angles[-1])
        summary[f"{name}_angle_deg_end"] = final[name]
        for target in at:
            summary[f"{name}_angle_deg_at_{target:g}"] = _value_at(loads, angles, target)
    return {"selected_fold": max(final, key=lambda n: abs(final[n])), **summary}


def _value_at(loads: np.ndarray, values: np.ndarray, target: float) -> float | str:
    """``values`` at ``target`` by linear interpolation along the path ('' off the path)."""
    for k in range(len(loads) - 1):
        a, b = loads[k], loads[k + 1]
        if min(a, b) <= target <= max(a, b) and a != b:
            return float(values[k] + (target - a) / (b - a) * (values[k + 1] - values[k]))
    hits = np.flatnonzero(loads == target)
    return float(values[hits[0]]) if len(hits) else ""


def write_summary(out: Path, points: list[SweepPoint], settings, at: Sequence[float],
                  track: Sequence[str] = ()) -> None:
    """sweep.csv and sweep.png from every finished point in ``out``."""
    keys = [key for key, _ in settings]
    rows, header = [], ["index", *keys]
    for point in points:
        folder = out / "points" / point.folder_name
        if not (folder / "status.json").exists():
            continue
        summary = point_summary(folder, at, track)
        for column in summary:
            if column not in header:
                header.append(column)
        values = {key: json.dumps(v) if isinstance(v, (list, dict)) else v  # as in --set
                  for key, v in point.settings}
        rows.append({"index": point.index, **values, **summary})
    if not rows:
        return
    write_csv(out / "sweep.csv", header, [[r.get(c, "") for c in header] for r in rows],
              float_format=".10g")
    _plot(out / "sweep.png", rows, keys, header)


def _plot(path: Path, rows: list[dict], keys: list[str], header: list[str]) -> None:
    """The first critical load against the first key, one line per value of the others."""
    from hydrofold.io.plots import figure, save_figure

    critical = next((c for c in header if c.startswith("first_") and c.endswith("_c")), None)
    if critical is None:
        return
    fig, ax = figure()
    groups: dict[str, tuple[tuple, list[dict]]] = {}  # by the other keys' values as JSON
    for row in rows:                                   # (a value may be a list)
        others = tuple(row[k] for k in keys[1:])
        groups.setdefault(json.dumps(others), (others, []))[1].append(row)
    for others, members in groups.values():
        pairs = sorted((r[keys[0]], r[critical]) for r in members if r[critical] != "")
        if not pairs or not all(isinstance(x, int | float) for x, _ in pairs):
            continue
        label = ", ".join(f"{k} = {v}" for k, v in zip(keys[1:], others)) or None
        ax.plot(*zip(*pairs), "o-", label=label)
    missing = [r for r in rows if r[critical] == ""]
    if missing:  # said on the figure, not left out silently
        values = ", ".join(sorted({str(r[keys[0]]) for r in missing}))
        ax.set_title(f"{len(missing)} point(s) without a critical point\n"
                     f"({keys[0]} = {values})", fontsize=9)
    ax.set_xlabel(keys[0])
    ax.set_ylabel(critical.removeprefix("first_"))
    if len(groups) > 1:
        ax.legend(fontsize=8)
    save_figure(path, fig)


class _Bar:
    """A progress bar over the shard's points (rich), or nothing."""

    def __init__(self, enabled: bool, total: int, done: int) -> None:
        self.enabled, self.total, self.done = enabled, total, done

    def __enter__(self) -> _Bar:
        if self.enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

            self.bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.description}"))
            self.task = self.bar.add_task("", total=self.total, completed=self.done)
            self.bar.start()
        return self

    def advance(self, point: SweepPoint) -> None:
        if self.enabled:
            self.bar.update(self.task, advance=1, description=", ".join(
                f"{k}={v}" for k, v in point.settings))

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self.bar.stop()
