"""Run a scene: mesh, model, continuation in mu, and everything written to results/<scene>/.

Files (all written atomically, by rank 0 unless collective):

* ``path.csv`` — one row per state on the path: step, kind, mu, dmu, Newton iterations, energy
  (MPa·mm³), tracked displacements (mm), negative eigenvalues, lowest eigenvalue (MPa/mm²);
* ``critical.json`` — critical points (mu_c, bracket, how found, type, multiplicity, switch);
* ``displacement.bp``, ``cells.bp`` — VTX series for ParaView (time = mu);
* ``snapshot_mu*.png``, ``tracked.png`` — deformed shapes and the FIG. 2(c) plot;
* ``run.json`` — scene file and hash, parameters after defaults, versions, sizes, timings;
* ``status.json`` — ``complete`` or ``failed`` with the reason and the last converged mu.

The run writes into ``<out>.partial`` and moves it onto ``<out>`` at the end, so ``<out>``
only ever holds a finished run (complete, or failed with its status and converged states).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

import hydrofold
from hydrofold.io import atomic
from hydrofold.io.fields import FieldWriter
from hydrofold.io.render import gather_deformed_grid, plot_tracked, render_snapshot
from hydrofold.materials import GelParameters
from hydrofold.mesh import mesh_plate
from hydrofold.model import SwellingSolid, nearest_node
from hydrofold.problem import build_problem
from hydrofold.scene import Scene
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.settings import CriticalPoint, StepRecord
from hydrofold.timing import TIMINGS


class PointTracker:
    """Displacement of the node nearest a point, available on every rank."""

    def __init__(self, solid: SwellingSolid, point) -> None:
        V = solid.V
        self.node = nearest_node(V, point)
        n_owned = V.dofmap.index_map.size_local
        coords = V.tabulate_dof_coordinates()[:n_owned]
        hits = np.flatnonzero(np.linalg.norm(coords - self.node, axis=1) < 1e-10)
        self.local = int(hits[0]) if len(hits) else None
        self.u = solid.u
        self.comm = V.mesh.comm

    def displacement(self) -> np.ndarray:
        value = np.zeros(3)
        if self.local is not None:
            value = self.u.x.array[3 * self.local: 3 * self.local + 3].copy()
        return self.comm.allreduce(value, op=MPI.SUM)


def _options_prefix(name: str) -> str:
    """PETSc options prefix of a scene's Newton solver: letters, digits and underscores."""
    return "hf_" + "".join(c if c.isalnum() else "_" for c in name) + "_"


def _imperfection_force(scene: Scene, solid: SwellingSolid, z_default: float):
    """Nodal force vector (scaled by the solid's stress scale) of the scene's imperfection."""
    imperfection = scene.settings.imperfection
    if imperfection is None:
        return None
    z = imperfection.z if imperfection.z is not None else z_default
    tracker = PointTracker(solid, (*scene.geometry.points[imperfection.point], z))
    force = solid.u.x.petsc_vec.duplicate()
    with force.localForm() as local:
        local.set(0.0)
        if tracker.local is not None:  # owned by this rank
            local.array[3 * tracker.local: 3 * tracker.local + 3] = (
                np.asarray(imperfection.force) / solid.stress_scale)
    return force


def _versions() -> dict[str, str]:
    import dolfinx
    import gmsh
    from petsc4py import PETSc

    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                                capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=Path(__file__).parent,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        commit, dirty = "", ""
    return {
        "hydrofold": hydrofold.__version__,
        "git_commit": commit + ("+dirty" if dirty else "") if commit else "unknown",
        "dolfinx": dolfinx.__version__,
        "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion()),
        "gmsh": gmsh.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.node()} {platform.machine()}",
    }


