"""Run a scene: mesh, problem, its load path, and everything written to results/<scene>/.

Three kinds of path (the scene's ``[loading] kind``): ``mu`` (a gel scene, continuation in
the solvent's chemical potential with stability checks and branch switching), ``eigenstretch``
(the same in the uniform PEGDA eigenstretch λs: the free-swelling plates) and ``water`` (water
diffuses into the PEGDA; one equilibrium per output time). The load column is ``mu``,
``stretch`` or ``time_s``. Files (all written atomically, by rank 0 unless collective):

* ``path.csv`` — one row per state on the path: step, kind (step, bisection, switch, jump,
  unstable: :class:`~hydrofold.solver.settings.StepRecord`), the load and its change, Newton
  iterations, energy (MPa·mm³), tracked displacements (mm), negative eigenvalues, lowest
  eigenvalue (MPa/mm²), and for a switch or jump the energy of its start at the same load;
* ``measures.csv`` — the load and the scene's ``[[measure]]`` columns per state (with the
  PEGDA's mean water concentration for ``water`` scenes), if the scene has measures;
* ``folds.csv``, ``folds.png`` — per state and designed fold of the geometry, the fold angle
  and the hinge line's angle and offset (:mod:`hydrofold.folds`), and the angles plotted;
* ``critical.json`` — critical points (``mu_c``/``stretch_c``, bracket, how found, type,
  multiplicity, switch);
* ``displacement.bp``, ``cells.bp`` — VTX series for ParaView (time = the load);
* ``snapshot_<load>*.png``, ``tracked.png`` — deformed shapes and the FIG. 2(c) plot;
* ``sequence.png`` — the deformed shapes at the ``[output] sequence`` loads side by side
  (FIG. 2(b)), if the scene asks for them;
* ``folding.gif`` — the deformed plate along the path (``[output] animation``, on by
  default): up to ``animation_frames`` states spread by load, one camera and colour scale;
* ``shape_<load>.stl``, ``.ply`` — the deformed plate's closed outer surface (mm) at the
  ``[output] export`` loads (:mod:`hydrofold.io.shapes`);
* ``run.json`` — scene file and hash, parameters after defaults, versions, sizes, timings,
  ``work``: Newton, chord and descent iterations, factorisations and seconds per phase
  of the path (steps, failed steps, critical points, switches, jumps), and
  ``self_contact``: the first state where the plate passes through itself
  (:mod:`hydrofold.contact`, checked on every state until found; null if none);
* ``status.json`` — ``complete`` or ``failed`` with the reason and the last converged load;
  ``stopped`` says why a complete run ended before the path's end (``[output]
  stop_at_self_contact``).

The run writes into ``<out>.partial`` and moves it onto ``<out>`` at the end, so ``<out>``
only ever holds a finished run (complete, or failed or interrupted with its status and
converged states). Every table is rewritten after each converged state, so a killed run's
``<out>.partial`` holds them too; the next run into ``<out>`` moves it to
``<out>.interrupted``. ``<out>.lock`` keeps a second run out of ``<out>`` meanwhile.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import platform
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from mpi4py import MPI

import hydrofold
from hydrofold import interrupt
from hydrofold.bilayer.plate_water import PlateActuation
from hydrofold.bilayer.plates import cylinder_pushes
from hydrofold.bilayer.sequential import SEQUENTIAL_RTOL, SequentialActuation
from hydrofold.config import ConfigError
from hydrofold.contact import BoundarySurface, SelfContact
from hydrofold.folds import FOLD_COLUMNS, FoldState, measure_fold
from hydrofold.io import atomic, checkpoint
from hydrofold.io.fields import FieldWriter
from hydrofold.io.lock import ResultsBusy, ResultsLock
from hydrofold.io.plate_view import ThinSolid
from hydrofold.io.render import (
    DeformedGrid,
    plot_tracked,
    render_animation,
    render_sequence,
    render_snapshot,
)
from hydrofold.io.shapes import gather_surface, write_surface
from hydrofold.io.tables import write_csv
from hydrofold.materials import ElasticParameters
from hydrofold.measures import evaluate_measures, measure_columns
from hydrofold.mesh import mesh_plate
from hydrofold.model import SwellingSolid, owned_node
from hydrofold.plate import PlateSolid, mesh_midsurface
from hydrofold.problem import Problem, build_plate_problem, build_problem
from hydrofold.scene import (
    EigenstretchLoading,
    GelLoading,
    Scene,
    WaterLoading,
    branch_point,
    material_kind,
)
from hydrofold.solver.continuation import (
    Continuation,
    ContinuationError,
    Resume,
    StopPath,
)
from hydrofold.solver.settings import (
    ContinuationSettings,
    CriticalPoint,
    PathFailure,
    StepRecord,
)
from hydrofold.solver.snes import refused_options
from hydrofold.solver.switching import generic_orientation, mode_sum_oriented, mode_sum_signed
from hydrofold.timing import TIMINGS


class PointTracker:
    """Displacement of the node nearest a point, available on every rank."""

    def __init__(self, solid: SwellingSolid, point) -> None:
        self.node, self.local = owned_node(solid.V, point)
        self.u = solid.u
        self.comm = solid.V.mesh.comm

    def displacement(self) -> np.ndarray:
        value = np.zeros(3)
        if self.local is not None:
            value = self.u.x.array[3 * self.local: 3 * self.local + 3].copy()
        return self.comm.allreduce(value, op=MPI.SUM)


def _options_prefix(name: str) -> str:
    """PETSc options prefix of a scene's Newton solver: letters, digits and underscores."""
    return "hf_" + "".join(c if c.isalnum() else "_" for c in name) + "_"


