"""The rimless two-layer strip that the end-to-end run tests share: 10 × 1 × 0.2 mm, a
0.5 mm structured grid, gel below and film above, written as a geometry file and run."""

from __future__ import annotations

from pathlib import Path


def strip_geometry(name: str, extra: str = "") -> str:
    """The geometry file of the strip called ``name``; ``extra``: more top-level keys
    (points, folds), as TOML lines."""
    return f"""
name = "{name}"
outline = {{ kind = "rectangle", width = 10.0, height = 1.0 }}
{extra}
[mesh]
size = 0.5
structured = true
[[layers]]
name = "gel"
material = "gel"
thickness = 0.1
[[layers]]
name = "film"
material = "film"
thickness = 0.1
"""


def run_strip(folder: Path, name: str, scene: str, extra: str = "") -> tuple[dict, Path]:
    """Write the strip's geometry (``name``.toml, see :func:`strip_geometry`) and ``scene``
    (whose ``geometry`` key names that file) into ``folder`` on rank 0, run the scene into
    ``folder/out`` on every rank; the status and the results folder."""
    from mpi4py import MPI

    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    if MPI.COMM_WORLD.rank == 0:
        (folder / f"{name}.toml").write_text(strip_geometry(name, extra))
        (folder / "scene.toml").write_text(scene)
    MPI.COMM_WORLD.barrier()
    out = folder / "out"
    return run_scene(load_scene(str(folder / "scene.toml")), out, progress=False), out
