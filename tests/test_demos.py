"""The demos run at their smallest sizes, serially and on two MPI ranks.

As dolfinx's own demo test does, each demo runs as a subprocess of this (serial) pytest:
``sys.executable demos/NAME.py``, then ``mpirun -n 2 sys.executable demos/NAME.py``, in a
fresh temporary folder, with the environment variables of its smallest run (each demo's
"Running it" section). A run passes when it exits with 0 and every file it promises exists
and is not empty (a CSV: a header and at least one row); the 2-rank run must also give the
serial run's numbers (:attr:`SmallestRun.same`), when both ran in this session.

These tests are marked ``dolfinx`` but not ``mpi``: the MPI variant starts ``mpirun``
itself, so the suite's own ``mpirun -n 2 pytest -m mpi`` must not collect it (every rank
would start two more); under an MPI launcher they skip. Demos whose smallest run takes
minutes (:attr:`SmallestRun.slow`) run only with ``HYDROFOLD_TEST_SLOW_DEMOS=1``. The runs of
every demo but those in :data:`QUICK_DEMOS` are marked ``slow`` (``make test-slow``).
"""

import csv
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

DEMOS = Path(__file__).resolve().parents[1] / "demos"
#: Longest a smallest run may take (s) before it counts as hung.
TIMEOUT = 1800
#: Serial against 2-rank numbers: the same equilibria, solved to Newton's rtol 1e-10, on
#: another partition (round-off), as written (8 to 12 significant digits).
RTOL, ATOL = 1e-5, 1e-9


@dataclass(frozen=True)
class SmallestRun:
    """A demo's smallest run: its environment variables and the files it must write into
    ``HYDROFOLD_DEMO_OUT`` (paths relative to it)."""

    options: dict[str, str]
    files: list[str]
    #: CSV file → the columns the 2-rank run must reproduce (RTOL, ATOL).
    same: dict[str, list[str]]
    #: JSON files whose ``state`` must be ``complete`` (a run may fail and still exit 0).
    complete: list[str] = field(default_factory=list)
    #: Why even the smallest run is too slow for every test run (measured), or None.
    slow: str | None = None


SEQUENTIAL = ["time_s", "mean_concentration_mol_per_L"]
SMALLEST = {
    "square": SmallestRun(
        {"HYDROFOLD_DEMO_MU_END": "-0.0102"},
        ["path.csv", "critical.json", "tracked.png", "run.json", "status.json"],
        {"path.csv": ["mu", "energy_mJ", "corner_uz_mm"]},
        complete=["status.json"]),
    "s_strip": SmallestRun(
        {"HYDROFOLD_DEMO_SIZE": "2", "HYDROFOLD_DEMO_UNTIL": "2"},
        ["actuation.csv", "curvature.png", "snapshot_t00002s.png"],
        {"actuation.csv": [*SEQUENTIAL, "thin_half_curvature_per_mm",
                           "thick_half_curvature_per_mm"]}),
    "leaf": SmallestRun(
        {"HYDROFOLD_DEMO_SIZE": "1.5", "HYDROFOLD_DEMO_UNTIL": "0.5"},
        ["actuation.csv", "curvature.png", "snapshot_t00000s.png"],
        {"actuation.csv": [*SEQUENTIAL, "25_um_(tip)_curvature_per_mm"]}),
    "flower": SmallestRun(
        {"HYDROFOLD_DEMO_SIZE": "1.5", "HYDROFOLD_DEMO_UNTIL": "1"},
        ["actuation.csv", "curvature.png", "snapshot_t00001s.png"],
        {"actuation.csv": [*SEQUENTIAL, "thin_petal_curvature_per_mm"]}),
    "helix_ribbon": SmallestRun(
        # On the plate (its solid's smallest run took 20 min, 518 Newton iterations at 5 s).
        {"HYDROFOLD_DEMO_SIZE": "1", "HYDROFOLD_DEMO_UNTIL": "5",
         "HYDROFOLD_DEMO_MODEL": "plate"},
        ["helix.csv", "actuation.csv", "curvature.png", "snapshot_t00005s.png"],
        {"helix.csv": ["time_s", "twist_per_mm", "bending_per_mm"]}),
    "polygon_plates": SmallestRun(
        {"HYDROFOLD_DEMO_SIZE": "1", "HYDROFOLD_DEMO_SHAPES": "rectangle",
         "HYDROFOLD_DEMO_STRETCH_END": "1.004"},
        ["table.md", "summary.json", *(f"rectangle/{name}" for name in (
            "path_free.csv", "path_axis90.csv", "path_axis0.csv", "curvatures.png",
            "energy_density.png", "summary.json"))],
        # Not the principal curvatures: on the nearly round cap their order may swap.
        {f"rectangle/path_{run}.csv": ["stretch", "energy_mJ"]
         for run in ("free", "axis90", "axis0")}),
}

#: The first paper's machines: their CI scenes stopped after two steps (meshing, the
#: continuation and every output, serially and on 2 ranks; tests/test_machines.py checks
#: how they fold).
MACHINE_FILES = ["path.csv", "folds.csv", "folds.png", "tracked.png", "folding.gif",
                 "run.json", "status.json"]