def _imperfection_force(scene: Scene, solid: SwellingSolid | ThinSolid, z_default: float):
    """Nodal force vector (scaled by the solid's stress scale) of the scene's imperfection
    (on the plate model at the mid-surface)."""
    imperfection = scene.settings.imperfection
    if imperfection is None:
        return None
    point = scene.geometry.points[imperfection.point]
    if isinstance(solid, ThinSolid):
        return solid.point_force(point, np.asarray(imperfection.force)
                                 / solid.solid.stress_scale)
    z = imperfection.z if imperfection.z is not None else z_default
    tracker = PointTracker(solid, (*point, z))
    force = solid.u.x.petsc_vec.duplicate()
    with force.localForm() as local:
        local.set(0.0)
        if tracker.local is not None:  # owned by this rank
            local.array[3 * tracker.local: 3 * tracker.local + 3] = (
                np.asarray(imperfection.force) / solid.stress_scale)
    return force


def rim_summary(scene: Scene) -> list[dict]:
    """Each rim as run: where it is, its model (a band of cells, or a beam with its section
    stiffnesses; which of them the model carries)."""
    summary = []
    geometry = scene.geometry
    for j, rim in enumerate(geometry.rims):
        material = scene.materials[rim.material]
        entry = {"rim": j, "on": rim.label(), "material": rim.material}
        if rim.is_beam:
            entry.update(model="beam", placement=rim.placement,
                         section=dataclasses.asdict(rim.section),
                         carried=["EA", "GAs", "EI_out_of_plane", "GJ"],
                         bond_z_mm=rim.bond(geometry.cell_planes())[0])
        else:
            entry.update(model="band", width_mm=rim.width,
                         section=dataclasses.asdict(rim.band_section(geometry.thickness)),
                         carried="all (the band is solid cells of that section)")
        if isinstance(material, ElasticParameters):
            entry.update(rim.stiffness(material.E, material.nu, geometry.thickness))
        summary.append(entry)
    return summary


def git_commit(short: bool = False, untracked: bool = True) -> str:
    """The source's commit (``+dirty`` with changes, counting untracked files if
    ``untracked``), or ``unknown`` outside a git checkout."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=Path(__file__).parent, capture_output=True,
                              text=True, timeout=10).stdout.strip()
    try:
        commit = git("rev-parse", *(["--short"] if short else []), "HEAD")
        dirty = git("status", "--porcelain", *([] if untracked else ["--untracked-files=no"]))
    except (OSError, subprocess.TimeoutExpired):
        commit, dirty = "", ""
    return commit + ("+dirty" if dirty else "") if commit else "unknown"


def _versions() -> dict[str, str]:
    import dolfinx
    import gmsh
    from petsc4py import PETSc

    return {
        "hydrofold": hydrofold.__version__,
        "git_commit": git_commit(),
        "dolfinx": dolfinx.__version__,
        "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion()),
        "gmsh": gmsh.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.node()} {platform.machine()}",
    }


#: The load column of path.csv per loading kind.
LOAD_NAMES = {GelLoading: "mu", EigenstretchLoading: "stretch", WaterLoading: "time_s"}


class _Progress:
    """A one-line progress bar on rank 0 (rich), showing the load, step, Newton iterations
    and the number of negative eigenvalues; silent elsewhere or when disabled."""

    def __init__(self, enabled: bool, name: str, start: float, end: float) -> None:
        self.enabled = enabled
        self.name = name
        self.total = abs(end - start)
        self.start = start
        if enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                TimeElapsedColumn(), transient=False)
            self.task = self.bar.add_task("start", total=self.total)
            self.bar.start()

    def update(self, r: StepRecord) -> None:
        if self.enabled:
            state = "stable" if r.negative_eigenvalues == 0 else f"{r.negative_eigenvalues} neg"
            self.bar.update(self.task, completed=abs(r.load - self.start),
                            description=f"{self.name} {r.load:+.6g} step {r.step:3d} "
                                        f"{r.kind:9s} newton {r.iterations:2d} {state}")

    def stop(self) -> None:
        if self.enabled:
            self.bar.stop()


class _AnimationFrames:
    """The states folding.gif shows, chosen as the run goes (the grids held on rank 0): the
    first, each whose load has moved by at least the path's range / (frames − 1) since the
    last one kept, every jump (a snap at a fixed load) and the last; at most ``frames``,
    spread evenly over those if there are more."""

    def __init__(self, start: float, end: float, frames: int) -> None:
        self.spacing = abs(end - start) / max(frames - 1, 1)
        self.frames = frames
        self.base: tuple | None = None  # cells, cell types, points: the same at every state
        self.kept: list[tuple[float, np.ndarray]] = []  # (load, displacement at the points)
        self.latest: tuple[float, np.ndarray] | None = None  # the last state, if not kept

    def offer(self, record: StepRecord, grid) -> None:
        """Keep or skip a state's gathered grid (None off rank 0)."""
        if grid is None:
            return
        if self.base is None:
            self.base = grid[:3]
        state = (record.load, grid[3])
        if (not self.kept or record.kind == "jump"
                or abs(record.load - self.kept[-1][0]) >= self.spacing * (1 - 1e-9)):
            self.kept.append(state)
            self.latest = None
        else:
            self.latest = state

    def chosen(self) -> list[tuple[float, tuple]]:
        """(load, grid) of the frames, in path order (empty off rank 0)."""
        states = self.kept + ([self.latest] if self.latest is not None else [])
        if len(states) > self.frames:
            picked = (np.round(np.linspace(0, len(states) - 1, self.frames)).astype(int)
                      if self.frames > 1 else [len(states) - 1])
            states = [states[i] for i in picked]
        return [(load, (*self.base, u)) for load, u in states]