class _Progress:
    """A one-line progress bar on rank 0 (rich), showing mu, step, Newton iterations and
    the number of negative eigenvalues; silent elsewhere or when disabled."""

    def __init__(self, enabled: bool, mu_start: float, mu_end: float) -> None:
        self.enabled = enabled
        self.total = abs(mu_end - mu_start)
        self.mu_start = mu_start
        if enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                TimeElapsedColumn(), transient=False)
            self.task = self.bar.add_task("start", total=self.total)
            self.bar.start()

    def update(self, r: StepRecord) -> None:
        if self.enabled:
            state = "stable" if r.negative_eigenvalues == 0 else f"{r.negative_eigenvalues} neg"
            self.bar.update(self.task, completed=abs(r.load - self.mu_start),
                            description=f"mu {r.load:+.6f} step {r.step:3d} {r.kind:9s} "
                                        f"newton {r.iterations:2d} {state}")

    def stop(self) -> None:
        if self.enabled:
            self.bar.stop()


def run_scene(scene: Scene, out: Path, comm: MPI.Comm = MPI.COMM_WORLD,
              progress: bool = True) -> dict:
    """Run ``scene`` into ``out``; returns the status dict (also written as status.json)."""
    TIMINGS.seconds.clear()
    TIMINGS.calls.clear()
    wall = time.perf_counter()
    out = Path(out)
    partial = out.with_name(out.name + ".partial")
    if comm.rank == 0:
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir(parents=True)
    comm.barrier()

    settings = scene.settings
    records: list[StepRecord] = []
    tracked: dict[str, list[np.ndarray]] = {name: [] for name in settings.output.track}
    critical: list[CriticalPoint] = []
    status: dict = {"scene": scene.name, "state": "running"}
    info: dict = {}
    fields = None
    try:
        with TIMINGS.measure("mesh"):
            plate = mesh_plate(scene.geometry, comm)
        problem = build_problem(plate, scene.materials, settings.support,
                                _options_prefix(scene.name), options=settings.solver.petsc,
                                quadrature_degree=settings.solver.quadrature_degree)
        solid, minimiser = problem.solid, problem.minimiser
        z_track = (settings.output.track_z if settings.output.track_z is not None
                   else scene.geometry.interfaces()[1])
        minimiser.external_force = _imperfection_force(scene, solid, z_track)
        trackers = {name: PointTracker(solid, (*scene.geometry.points[name], z_track))
                    for name in settings.output.track}
        info = {
            "cells": plate.mesh.topology.index_map(3).size_global,
            "dofs": solid.V.dofmap.index_map.size_global * 3,
            "ranks": comm.size,
            "tracked_nodes": {k: t.node.tolist() for k, t in trackers.items()},
            "newton": minimiser.describe(),
        }
        if settings.output.fields:
            fields = FieldWriter(solid, partial)
        direction = np.sign(settings.loading.mu_end - settings.loading.mu_start)
        snapshots = list(settings.output.snapshots)
        bar = _Progress(progress and comm.rank == 0, settings.loading.mu_start,
                        settings.loading.mu_end)

        def on_state(record: StepRecord, solid: SwellingSolid) -> None:
            records.append(record)
            for name, t in trackers.items():
                tracked[name].append(t.displacement())
            with TIMINGS.measure("output"):
                if fields is not None and (len(records) - 1) % settings.output.fields_every == 0:
                    fields.write(record.load)
                for m in [m for m in snapshots if direction * (record.load - m) >= 0]:
                    snapshots.remove(m)
                    grid = gather_deformed_grid(solid.u)
                    if comm.rank == 0:
                        render_snapshot(partial / f"snapshot_mu{record.load:+.5f}.png", grid,
                                        f"{scene.name}: mu = {record.load:.5f}")
                _write_path(partial / "path.csv", records, tracked, comm)
            bar.update(record)

        def on_critical(point: CriticalPoint, modes) -> None:
            critical.append(point)
            with TIMINGS.measure("output"):
                point.mode_files = _write_modes(solid, modes, partial, len(critical))
            _write_json(partial / "critical.json", _critical_rows(critical), comm)

        path = Continuation(solid, minimiser, settings.loading.continuation(),
                            length_scale=scene.geometry.thickness, on_state=on_state,
                            on_critical=on_critical, eigenvalue_count=settings.solver.eigenvalues)
        try:
            failure = path.run().failure
            if failure is None:
                status.update(state="complete")
            else:
                status.update(state="failed", reason=failure.reason,
                              last_converged_mu=failure.last_load)
        finally:
            bar.stop()
            info["newton_iterations"] = path.total_iterations
            path.destroy()
            minimiser.destroy()
    except Exception as err:  # anything unforeseen still leaves a status behind
        status.update(state="failed", reason=f"{type(err).__name__}: {err}")
        raise
    finally:
        if fields is not None:
            fields.close()
        info["wall_seconds"] = round(time.perf_counter() - wall, 3)
        _finish(scene, partial, out, records, tracked, critical, status, info, comm)
    return status


