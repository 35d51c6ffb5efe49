"""Test set-up: MPI-quiet logs and the ``dolfinx`` marker.

* Under `mpirun -n N` only rank 0 reports, so the log reads like a serial run.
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
"""

import ast
import importlib.util
import os
import sys
from pathlib import Path

import pytest

#: Whether the FEniCSx stack is here (found, not imported: importing it is slow).
HAVE_DOLFINX = importlib.util.find_spec("dolfinx") is not None
#: Test modules marked dolfinx that were not collected (no dolfinx).
_NOT_COLLECTED: list[Path] = []


def _mpi_rank() -> int:
    for var in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"):
        if var in os.environ:
            return int(os.environ[var])
    return 0


def pytest_configure(config):
    if _mpi_rank() > 0:
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process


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


@pytest.fixture(scope="module")
def shared_tmp(tmp_path_factory):
    """A fresh directory that is the same on every MPI rank (rank 0 creates it)."""
    from mpi4py import MPI

    def make(name: str):
        path = tmp_path_factory.mktemp(name) if MPI.COMM_WORLD.rank == 0 else None
        return MPI.COMM_WORLD.bcast(path, root=0)

    return make


@pytest.fixture(scope="module")
def finished_run(shared_tmp):
    """Run a scene by name into a fresh folder (the same on every rank); returns its
    status, path.csv rows (dicts of strings) and critical.json."""
    import csv
    import json

    def run(name: str):
        from hydrofold.run import run_scene
        from hydrofold.scene import load_scene

        out = shared_tmp(name) / name
        status = run_scene(load_scene(name), out, progress=False)
        with open(out / "path.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        return status, rows, json.loads((out / "critical.json").read_text())

    return run