def _reached(loads: list[float], load: float, direction: float, tolerance: float
             ) -> list[float]:
    """Remove from ``loads`` and return those the path (going in ``direction``) has reached
    at ``load``: the state is the first at or past each, or short of it by at most
    ``tolerance`` (the sum of steps of 1e-4 from -0.01 is -0.010199999999999999 after two)."""
    reached = [m for m in loads if direction * (load - m) >= -tolerance]
    for m in reached:
        loads.remove(m)
    return reached


class _Outputs:
    """What a run writes while it goes: every accepted state's row, tracked points,
    measures, fields, snapshots and exported shapes, the critical points (into the
    ``.partial`` folder), the grids of the animation's frames, and the first state where the
    plate passes through itself (``self_contact``, with ``stop_reason`` set if the scene
    stops there)."""

    def __init__(self, scene: Scene, partial: Path, solid: SwellingSolid | ThinSolid,
                 load_name: str, start: float, end: float, extra: dict, comm: MPI.Comm
                 ) -> None:
        settings = scene.settings
        self.scene, self.partial, self.solid, self.comm = scene, partial, solid, comm
        self.load_name = load_name
        self.direction = float(np.sign(end - start))
        #: how far short of an output load a state may be and still count as reaching it
        self.tolerance = 1e-9 * abs(end - start)
        z_track = (settings.output.track_z if settings.output.track_z is not None
                   else scene.geometry.interfaces()[1])
        self.z_track = z_track
        self.trackers = {name: PointTracker(solid, (*scene.geometry.points[name], z_track))
                         for name in settings.output.track}
        self.records: list[StepRecord] = []
        self.tracked: dict[str, list[np.ndarray]] = {n: [] for n in settings.output.track}
        self.measures = list(settings.measure)
        #: Extra measures.csv columns: name → callable of no argument (collective).
        self.extra = dict(extra)
        self.measured: list[list[float]] = []
        self.folds = list(scene.geometry.folds)
        self.folded: list[list[FoldState]] = []  # per state, per fold
        self.critical: list[CriticalPoint] = []
        self.snapshots = list(settings.output.snapshots)
        self.sequence = list(settings.output.sequence)
        self.sequence_grids: list[tuple[float, object]] = []  # (load, grid) on rank 0
        self.exports = list(settings.output.export)
        self.animation = (_AnimationFrames(start, end, settings.output.animation_frames)
                          if settings.output.animation else None)
        self.fields = (FieldWriter(solid, partial, cells=isinstance(solid, SwellingSolid))
                       if settings.output.fields else None)
        self.surface = BoundarySurface(solid.mesh)
        #: run.json's self_contact: the first self-penetrating state (None: none yet)
        self.self_contact: dict | None = None
        #: why the run stops at this state (None: it goes on)
        self.stop_reason: str | None = None
        self.grid = DeformedGrid(solid.u)  # the drawing grid of snapshots and animation

    def label(self, load: float) -> str:
        """A state's load in file names: ``mu-0.01020``."""
        return f"{self.load_name}{load:+.5f}"

    def title(self, load: float) -> str:
        """A picture's title: the scene and the state's load (and the magnification)."""
        return f"{self.scene.name}: {self.load_name} = {load:.7g}{self.magnified()}"

    def magnified(self) -> str:
        """What a picture's title adds for a magnified displacement: ``, u × 10``."""
        magnify = self.scene.settings.output.magnify
        return "" if magnify == 1.0 else f", u × {magnify:g}"

    def on_state(self, record: StepRecord, solid: SwellingSolid | ThinSolid) -> None:
        settings = self.scene.settings
        self.records.append(record)
        for name, t in self.trackers.items():
            self.tracked[name].append(t.displacement())
        with TIMINGS.measure("output"):
            if self.measures or self.extra:
                self.measured.append(evaluate_measures(self.measures, solid)
                                     + [f() for f in self.extra.values()])
            if self.folds:
                self.folded.append([measure_fold(solid.u, fold, self.scene.geometry.mesh.size)
                                    for fold in self.folds])
            if self.fields is not None and (
                    (len(self.records) - 1) % settings.output.fields_every == 0):
                self.fields.write(record.load)
            in_sequence = _reached(self.sequence, record.load, self.direction, self.tolerance)
            snapshot = _reached(self.snapshots, record.load, self.direction, self.tolerance)
            grid = (self.grid.gather() if in_sequence or snapshot or self.animation is not None
                    else None)  # collective: the same condition on every rank
            if in_sequence:
                self.sequence_grids.append((record.load, grid))
            if snapshot and self.comm.rank == 0:
                render_snapshot(self.partial / f"snapshot_{self.label(record.load)}.png",
                                grid, self.title(record.load), settings.output.magnify)
            if _reached(self.exports, record.load, self.direction, self.tolerance):
                self.export_shape(record.load)
            if self.animation is not None:
                self.animation.offer(record, grid)
            self.write_tables()
        if self.self_contact is None:
            with TIMINGS.measure("self-contact"):
                found = self.surface.self_contact(solid.u)
            if found is not None:
                self.record_self_contact(record, found)

    def record_self_contact(self, record: StepRecord, found: SelfContact) -> None:
        """The first self-penetrating state: for run.json, one line on the screen (rank 0),
        and the stop if the scene asks for it."""
        self.self_contact = {self.load_name: record.load, "step": record.step,
                             "kind": record.kind, "crossing_pairs": found.crossing_pairs,
                             "where_mm": [list(p) for p in found.where_mm]}
        at = f"{self.load_name} = {record.load:.6g} (step {record.step})"
        stop = self.scene.settings.output.stop_at_self_contact
        if stop:
            self.stop_reason = f"self-contact at {at}"
        if self.comm.rank == 0:
            print(f"warning: the plate passes through itself at {at}: {found.describe()}; "
                  f"the model has no contact{'; the run stops here' if stop else ''}",
                  flush=True)

    def export_shape(self, load: float) -> None:
        """The deformed plate's surface as shape_<load>.<format> for each export format
        (gathered on rank 0, written there). Collective."""
        with TIMINGS.measure("export"):
            surface = gather_surface(self.solid.u)
            if self.comm.rank == 0:
                for fmt in self.scene.settings.output.export_formats:
                    write_surface(self.partial / f"shape_{self.label(load)}.{fmt}", surface,
                                  fmt)

    def on_critical(self, point: CriticalPoint, modes) -> None:
        self.critical.append(point)
        with TIMINGS.measure("output"):
            point.mode_files = _write_modes(self.solid, modes, self.partial,
                                            len(self.critical))
        self.write_critical()

    def write_tables(self) -> None:
        """path.csv and measures.csv of the states so far (rank 0)."""
        if self.comm.rank != 0:
            return
        _write_path(self.partial / "path.csv", self.records, self.tracked, self.load_name)
        if self.measured:
            header = [self.load_name, *measure_columns(self.measures), *self.extra]
            rows = [[r.load, *values] for r, values in zip(self.records, self.measured)]
            write_csv(self.partial / "measures.csv", header, rows, float_format=".10g")
        if self.folded:
            header = ["step", "kind", self.load_name, "fold", *FOLD_COLUMNS]
            rows = [[r.step, r.kind, r.load, fold.name, *state.values()]
                    for r, states in zip(self.records, self.folded)
                    for fold, state in zip(self.folds, states)]
            write_csv(self.partial / "folds.csv", header, rows, float_format=".10g")

    def write_critical(self) -> None:
        rows = []
        for point in self.critical:
            row = dataclasses.asdict(point)
            rows.append({f"{self.load_name}_c" if key == "load_c" else key: value
                         for key, value in row.items()})
        _write_json(self.partial / "critical.json", rows, self.comm)

    def close(self) -> None:
        if self.fields is not None:
            self.fields.close()


