"""Test set-up: MPI-quiet logs and the ``dolfinx`` marker.

* Under `mpirun -n N` only rank 0 reports, so the log reads like a serial run; the ranks
  agree on each phase of each test (:func:`pytest_runtest_makereport`): a test that fails on
  any rank fails on all, and rank 0 reports the other ranks' tracebacks (another rank's
  failure is also printed on its stderr at once, in case the ranks then wait on each other).
* ``pytest.mark.dolfinx`` marks every test that needs the FEniCSx stack (dolfinx, ufl,
  petsc4py, gmsh, basix, mpi4py); everything else runs on a bare Python with NumPy, SciPy and
  matplotlib (``make test-light``: ``pytest -m "not dolfinx"``). A test module whose
  top-level imports need the stack marks all its tests at once with a module-level
  ``pytestmark = [pytest.mark.dolfinx, ...]``; a test in another module marks itself and
  imports the stack inside the test. On a Python where dolfinx cannot be found, such modules
  are not imported at all (their imports would fail during collection, even for deselected
  tests): :func:`pytest_ignore_collect` reads the module's ``pytestmark`` from its source
  with ``ast``, so the marker stays the one declaration. Remaining dolfinx-marked tests are
  skipped there, so a plain ``pytest`` also runs the rest.
* ``pytest.mark.slow`` marks the long runs (the machines, the demos but the square's, every CI
  scene's 2-rank equality, Mansfield's disc, the long hard and resumed paths): ``make test``
  deselects them (``-m "not slow"``), ``make test-slow`` runs only them, CI both.
"""

import ast
import fcntl
import hashlib
import importlib.util
import os
import sys
from pathlib import Path

import pytest

#: Whether the FEniCSx stack is here (found, not imported: importing it is slow).
HAVE_DOLFINX = importlib.util.find_spec("dolfinx") is not None
#: Test modules marked dolfinx that were not collected (no dolfinx).
_NOT_COLLECTED: list[Path] = []


def _launcher_value(what: str, default: int) -> int:
    """This process's rank (``what`` = "RANK") or the job's size ("SIZE") as an MPI
    launcher (Open MPI, MPICH, PMIx) sets it; ``default`` outside one."""
    for var in (f"OMPI_COMM_WORLD_{what}", f"PMI_{what}", f"PMIX_{what}"):
        if var in os.environ:
            return int(os.environ[var])
    return default


def _mpi_rank() -> int:
    return _launcher_value("RANK", 0)


def _mpi_size() -> int:
    return _launcher_value("SIZE", 1)


#: Under mpirun, the communicator on which the ranks agree on the tests' outcomes (a
#: duplicate of COMM_WORLD, so it never meets a test's own messages); None in one process.
_OUTCOMES_COMM = None


def pytest_configure(config):
    global _OUTCOMES_COMM
    if _mpi_rank() > 0:
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process
    if _mpi_size() > 1:
        from mpi4py import MPI

        _OUTCOMES_COMM = MPI.COMM_WORLD.Dup()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under mpirun, a phase (setup, call, teardown) of a test fails on every rank if it
    failed on any: rank 0, the one that reports, names the other ranks and shows their
    tracebacks, and every rank goes on alike (a failed setup skips the call everywhere), so
    a failure on rank 1 alone is neither reported as a pass nor leaves the ranks running
    different tests. Collective over the ranks, once per phase."""
    outcome = yield
    if _OUTCOMES_COMM is None:
        return
    report = outcome.get_result()
    rank = _OUTCOMES_COMM.rank
    text = report.longreprtext if report.failed else None
    if text is not None and rank > 0:
        print(f"rank {rank}: {item.nodeid} failed in {report.when}:\n{text}",
              file=sys.stderr, flush=True)
    texts = _OUTCOMES_COMM.allgather(text)
    others = {r: t for r, t in enumerate(texts) if t is not None and r != rank}
    if not others:
        return
    lines = [f"failed on rank {r} of {len(texts)} ({report.when}):\n{t}"
             for r, t in others.items()]
    if report.failed:
        lines.insert(0, report.longreprtext)
    report.outcome = "failed"
    report.longrepr = "\n\n".join(lines)


def _module_marked_dolfinx(path: Path) -> bool:
    """Whether the module's top-level ``pytestmark`` contains ``pytest.mark.dolfinx``."""
    for node in ast.parse(path.read_text(encoding="utf-8"), str(path)).body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "pytestmark" for t in node.targets):
            return any(isinstance(n, ast.Attribute) and n.attr == "dolfinx"
                       and isinstance(n.value, ast.Attribute) and n.value.attr == "mark"
                       for n in ast.walk(node.value))
    return False