def _write_modes(solid: SwellingSolid, modes, out: Path, index: int) -> list[str]:
    """Each critical mode as a VTX file ``mode_<point>_<j>.bp`` (scaled to max |φ| = 1)."""
    import dolfinx

    names = []
    for j, mode in enumerate(modes):
        phi = dolfinx.fem.Function(solid.V, name="mode")
        mode.copy(phi.x.petsc_vec)
        phi.x.petsc_vec.scale(1.0 / max(mode.norm(3), 1e-300))  # 3: NORM_INFINITY
        phi.x.scatter_forward()
        name = f"mode_{index}_{j}.bp"
        with dolfinx.io.VTXWriter(solid.mesh.comm, str(out / name), [phi], engine="BP4") as w:
            w.write(0.0)
        names.append(name)
    return names


def _write_path(path: Path, records, tracked, comm) -> None:
    if comm.rank != 0:
        return
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    names = list(tracked)
    writer.writerow(["step", "kind", "mu", "dmu", "newton_iterations", "energy_mJ"]
                    + [f"{n}_u{c}_mm" for n in names for c in "xyz"]
                    + ["negative_eigenvalues", "lowest_eigenvalue_MPa_per_mm2"])
    for i, r in enumerate(records):
        values = [f"{v:.9g}" for n in names for v in tracked[n][i]]
        writer.writerow([r.step, r.kind, f"{r.load:.10g}", f"{r.dload:.6g}", r.iterations,
                         f"{r.energy:.12g}", *values, r.negative_eigenvalues,
                         f"{r.lowest_eigenvalue:.6g}"])
    atomic.write_text(path, buffer.getvalue())


def _critical_rows(critical: list[CriticalPoint]) -> list[dict]:
    """critical.json's rows: the critical points, the load named ``mu`` (gel scenes)."""
    rows = []
    for point in critical:
        row = dataclasses.asdict(point)
        rows.append({"mu_c" if key == "load_c" else key: value for key, value in row.items()})
    return rows


def _write_json(path: Path, data, comm) -> None:
    if comm.rank == 0:
        atomic.write_text(path, json.dumps(data, indent=2, default=float) + "\n")


def _finish(scene: Scene, partial: Path, out: Path, records, tracked, critical, status, info,
            comm) -> None:
    _write_path(partial / "path.csv", records, tracked, comm)
    _write_json(partial / "critical.json", _critical_rows(critical), comm)
    if comm.rank == 0 and records and tracked:
        mu = np.array([r.load for r in records])
        plot_tracked(partial / "tracked.png", mu,
                     {n: np.array(v)[:, 2] for n, v in tracked.items()},
                     [p.load_c for p in critical], f"{scene.name}: tracked points")
    run = {
        "scene": str(scene.path),
        "scene_sha256": scene.sha256,
        "settings": dataclasses.asdict(scene.settings),
        "geometry": dataclasses.asdict(scene.geometry),
        "materials": {k: {"kind": "gel" if isinstance(v, GelParameters) else "elastic",
                          **dataclasses.asdict(v)} for k, v in scene.materials.items()},
        "versions": _versions() if comm.rank == 0 else {},
        "command": sys.argv,
        "size": info,
        "timings": TIMINGS.as_dict(),
    }
    _write_json(partial / "run.json", run, comm)
    _write_json(partial / "status.json", status, comm)
    comm.barrier()
    if comm.rank == 0:
        shutil.rmtree(out, ignore_errors=True)
        partial.rename(out)
    comm.barrier()