for demo, tracked in [("corner_holes_4", "corner_pp"), ("corner_holes_2_adjacent", "corner_pp"),
                      ("corner_holes_1", "corner_pp"), ("corner_holes_2_opposite", "corner_pp"),
                      ("corner_holes_3", "corner_pp"), ("hole_row_straight", "corner_p"),
                      ("hole_row_bent", "corner_p"), ("airplane", "wing_tip"),
                      ("butterfly", "upper_tip"), ("propeller", "tip0_left"),
                      ("flower_gel", "tip0")]:
    # Two adjacent holes: past the pitchfork at -0.0104158 (without --branch the side must
    # not depend on the partition: it did until 2026-12-24).
    mu_end = "-0.0106" if demo == "corner_holes_2_adjacent" else "-0.0103"
    SMALLEST[demo] = SmallestRun(
        {"HYDROFOLD_DEMO_CI": "1", "HYDROFOLD_DEMO_MU_END": mu_end}, MACHINE_FILES,
        {"path.csv": ["mu", "energy_mJ", f"{tracked}_uz_mm"], "folds.csv": ["angle_deg"]},
        complete=["status.json"])

#: The header every demo starts with (jupytext's light format).
JUPYTEXT_HEADER = ("# ---\n# jupyter:\n#   jupytext:\n#     text_representation:\n"
                   "#       extension: .py\n#       format_name: light\n# ---\n")


#: The demos whose runs `make test` runs (the others are marked slow: `make test-slow`).
QUICK_DEMOS = ("square",)


def _demo_names() -> list[str]:
    return sorted(path.stem for path in DEMOS.glob("*.py"))


def _demo_params() -> list:
    """Each demo in its own group of ``pytest -n N --dist loadgroup`` (its serial and 2-rank
    runs in one worker, in that order, for :attr:`SmallestRun.same`)."""
    return [pytest.param(name, marks=[pytest.mark.xdist_group(f"demo-{name}")]
                         + ([] if name in QUICK_DEMOS else [pytest.mark.slow]))
            for name in sorted(SMALLEST)]


def _under_mpi() -> bool:
    return any(int(os.environ.get(var, "1")) > 1 for var in ("OMPI_COMM_WORLD_SIZE",
                                                             "PMI_SIZE"))


def test_every_demo_has_a_smallest_run():
    assert _demo_names() == sorted(SMALLEST)


@pytest.mark.parametrize("name", _demo_names())
def test_demo_is_a_notebook_safe_tutorial(name):
    """Jupytext header, a title and sections, and no command-line parsing (which exits
    under a notebook kernel: its argv holds the kernel's own options)."""
    text = (DEMOS / f"{name}.py").read_text(encoding="utf-8")
    assert text.startswith(JUPYTEXT_HEADER)
    assert "\n# # " in text and "\n# ## " in text
    assert "argparse" not in text and "sys.argv" not in text


#: Output folders of this session's serial runs, by demo, for the 2-rank comparison.
_SERIAL_OUT: dict[str, Path] = {}


def _run(name: str, tmp_path: Path, launcher: list[str]) -> Path:
    """Run demo ``name`` at its smallest size under ``launcher`` in ``tmp_path``; check the
    exit code and the promised files; returns the output folder."""
    if _under_mpi():
        pytest.skip("starts its own processes; run it from a serial pytest")
    run = SMALLEST[name]
    if run.slow and os.environ.get("HYDROFOLD_TEST_SLOW_DEMOS") != "1":
        pytest.skip(f"smallest run takes minutes: {run.slow}; HYDROFOLD_TEST_SLOW_DEMOS=1 "
                    "runs it")
    out = tmp_path / "out"
    env = {**os.environ, **run.options, "HYDROFOLD_DEMO_OUT": str(out)}
    start = time.perf_counter()
    result = subprocess.run([*launcher, sys.executable, str(DEMOS / f"{name}.py")],
                            cwd=tmp_path, env=env, capture_output=True, text=True,
                            timeout=TIMEOUT)
    print(f"{' '.join(launcher) or 'serial'} {name}: {time.perf_counter() - start:.1f} s")
    assert result.returncode == 0, (f"{name} exited with {result.returncode}:\n"
                                    f"{result.stdout[-2000:]}\n{result.stderr[-4000:]}")
    for relative in run.files:
        path = out / relative
        assert path.is_file() and path.stat().st_size > 0, f"{name}: no {relative}"
        if path.suffix == ".csv":
            assert len(path.read_text().splitlines()) >= 2, f"{name}: {relative} has no rows"
    for relative in run.complete:
        assert json.loads((out / relative).read_text())["state"] == "complete"
    return out


def _columns(path: Path, names: list[str]) -> np.ndarray:
    """The named columns of a CSV file as floats (rows × names)."""
    with open(path, newline="") as f:
        return np.array([[float(row[n]) for n in names] for row in csv.DictReader(f)])


@pytest.mark.dolfinx
@pytest.mark.parametrize("name", _demo_params())
def test_demo_runs_serially(name, tmp_path):
    _SERIAL_OUT[name] = _run(name, tmp_path, [])


@pytest.mark.dolfinx
@pytest.mark.parametrize("name", _demo_params())
def test_demo_runs_on_two_ranks(name, tmp_path):
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.skip("no mpirun on PATH")
    # Unbound ranks that yield while they wait: under `pytest -n N` other tests share the cores.
    out = _run(name, tmp_path, [mpirun, "-n", "2", "--bind-to", "none",
                                "--mca", "mpi_yield_when_idle", "1"])
    if name not in _SERIAL_OUT:
        return  # the serial run did not run in this session: nothing to compare with
    for relative, names in SMALLEST[name].same.items():
        serial = _columns(_SERIAL_OUT[name] / relative, names)
        parallel = _columns(out / relative, names)
        assert parallel.shape == serial.shape, f"{name}: {relative} has other rows"
        np.testing.assert_allclose(parallel, serial, rtol=RTOL, atol=ATOL,
                                   err_msg=f"{name}: {relative} {names}")