def pytest_ignore_collect(collection_path: Path, config) -> bool | None:
    """Without dolfinx, do not import test modules marked dolfinx as a whole."""
    if HAVE_DOLFINX or collection_path.suffix != ".py" or not collection_path.is_file():
        return None
    if collection_path.name.startswith("test_") and _module_marked_dolfinx(collection_path):
        _NOT_COLLECTED.append(collection_path)
        return True
    return None


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(config, items):
    """A module's tests form one group for ``pytest -n N --dist loadgroup`` (make test):
    they run in one worker process, so module-scoped fixtures (a scene run several tests
    read) run once; a test marked with its own ``xdist_group`` (a demo, a machine) may run
    in another. Without dolfinx, skip the dolfinx-marked tests of the modules that were
    collected."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
    if HAVE_DOLFINX:
        return
    skip = pytest.mark.skip(reason="needs dolfinx (the FEniCSx environment: env/run)")
    for item in items:
        if "dolfinx" in item.keywords:
            item.add_marker(skip)


def pytest_report_collectionfinish(config, start_path, items):
    if _NOT_COLLECTED:
        return (f"dolfinx not found: {len(_NOT_COLLECTED)} test modules marked dolfinx not "
                "collected (run them with env/run)")
    return None


@pytest.fixture
def mpirun() -> str:
    """The path of mpirun, for a test that starts an MPI job itself; skips without mpirun
    or when the test already runs under an MPI launcher."""
    import shutil

    path = shutil.which("mpirun")
    if path is None or _launcher_value("SIZE", 0) > 0:
        pytest.skip("needs mpirun, outside an MPI launcher")
    return path


@pytest.fixture(scope="module")
def shared_tmp(tmp_path_factory):
    """A fresh directory that is the same on every MPI rank (rank 0 creates it)."""
    from mpi4py import MPI

    def make(name: str):
        path = tmp_path_factory.mktemp(name) if MPI.COMM_WORLD.rank == 0 else None
        return MPI.COMM_WORLD.bcast(path, root=0)

    return make


@pytest.fixture(scope="module")
def finished_run(scene_run):
    """Run a scene by name (:func:`scene_run`); returns its status, path.csv rows (dicts of
    strings) and critical.json."""
    import json

    from hydrofold.io.tables import read_rows

    def run(name: str):
        out = scene_run(name)
        return (json.loads((out / "status.json").read_text()), read_rows(out / "path.csv"),
                json.loads((out / "critical.json").read_text()))

    return run


#: Where :func:`scene_run` keeps its runs for other pytest sessions (the serial and the MPI
#: half of `make test` and of `make test-slow`, which set it; otherwise each session keeps
#: its own).
RUNS_VARIABLE = "HYDROFOLD_TEST_RUNS"
REPOSITORY = Path(__file__).resolve().parents[1]


def code_fingerprint() -> str:
    """A hash of everything a run's results depend on in the repository: the package, the
    scenes and the geometries (a run of other code is never taken for this code's)."""
    digest = hashlib.sha256()
    for folder in ("hydrofold", "scenes", "geometries"):
        for path in sorted((REPOSITORY / folder).rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(REPOSITORY)).encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


@pytest.fixture(scope="session")
def scene_run(tmp_path_factory):
    """``scene_run(name, ranks=None)``: the results folder of `hydrofold run NAME` as a user
    runs it (no options), on ``ranks`` ranks (default all of the session's; 1 under mpirun
    runs it on rank 0 alone while the others wait). Each is run once per code
    (:func:`code_fingerprint`) and kept, under $HYDROFOLD_TEST_RUNS when set, so tests
    across modules, xdist workers and the halves of `make test` and `make test-slow` share
    it: the MPI half compares its runs with the serial half's. Read-only: a test that
    changes a run's folder makes a run of its own."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    shared = os.environ.get(RUNS_VARIABLE)
    if comm.rank == 0:
        base = (Path(shared) if shared else tmp_path_factory.mktemp("scene-runs")
                ) / code_fingerprint()
        base.mkdir(parents=True, exist_ok=True)
    base = comm.bcast(base if comm.rank == 0 else None, root=0)

    def run(name: str, ranks: int | None = None) -> Path:
        ranks = ranks or comm.size
        if ranks not in (1, comm.size):
            raise ValueError(f"scene_run: {ranks} ranks in a session of {comm.size}")
        out = base / f"{name}.{ranks}-rank"
        if ranks == comm.size:
            _run_once(name, out, comm)
        else:
            if comm.rank == 0:
                _run_once(name, out, MPI.COMM_SELF)
            comm.barrier()
        return out

    return run


def _run_once(name: str, out: Path, comm) -> None:
    """Run the scene ``name`` into ``out`` on ``comm`` unless a finished run is there; a
    serial session waits for another that is running it (an flock on ``out``.wait)."""
    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    if comm.size > 1:
        if not comm.bcast((out / "status.json").exists() if comm.rank == 0 else None, root=0):
            run_scene(load_scene(name), out, comm=comm, progress=False)
        return
    with open(out.with_name(out.name + ".wait"), "w") as wait:
        fcntl.flock(wait, fcntl.LOCK_EX)
        if not (out / "status.json").exists():
            run_scene(load_scene(name), out, comm=comm, progress=False)
