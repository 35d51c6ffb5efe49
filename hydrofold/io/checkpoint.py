"""A run's checkpoint, so that a stopped run goes on where it stopped (``run --resume``).

``<results>/checkpoint/`` holds every converged state's displacement (``state_NNNNN.npy``,
gathered and written once by rank 0) and, before every step, the path's
:class:`~hydrofold.solver.continuation.PathCursor` with the records and critical points so far
(``cursor.json``, written last and atomically, so a kill between two files leaves the
previous cursor, whose states are all there) and the predictor's earlier states
(``earlier_N.npy``). A water-uptake run (not a path) keeps the records of its times instead
of a cursor (:meth:`Checkpoint.save_records`), and on the solid its water field's states
too (``water_NNNNN.npy``). A resume needs the same scene (``fingerprint``) on the same
number of ranks.

The values are stored in an order that does not depend on how the mesh was distributed (two
runs on 2 ranks do not always get the same distribution): by each degree of freedom's
scalar sub-space and coordinates (``state_dofs.npy``, the sorted keys, checked on resume). Only if
two degrees of freedom had the same key would the order be the ranks' own, and a resume then
need the same distribution (``layout``).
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


def _scalar_leaves(V, parent: np.ndarray):
    """The scalar sub-spaces of ``V`` (components of blocked spaces, elements of mixed
    ones, recursively), each with the indices of its local dofs in ``V``'s unrolled array
    (``parent`` maps ``V``'s own to the top space's)."""
    if V.num_sub_spaces == 0:
        yield V, parent
        return
    for i in range(V.num_sub_spaces):
        sub, dofs = V.sub(i).collapse()
        yield from _scalar_leaves(sub, parent[np.asarray(dofs)])


def owned_dof_keys(V) -> np.ndarray:
    """Per owned dof of ``V`` (its index in the local unrolled array), a key that does not
    depend on the mesh's distribution: (scalar sub-space number, x, y, z of the dof, in mm
    rounded to 1e-9)."""
    index_map = V.dofmap.index_map
    owned = index_map.size_local * V.dofmap.index_map_bs
    local = (index_map.size_local + index_map.num_ghosts) * V.dofmap.index_map_bs
    keys = np.full((owned, 4), np.nan)
    for leaf, (space, dofs) in enumerate(_scalar_leaves(V, np.arange(local))):
        x = space.tabulate_dof_coordinates()
        mine = dofs < owned
        keys[dofs[mine], 0] = leaf
        keys[dofs[mine], 1:] = np.round(x[mine], 9)
    if np.isnan(keys).any():
        raise CheckpointError("checkpoint: a degree of freedom has no coordinates")
    return keys


class Checkpoint:
    """The checkpoint in ``results/checkpoint`` of the displacement ``u`` (a dolfinx
    Function) for a scene of ``fingerprint``. Collective methods."""

    def __init__(self, results: Path, u, fingerprint: str, name: str = "state") -> None:
        self.folder = results / FOLDER
        self.u = u
        #: The states' file names (``<name>_NNNNN.npy``) and their keys' (``<name>_dofs.npy``):
        #: ``state`` for the displacement, e.g. ``water`` for the water field.
        self.name = name
        self._keys_file = f"{name}_dofs.npy"
        self.comm = u.function_space.mesh.comm
        self.fingerprint = fingerprint
        V = u.function_space
        keys = owned_dof_keys(V)
        here = [len(keys), hashlib.sha256(keys.tobytes()).hexdigest()[:16]]
        self.layout = self.comm.allgather(here)
        gathered = self.comm.gather(keys, root=0)
        self._order = self._sorted_keys = None
        self.unique = True
        if self.comm.rank == 0:
            every = np.concatenate(gathered)
            self._order = np.lexsort(every.T[::-1])  # file position → gathered position
            self._sorted_keys = every[self._order]
            self.unique = not bool((np.diff(self._sorted_keys, axis=0) == 0).all(axis=1).any())
        self.unique = self.comm.bcast(self.unique, root=0)

    # -- writing ---------------------------------------------------------------------------
    def _write_vector(self, name: str, vec: PETSc.Vec) -> None:
        parts = self.comm.gather(np.array(vec.array_r), root=0)
        if self.comm.rank == 0:
            values = np.concatenate(parts)[self._order]
            atomic.write_with(self.folder / name, lambda tmp: np.save(tmp, values))

    def start(self) -> None:
        """A new checkpoint (the folder and its keys); before the first state is saved."""
        if self.comm.rank == 0:
            self.folder.mkdir(parents=True, exist_ok=True)
            atomic.write_with(self.folder / self._keys_file,
                              lambda tmp: np.save(tmp, self._sorted_keys))

    def save_state(self, index: int, vec: PETSc.Vec) -> None:
        """The converged state number ``index`` (its row in path.csv)."""
        self._write_vector(f"{self.name}_{index:05d}.npy", vec)

    def _cursor_data(self, records: list[StepRecord]) -> dict:
        return {"fingerprint": self.fingerprint, "layout": self.layout,
                "order": "coordinates" if self.unique else "ranks",
                "records": [dataclasses.asdict(r) for r in records]}

    def save_records(self, records: list[StepRecord]) -> None:
        """The converged states so far of a run that is not a path (the water's times),
        after their states: a resume replays them and goes on after the last."""
        if self.comm.rank == 0:
            atomic.write_text(self.folder / "cursor.json",
                              json.dumps(self._cursor_data(records)) + "\n")

    def save_cursor(self, cursor: PathCursor, records: list[StepRecord],
                    critical: list[CriticalPoint], earlier: list[PETSc.Vec],
                    iterations: tuple[int, int, int]) -> None:
        """The path before its next step (``earlier``: the predictor's earlier states, one
        per ``cursor.earlier_loads``)."""
        for index, vec in enumerate(earlier):
            self._write_vector(f"earlier_{index}.npy", vec)
        if self.comm.rank == 0:
            data = {**self._cursor_data(records[:cursor.records]),
                    "cursor": dataclasses.asdict(cursor),
                    "critical_points": [dataclasses.asdict(p) for p in critical],
                    "iterations": list(iterations)}
            atomic.write_text(self.folder / "cursor.json", json.dumps(data) + "\n")

    # -- reading ---------------------------------------------------------------------------
    def _read_vector(self, name: str, vec: PETSc.Vec) -> None:
        parts = None
        if self.comm.rank == 0:
            values = np.empty(len(self._order))
            values[self._order] = np.load(self.folder / name)
            sizes = [size for size, _ in self.layout]
            parts = np.split(values, np.cumsum(sizes)[:-1])
        vec.array[:] = self.comm.scatter(parts, root=0)

    def _same_dofs(self) -> bool:
        """Whether the checkpoint's keys are this run's (rank 0 reads, every rank gets it)."""
        same = None
        if self.comm.rank == 0:
            stored = np.load(self.folder / self._keys_file)
            same = stored.shape == self._sorted_keys.shape and np.array_equal(
                stored, self._sorted_keys)
        return self.comm.bcast(same, root=0)

    def _checked_cursor(self) -> dict:
        """cursor.json, once its states are known to be this run's mesh's (else
        :class:`CheckpointError`)."""
        data = None
        if self.comm.rank == 0:
            data = json.loads((self.folder / "cursor.json").read_text())
        data = self.comm.bcast(data, root=0)
        by_coordinates = data.get("order") == "coordinates" and self.unique
        if not (self._same_dofs() if by_coordinates else data["layout"] == self.layout):
            raise CheckpointError(
                f"{self.folder}: written for another mesh"
                + ("" if by_coordinates else " distribution") + " than this run's; run "
                "without --resume")
        return data

    def load_records(self) -> list[StepRecord]:
        """The records of :meth:`save_records` (a run that is not a path)."""
        return [StepRecord(**r) for r in self._checked_cursor()["records"]]

    def check_field(self) -> None:
        """A field's checkpoint besides the displacement's (``name``): its states are this
        run's mesh's, else :class:`CheckpointError`."""
        if not self._same_dofs():
            raise CheckpointError(f"{self.folder}: its {self.name} was written for another "
                                  "mesh than this run's; run without --resume")

    def load(self) -> Resume:
        """The :class:`Resume` of the last cursor, ``u`` set to its state (the scene and the
        rank count checked before by :func:`refusal`). Raises :class:`CheckpointError`
        when the mesh is distributed otherwise than when it was written."""
        data = self._checked_cursor()
        c = data["cursor"]
        if set(c) != {f.name for f in dataclasses.fields(PathCursor)}:
            raise CheckpointError(f"{self.folder}: written by another version of hydrofold "
                                  "(its cursor's fields differ); run without --resume")
        cursor = PathCursor(**{**c, "inertia": Inertia(**c["inertia"])})
        records = [StepRecord(**r) for r in data["records"]]
        critical = [CriticalPoint(**{**p, "bracket": tuple(p["bracket"])})
                    for p in data["critical_points"]]
        earlier = []
        for index in range(len(cursor.earlier_loads)):
            earlier.append(self.u.x.petsc_vec.duplicate())
            self._read_vector(f"earlier_{index}.npy", earlier[-1])
        self.load_state(cursor.records - 1)
        return Resume(cursor, records, critical, earlier, tuple(data["iterations"]))

    def load_state(self, index: int) -> None:
        """Set ``u`` to the converged state number ``index``."""
        self._read_vector(f"{self.name}_{index:05d}.npy", self.u.x.petsc_vec)
        self.u.x.scatter_forward()
