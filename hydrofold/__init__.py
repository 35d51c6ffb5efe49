"""hydrofold: FEniCSx toolkit for self-folding swelling bilayers (mm, MPa, s; mu by kT)."""

from importlib import metadata as _metadata
from pathlib import Path as _Path


def _source_tree_version() -> str:
    """Version from pyproject.toml, the one place it is written (when run from a checkout)."""
    import tomllib

    pyproject = _Path(__file__).resolve().parent.parent / "pyproject.toml"
    with open(pyproject, "rb") as f:
        return tomllib.load(f)["project"]["version"]


try:
    __version__ = _metadata.version("hydrofold")
except _metadata.PackageNotFoundError:  # run from the source tree via env/run (PYTHONPATH)
    __version__ = _source_tree_version()