def run_scene(scene: Scene, out: Path, comm: MPI.Comm = MPI.COMM_WORLD,
              progress: bool = True, resume: bool = False) -> dict:
    """Run ``scene`` into ``out``; returns the status dict (also written as status.json).
    Raises :class:`~hydrofold.config.ConfigError` for PETSc options PETSc refuses and
    :class:`~hydrofold.io.lock.ResultsBusy` while another run writes ``out``, both before
    anything is written. Interrupted (KeyboardInterrupt, e.g. SIGINT), it still moves the
    converged states onto ``out`` with the state ``interrupted`` and re-raises. ``resume``:
    go on from the checkpoint of a run of the same scene into ``out`` that was interrupted
    or killed (:mod:`hydrofold.io.checkpoint`); the path is the one the run would have
    followed, and the outputs are those of one run (the earlier states replayed into them).
    ConfigError if there is nothing to resume."""
    refused = refused_options(scene.settings.solver.petsc)
    if refused:
        raise ConfigError(f"{scene.path}: [solver] petsc: PETSc refuses {'; '.join(refused)}")
    out = Path(out)
    lock = ResultsLock(out)
    busy = unwritable = None
    if comm.rank == 0:
        try:
            lock.acquire()
        except ResultsBusy as err:
            busy = str(err)
        except OSError as err:
            unwritable = (f"{out}: cannot write results there ({err.strerror}: "
                          f"{err.filename}); name another folder with --out")
    busy, unwritable = comm.bcast((busy, unwritable), root=0)
    if busy is not None:
        raise ResultsBusy(busy)
    if unwritable is not None:
        raise ConfigError(unwritable)
    try:
        return _run_scene(scene, out, comm, progress, resume)
    finally:
        if comm.rank == 0:
            lock.release()


