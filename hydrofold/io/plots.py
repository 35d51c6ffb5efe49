"""Figures for result files: made off-screen, written atomically as PNG.

:func:`figure` makes a :class:`matplotlib.figure.Figure` and its axes without pyplot, so no
backend is selected or switched (no display is needed, on any MPI rank, in CI or in a
notebook whose own pyplot figures stay untouched); :func:`save_figure` writes it through
:func:`hydrofold.io.atomic.write_with`, so a reader never sees half a PNG. Import-light:
matplotlib is imported when a figure is made.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hydrofold.io import atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Resolution of the written PNGs (dots per inch).
DPI = 150


def figure(ncols: int = 1, nrows: int = 1, size: tuple[float, float] = (5.5, 4.0)
           ) -> tuple[Figure, Any]:
    """A figure of ``nrows`` × ``ncols`` axes, ``size`` (width, height) in inches, with
    constrained layout; returns (figure, axes) as ``Figure.subplots`` does (one Axes, or an
    array of them)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(nrows, ncols)


def save_figure(path: str | os.PathLike, fig: Figure, dpi: int = DPI) -> Path:
    """Write ``fig`` to ``path`` as PNG, atomically; returns the path. The caller decides
    which rank draws (the figures here are drawn on rank 0 only)."""
    atomic.write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi))
    return Path(path)
