"""A path's checkpoint, so that a stopped run goes on where it stopped (``run --resume``).

``<results>/checkpoint/`` holds every converged state's displacement (``state_NNNNN.npy``,
the owned values of all ranks in rank order, gathered and written once by rank 0) and, before
every step, the path's :class:`~hydrofold.solver.continuation.PathCursor` with the records
and critical points so far (``cursor.json``, written last and atomically, so a kill between
two files leaves the previous cursor, whose states are all there) and the predictor's
previous state (``previous.npy``). A resume needs the same scene (``fingerprint``) on the
same number of ranks with the same distribution of the mesh (``layout``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
from petsc4py import PETSc

from hydrofold.io import atomic
from hydrofold.solver.continuation import PathCursor, Resume
from hydrofold.solver.settings import CriticalPoint, StepRecord
from hydrofold.solver.stability import Inertia

FOLDER = "checkpoint"


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be resumed here (another scene, rank count or mesh)."""


def refusal(results: Path, fingerprint: str, ranks: int) -> str | None:
    """Why the checkpoint in ``results`` cannot be resumed by a run of ``fingerprint`` on
    ``ranks`` ranks (None: it can, as far as can be told before meshing). Rank 0."""
    path = results / FOLDER / "cursor.json"
    data = json.loads(path.read_text())
    if data["fingerprint"] != fingerprint:
        return (f"{path.parent}: written for other settings, geometry or materials than the "
                "scene's now; resume with the same scene and --set options, or run without "
                "--resume")
    if len(data["layout"]) != ranks:
        return (f"{path.parent}: written on {len(data['layout'])} rank(s), not {ranks}; "
                f"resume with mpirun -n {len(data['layout'])}")
    return None


class Checkpoint:
    """The checkpoint in ``results/checkpoint`` of the displacement ``u`` (a dolfinx
    Function) for a scene of ``fingerprint``. Collective methods."""

    def __init__(self, results: Path, u, fingerprint: str) -> None:
        self.folder = results / FOLDER
        self.u = u
        self.comm = u.function_space.mesh.comm
        self.fingerprint = fingerprint
        V = u.function_space
        owned = V.dofmap.index_map.size_local
        geometry = V.mesh.geometry  # its nodes this rank owns stand for the distribution
        coordinates = np.round(geometry.x[:geometry.index_map().size_local], 9)
        here = [int(owned * V.dofmap.index_map_bs),
                hashlib.sha256(coordinates.tobytes()).hexdigest()[:16]]
        self.layout = self.comm.allgather(here)
        if self.comm.rank == 0:
            self.folder.mkdir(parents=True, exist_ok=True)

    # -- writing ---------------------------------------------------------------------------
    def _write_vector(self, name: str, vec: PETSc.Vec) -> None:
        parts = self.comm.gather(np.array(vec.array_r), root=0)
        if self.comm.rank == 0:
            atomic.write_with(self.folder / name, lambda tmp: np.save(tmp, np.concatenate(parts)))

    def save_state(self, index: int, vec: PETSc.Vec) -> None:
        """The converged state number ``index`` (its row in path.csv)."""
        self._write_vector(f"state_{index:05d}.npy", vec)

    def save_cursor(self, cursor: PathCursor, records: list[StepRecord],
                    critical: list[CriticalPoint], previous: PETSc.Vec | None,
                    iterations: tuple[int, int, int]) -> None:
        """The path before its next step (``previous``: the predictor's previous state)."""
        if previous is not None:
            self._write_vector("previous.npy", previous)
        if self.comm.rank == 0:
            data = {"fingerprint": self.fingerprint, "layout": self.layout,
                    "cursor": dataclasses.asdict(cursor),
                    "records": [dataclasses.asdict(r) for r in records[:cursor.records]],
                    "critical_points": [dataclasses.asdict(p) for p in critical],
                    "iterations": list(iterations)}
            atomic.write_text(self.folder / "cursor.json", json.dumps(data) + "\n")

    # -- reading ---------------------------------------------------------------------------
    def _read_vector(self, name: str, vec: PETSc.Vec) -> None:
        values = np.load(self.folder / name) if self.comm.rank == 0 else None
        sizes = [size for size, _ in self.layout]
        parts = (np.split(values, np.cumsum(sizes)[:-1]) if self.comm.rank == 0 else None)
        vec.array[:] = self.comm.scatter(parts, root=0)

    def load(self) -> Resume:
        """The :class:`Resume` of the last cursor, ``u`` set to its state (the scene and the
        rank count checked before by :func:`refusal`). Raises :class:`CheckpointError`
        when the mesh is distributed otherwise than when it was written."""
        data = None
        if self.comm.rank == 0:
            data = json.loads((self.folder / "cursor.json").read_text())
        data = self.comm.bcast(data, root=0)
        if data["layout"] != self.layout:
            raise CheckpointError(
                f"{self.folder}: written on {len(data['layout'])} rank(s) with another "
                f"distribution of the mesh than this run's {self.comm.size}; resume with "
                f"mpirun -n {len(data['layout'])}")
        c = data["cursor"]
        cursor = PathCursor(**{**c, "inertia": Inertia(**c["inertia"])})
        records = [StepRecord(**r) for r in data["records"]]
        critical = [CriticalPoint(**{**p, "bracket": tuple(p["bracket"])})
                    for p in data["critical_points"]]
        previous = None
        if cursor.previous_load is not None:
            previous = self.u.x.petsc_vec.duplicate()
            self._read_vector("previous.npy", previous)
        self.load_state(cursor.records - 1)
        return Resume(cursor, records, critical, previous, tuple(data["iterations"]))

    def load_state(self, index: int) -> None:
        """Set ``u`` to the converged state number ``index``."""
        self._read_vector(f"state_{index:05d}.npy", self.u.x.petsc_vec)
        self.u.x.scatter_forward()