def _keep_stale_partial(partial: Path, out: Path) -> None:
    """A ``<out>.partial`` with no live run (the lock was free) is what a killed run left:
    its converged states move to ``<out>.interrupted`` (replacing an older one) rather than
    being deleted. Rank 0."""
    if not partial.exists():
        return
    kept = out.with_name(out.name + ".interrupted")
    shutil.rmtree(kept, ignore_errors=True)
    partial.rename(kept)
    print(f"hydrofold: {partial} was left by a run that was killed; its converged states "
          f"are now in {kept}", file=sys.stderr, flush=True)


def _resumable(out: Path, partial: Path) -> Path | None:
    """The folder a resume of ``out`` goes on from: a killed run's ``<out>.partial`` or
    ``<out>.interrupted``, or ``out`` itself if its run was interrupted; None if none has a
    checkpoint. Rank 0."""
    for folder in (partial, out.with_name(out.name + ".interrupted"), out):
        if not (folder / checkpoint.FOLDER / "cursor.json").exists():
            continue
        status = folder / "status.json"
        if folder == out and not (status.exists() and json.loads(status.read_text()).get(
                "state") == "interrupted"):
            continue
        return folder
    return None


def _prepare_partial(scene: Scene, out: Path, partial: Path, resume: bool, ranks: int
                     ) -> str | None:
    """Make ``partial`` the folder the run writes: a fresh one, or for a resume the folder
    it resumes (moved there). An error message, with nothing changed, if there is nothing
    to resume or its checkpoint is for another scene or rank count. Rank 0."""
    if not resume:
        _keep_stale_partial(partial, out)
        partial.mkdir(parents=True)
        return None
    source = _resumable(out, partial)
    if source is None:
        return (f"{out}: nothing to resume: no interrupted or killed run of it with a "
                f"checkpoint ({out}, {out.name}.partial or {out.name}.interrupted); run "
                "without --resume")
    refused = checkpoint.refusal(source, _fingerprint(scene), ranks)
    if refused is not None:
        return refused
    if source != partial:
        source.rename(partial)
    (partial / "status.json").unlink(missing_ok=True)
    return None


