"""CSV result tables: a header row and data rows, written atomically.

One writer for every table hydrofold writes (:func:`write_csv`): floats are formatted
(``.8g`` unless told), everything else is written as ``str`` gives it, so a caller that
needs a column in another format passes it as text. Lines end with ``\\n``. Import-light:
NumPy only, no MPI import (a communicator is passed in).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from hydrofold.io import atomic


class _Comm(Protocol):
    """What :func:`write_csv` needs of an MPI communicator."""

    rank: int


def read_rows(path: str | Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header, as dicts of strings ([] if there is no file)."""
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]],
             float_format: str = ".8g") -> str:
    """The CSV text of ``header`` and ``rows``: floats (Python or NumPy) formatted with
    ``float_format``, other cells by ``str``; quoted where a cell holds a comma."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([format(v, float_format) if isinstance(v, float | np.floating) else v
                         for v in row])
    return buffer.getvalue()


def write_csv(path: str | os.PathLike, header: Sequence[str], rows: Iterable[Sequence[Any]],
              comm: _Comm | None = None, float_format: str = ".8g") -> Path:
    """Write the table (:func:`csv_text`) to ``path`` atomically; returns the path.

    ``comm``: for a collective caller (every rank holds the same rows), only its rank 0
    writes; None: this process writes (serial callers, or a caller that is already on
    rank 0 only)."""
    if comm is None or comm.rank == 0:
        atomic.write_text(path, csv_text(header, rows, float_format))
    return Path(path)