def _fingerprint(scene: Scene) -> str:
    """What a checkpoint must have been written for: the scene's settings, geometry and
    materials after defaults and overrides."""
    described = {"settings": dataclasses.asdict(scene.settings),
                 "geometry": dataclasses.asdict(scene.geometry),
                 "materials": {k: dataclasses.asdict(v) for k, v in scene.materials.items()}}
    text = json.dumps(described, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _run_scene(scene: Scene, out: Path, comm: MPI.Comm, progress: bool, resume: bool) -> dict:
    TIMINGS.reset()
    wall = time.perf_counter()
    partial = out.with_name(out.name + ".partial")
    # Rank 0 moves what an earlier run left in out (a resume takes its folder over): not
    # before every rank is done reading it (a script may, between two runs).
    comm.barrier()
    problem_text = comm.bcast(_prepare_partial(scene, out, partial, resume, comm.size)
                              if comm.rank == 0 else None, root=0)
    if problem_text is not None:
        raise ConfigError(problem_text)
    comm.barrier()

    settings = scene.settings
    loading = settings.loading
    load_name = LOAD_NAMES[type(loading)]
    status: dict = {"scene": scene.name, "state": "running"}
    info: dict = {}
    outputs = None
    try:
        kind, why = scene.model
        prefix = _options_prefix(scene.name)
        actuation = None
        if kind == "plate":  # a gel or a water scene (the scene's checks)
            with TIMINGS.measure("mesh"):
                surface = mesh_midsurface(scene.geometry, comm)
            water = isinstance(loading, WaterLoading)
            options = ({"snes_rtol": SEQUENTIAL_RTOL, **settings.solver.petsc} if water
                       else settings.solver.petsc)
            problem = build_plate_problem(surface, scene.materials, settings.support, prefix,
                                          settings=settings.model.plate, options=options)
            if water:
                actuation = PlateActuation(problem, loading.wet_faces, control=loading)
            elif isinstance(loading, EigenstretchLoading):
                problem.solid.swell_uniformly(loading.stretch_start)
        else:
            with TIMINGS.measure("mesh"):
                plate = mesh_plate(scene.geometry, comm)
            if isinstance(loading, WaterLoading):
                actuation = SequentialActuation(
                    plate, {}, prefix=prefix, materials=scene.materials,
                    support=settings.support, wet_faces=loading.wet_faces, control=loading,
                    diffusion_steps=loading.diffusion_steps, options=settings.solver.petsc)
                problem = actuation.problem
            else:
                problem = build_problem(plate, scene.materials, settings.support, prefix,
                                        options=settings.solver.petsc,
                                        quadrature_degree=settings.solver.quadrature_degree)
        if actuation is not None:
            start, end, extra = 0.0, loading.times[-1], {
                "mean_concentration_mol_per_L": actuation.water.mean_concentration}
        else:
            path_settings = loading.continuation()
            start, end, extra = path_settings.load_start, path_settings.load_end, {}
        solid, minimiser = problem.solid, problem.minimiser
        view = None
        if kind == "plate":
            view = (actuation.view if actuation is not None
                    else ThinSolid(solid, scene.geometry.interfaces()))
        outputs = _Outputs(scene, partial, view or solid, load_name, start, end, extra, comm)
        minimiser.external_force = _imperfection_force(scene, view or solid, outputs.z_track)
        mesh = problem.plate.mesh
        dofs = solid.u.function_space.dofmap.index_map
        info = {
            "model": {"kind": kind, "why": why},
            "cells": mesh.topology.index_map(mesh.topology.dim).size_global,
            "dofs": dofs.size_global * solid.u.function_space.dofmap.index_map_bs,
            "ranks": comm.size,
            "tracked_nodes": {k: t.node.tolist() for k, t in outputs.trackers.items()},
            "newton": minimiser.describe(),
        }
        bar = _Progress(progress and comm.rank == 0, load_name, start, end)
        fingerprint = _fingerprint(scene)
        saved = checkpoint.Checkpoint(partial, solid.u, fingerprint)
        water_saved = (checkpoint.Checkpoint(partial, actuation.water_field, fingerprint,
                                             name="water")
                       if actuation is not None and actuation.water_field is not None
                       else None)
        if not resume:
            for kept in (saved, water_saved):
                if kept is not None:
                    kept.start()

        if progress and comm.rank == 0:
            print(f"hydrofold run: {scene.name} on the {kind} model ({info['model']['why']}): "
                  f"{info['dofs']} dofs, {comm.size} rank{'s' if comm.size > 1 else ''}",
                  flush=True)

        def on_state(record: StepRecord, solid: SwellingSolid | PlateSolid) -> None:
            if view is not None:
                view.update()
            outputs.on_state(record, view or solid)
            index = len(outputs.records) - 1
            saved.save_state(index, solid.u.x.petsc_vec)
            if water_saved is not None:
                water_saved.save_state(index, actuation.water_field.x.petsc_vec)
            if actuation is not None:  # a path saves its cursor before each step
                saved.save_records(outputs.records)
            bar.update(record)
            interrupt.check(comm)
            if outputs.stop_reason is not None:
                raise StopPath(outputs.stop_reason)

        def replay() -> Resume:
            """The checkpoint's states into the outputs, as the run made them."""
            try:
                resumed = saved.load()
            except checkpoint.CheckpointError as err:
                raise ConfigError(str(err)) from None
            for i, record in enumerate(resumed.records):
                saved.load_state(i)
                solid.load = record.load
                if view is not None:
                    view.update()
                outputs.on_state(record, view or solid)
                bar.update(record)
            outputs.critical = list(resumed.critical_points)
            outputs.write_critical()
            saved.load_state(len(resumed.records) - 1)
            info["resumed"] = {"states": len(resumed.records), load_name: resumed.cursor.load}
            return resumed

        def replay_water() -> int:
            """The checkpoint's times into the outputs; how many states they were."""
            try:
                records = saved.load_records()
                if water_saved is not None:
                    water_saved.check_field()
            except checkpoint.CheckpointError as err:
                raise ConfigError(str(err)) from None
            for i, record in enumerate(records):
                saved.load_state(i)
                if water_saved is not None:
                    water_saved.load_state(i)
                actuation.restore(record.load)
                if view is not None:
                    view.update()
                outputs.on_state(record, view or solid)
                bar.update(record)
            info["resumed"] = {"states": len(records), load_name: records[-1].load}
            return len(records)

        try:
            if actuation is not None:
                failure, iterations = _follow_water(actuation, loading, on_state,
                                                    replay_water() if resume else 0)
            else:
                failure, iterations = _follow_path(scene, problem, view or solid,
                                                   path_settings, on_state,
                                                   outputs.on_critical, saved,
                                                   replay if resume else None)
            if failure is None:
                status.update(state="complete")
                if outputs.stop_reason is not None:
                    status.update(stopped=outputs.stop_reason)
            else:
                status.update(state="failed", reason=failure.reason,
                              **{f"last_converged_{load_name}": failure.last_load})
            info["iterations"] = (iterations if isinstance(iterations, dict)
                                  else {"all": iterations})
        finally:
            bar.stop()
            if actuation is not None:
                actuation.destroy()
            else:
                problem.destroy()
    except KeyboardInterrupt as err:  # SIGINT (SIGTERM too, from the command line)
        _interrupted(status, str(err) or "interrupted (SIGINT)", outputs, load_name)
        raise
    except Exception as err:  # anything unforeseen still leaves a status behind
        if interrupt.requested() is not None:  # a second signal, raised inside PETSc
            text = f"interrupted ({interrupt.requested()}, again)"
            _interrupted(status, text, outputs, load_name)
            raise KeyboardInterrupt(text) from err
        status.update(state="failed", reason=f"{type(err).__name__}: {err}")
        raise
    finally:
        if outputs is not None:
            outputs.close()
        info["wall_seconds"] = round(time.perf_counter() - wall, 3)
        _finish(scene, partial, out, outputs, status, info, comm)
    return status


def _interrupted(status: dict, text: str, outputs: _Outputs | None, load_name: str) -> None:
    """``status`` of a run stopped by a signal: its converged states are kept (and the
    checkpoint, to resume)."""
    done = len(outputs.records) if outputs is not None else 0
    status.update(state="interrupted", reason=f"{text} after {done} converged states")
    if outputs is not None and outputs.records:
        status[f"last_converged_{load_name}"] = outputs.records[-1].load


def _branch_dof(scene: Scene, body: SwellingSolid | ThinSolid) -> int | None:
    """The local index, among the unknowns, of u_z at the scene's branch point (the solid's
    node at the film's underside, the plate's on its mid-surface); None on other ranks."""
    point = scene.geometry.points[branch_point(scene.settings)]
    if isinstance(body, ThinSolid):
        dofs = body.dofs(point)
        return None if dofs is None else int(dofs[2])
    tracker = PointTracker(body, (*point, scene.geometry.interfaces()[1]))
    return None if tracker.local is None else 3 * tracker.local + 2


def _follow_path(scene: Scene, problem: Problem, body: SwellingSolid | ThinSolid,
                 settings: ContinuationSettings, on_state, on_critical,
                 saved: checkpoint.Checkpoint, replay: Callable[[], Resume] | None
                 ) -> tuple[PathFailure | None, dict[str, int]]:
    """A ``mu`` or ``eigenstretch`` path by :class:`Continuation` of ``problem`` (seen as
    ``body``: the solid, or the plate's thin-solid view), its cursor saved before every
    step, resumed from ``replay()`` if given; the failure (None when it reached its end) and
    the iterations: all (Newton, chord and descent), full Newton (an assembly and a
    factorisation each) and chord (a residual and two solves each)."""
    loading = scene.settings.loading
    solid = problem.solid
    orientation = generic_orientation(solid.u, solid.V)
    pushes = lambda modes: mode_sum_oriented(modes, orientation)  # noqa: E731
    if isinstance(loading, GelLoading) and loading.branch != "either":
        dof = _branch_dof(scene, body)
        sign = 1.0 if loading.branch == "+" else -1.0
        pushes = lambda modes: mode_sum_signed(modes, dof, sign, solid.V.mesh.comm)  # noqa: E731
    elif isinstance(loading, EigenstretchLoading) and loading.pushes == "cylinders":
        radius = float(np.max(np.linalg.norm(scene.geometry.outline.polyline(), axis=1)))
        fit = next((m.fit_radius for m in scene.settings.measure
                    if m.kind == "centre_curvature"), 1.5)
        pushes = lambda modes: cylinder_pushes(solid, radius, fit, body)  # noqa: E731

    def on_cursor(cursor, path: Continuation) -> None:
        r = path.result
        saved.save_cursor(cursor, r.records, r.critical_points, path.earlier_states,
                          (r.iterations, r.newton_iterations, r.chord_iterations))

    path = Continuation(solid, problem.minimiser, settings,
                        length_scale=scene.geometry.thickness, on_state=on_state,
                        on_critical=on_critical,
                        eigenvalue_count=scene.settings.solver.eigenvalues,
                        switch_directions=pushes, on_cursor=on_cursor,
                        rigid_motions=problem.rigid_motions)
    try:
        result = path.run(resume=replay() if replay is not None else None)
        return result.failure, {"all": result.iterations, "newton": result.newton_iterations,
                                "chord": result.chord_iterations}
    finally:
        path.destroy()
        orientation.destroy()


def _follow_water(actuation: SequentialActuation | PlateActuation, loading: WaterLoading, on_state,
                  done: int = 0) -> tuple[PathFailure | None, int]:
    """The dry plate (t = 0), then the equilibrium at each of the loading's times (until
    ``on_state`` raises :class:`StopPath`); ``done``: the states (the dry one first) a
    resumed run has already, which it goes on after."""
    solid, minimiser = actuation.solid, actuation.newton
    iterations = 0

    def state(step: int, t: float, dt: float, its: int, kind: str) -> StepRecord:
        energy = minimiser.assemble_energy() * solid.stress_scale
        return StepRecord(step=step, load=t, dload=dt, iterations=its, energy=energy,
                          negative_eigenvalues=0, kind=kind)

    try:
        if not done:
            on_state(state(0, 0.0, 0.0, 0, "start"), solid)
        previous = loading.times[done - 2] if done > 1 else 0.0
        for step, t in enumerate(loading.times, start=1):
            if step < done:
                continue
            try:
                record = actuation.advance_to(t)
            except ContinuationError as err:
                return (dataclasses.replace(err.failure, last_load=previous, step=step),
                        iterations)
            iterations += record.newton_iterations
            on_state(state(step, t, t - previous, record.newton_iterations, "time"), solid)
            previous = t
    except StopPath:
        pass  # the run's outputs know why
    return None, iterations


def _write_modes(solid: SwellingSolid | ThinSolid, modes, out: Path, index: int) -> list[str]:
    """Each critical mode as a VTX file ``mode_<point>_<j>.bp`` (scaled to max |φ| = 1)."""
    import dolfinx

    names = []
    for j, mode in enumerate(modes):
        if isinstance(solid, ThinSolid):  # the plate's mode, drawn on its mid-surface
            phi = solid.mode(mode)
        else:
            phi = dolfinx.fem.Function(solid.V, name="mode")
            mode.copy(phi.x.petsc_vec)
            phi.x.scatter_forward()
        peak = solid.mesh.comm.allreduce(float(np.abs(phi.x.array).max(initial=0.0)),
                                         op=MPI.MAX)
        phi.x.array[:] /= max(peak, 1e-300)
        name = f"mode_{index}_{j}.bp"
        with dolfinx.io.VTXWriter(solid.mesh.comm, str(out / name), [phi], engine="BP4") as w:
            w.write(0.0)
        names.append(name)
    return names


def _write_path(path: Path, records: list[StepRecord], tracked: dict, load_name: str) -> None:
    names = list(tracked)
    header = (["step", "kind", load_name, f"d{load_name}", "newton_iterations", "energy_mJ"]
              + [f"{n}_u{c}_mm" for n in names for c in "xyz"]
              + ["negative_eigenvalues", "lowest_eigenvalue_MPa_per_mm2",
                 "energy_before_mJ"])
    rows = [[r.step, r.kind, f"{r.load:.10g}", f"{r.dload:.6g}", r.iterations,
             f"{r.energy:.12g}", *(f"{v:.9g}" for n in names for v in tracked[n][i]),
             r.negative_eigenvalues, f"{r.lowest_eigenvalue:.6g}",
             "" if np.isnan(r.energy_before) else f"{r.energy_before:.12g}"]
            for i, r in enumerate(records)]
    write_csv(path, header, rows, float_format=".10g")


def _write_json(path: Path, data, comm) -> None:
    if comm.rank == 0:
        atomic.write_text(path, json.dumps(data, indent=2, default=float) + "\n")


def _finish(scene: Scene, partial: Path, out: Path, outputs: _Outputs | None, status: dict,
            info: dict, comm) -> None:
    if comm.rank == 0 and status["state"] != "interrupted":  # a checkpoint only to resume
        shutil.rmtree(partial / checkpoint.FOLDER, ignore_errors=True)
    if outputs is not None:
        outputs.write_tables()
        outputs.write_critical()
        load = np.array([r.load for r in outputs.records])
        critical = [p.load_c for p in outputs.critical]
        jumps = [i for i, r in enumerate(outputs.records) if r.kind == "jump"]
        if comm.rank == 0 and outputs.records and outputs.tracked:
            plot_tracked(partial / "tracked.png", load,
                         {f"{n} u_z": np.array(v)[:, 2] for n, v in outputs.tracked.items()},
                         critical, f"{scene.name}: tracked points", xlabel=outputs.load_name,
                         jumps=jumps)
        if comm.rank == 0 and outputs.folded:
            angles = np.array([[s.angle_deg for s in states] for states in outputs.folded])
            plot_tracked(partial / "folds.png", load,
                         {f.name: angles[:, k] for k, f in enumerate(outputs.folds)},
                         critical, f"{scene.name}: fold angles", xlabel=outputs.load_name,
                         jumps=jumps, ylabel="fold angle (°, + valley seen from the top)")
        if comm.rank == 0 and outputs.sequence_grids:
            render_sequence(partial / "sequence.png", [g for _, g in outputs.sequence_grids],
                            [f"{outputs.load_name} = {load:.4g}{outputs.magnified()}"
                             for load, _ in outputs.sequence_grids],
                            scene.settings.output.magnify)
        frames = outputs.animation.chosen() if outputs.animation is not None else []
        if comm.rank == 0 and frames:
            with TIMINGS.measure("animation"):
                render_animation(partial / "folding.gif", [grid for _, grid in frames],
                                 [outputs.title(load) for load, _ in frames],
                                 scene.settings.output.magnify)
    run = {
        "scene": str(scene.path),
        "scene_sha256": scene.sha256,
        "settings": dataclasses.asdict(scene.settings),
        "geometry": dataclasses.asdict(scene.geometry),
        "materials": {k: {"kind": material_kind(v), **dataclasses.asdict(v)}
                      for k, v in scene.materials.items()},
        "rims": rim_summary(scene),
        "versions": _versions() if comm.rank == 0 else {},
        "command": sys.argv,
        "size": info,
        "timings": TIMINGS.as_dict(),
        "work": TIMINGS.work_dict(),
        "self_contact": outputs.self_contact if outputs is not None else None,
    }
    _write_json(partial / "run.json", run, comm)
    _write_json(partial / "status.json", status, comm)
    comm.barrier()
    if comm.rank == 0:
        shutil.rmtree(out, ignore_errors=True)
        partial.rename(out)
    comm.barrier()
