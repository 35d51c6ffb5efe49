"""Two results folders of one scene side by side: the same states, critical points, fold
angles and files? (A run on one rank against one on several, or before and after a change.)

Import-light: NumPy only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrofold.io.tables import read_rows

#: The tables compared row by row.
TABLES = ("path.csv", "folds.csv")


@dataclass(frozen=True)
class TableDifference:
    """How one CSV table of two runs differs."""

    rows: tuple[int, int]
    #: Whether the text columns (the states' kinds, the folds' names) are the same.
    same_text: bool
    #: The largest |a − b| over the numeric columns but the iteration counts (round-off
    #: can cost one run a Newton iteration more), each against the largest magnitude of the
    #: columns in its unit (a displacement against the largest displacement: a component
    #: that is round-off in both runs is no difference), and its column.
    largest: float
    column: str
    #: Rows whose iteration counts differ.
    other_iterations: int


@dataclass(frozen=True)
class ResultsDifference:
    """How two results folders of one scene differ."""

    states: tuple[str, str]
    #: The files each wrote, relative to its folder (an ADIOS2 ``.bp`` folder as one entry:
    #: its inside is ADIOS2's, one data file per aggregator).
    files: tuple[list[str], list[str]]
    tables: dict[str, TableDifference]
    #: Each run's critical points as (kind, load).
    critical: tuple[list[tuple[str, float]], list[tuple[str, float]]]

    def problems(self, rtol: float = 1e-5, load_tol: float = 1e-9) -> list[str]:
        """What differs beyond ``rtol`` (:attr:`TableDifference.largest`) and
        critical loads beyond ``load_tol``, in words; [] when the runs agree."""
        found = []
        if self.states[0] != self.states[1]:
            found.append(f"states {self.states[0]} / {self.states[1]}")
        if self.files[0] != self.files[1]:
            a, b = (set(f) for f in self.files)
            found.append(f"files only in the first {sorted(a - b)}, only in the second "
                         f"{sorted(b - a)}")
        for name, table in self.tables.items():
            if table.rows[0] != table.rows[1] or not table.same_text:
                found.append(f"{name}: rows {table.rows[0]} / {table.rows[1]}, "
                             f"{'same' if table.same_text else 'other'} kinds")
            elif table.largest > rtol:
                found.append(f"{name}: {table.column} differs by {table.largest:.3g} of its "
                             f"largest value (allowed {rtol:g})")
        kinds = [[kind for kind, _ in c] for c in self.critical]
        loads = [np.array([load for _, load in c]) for c in self.critical]
        if kinds[0] != kinds[1]:
            found.append(f"critical points {self.critical[0]} / {self.critical[1]}")
        elif len(loads[0]) and np.max(np.abs(loads[0] - loads[1])) > load_tol:
            found.append(f"critical loads {loads[0].tolist()} / {loads[1].tolist()} "
                         f"(allowed {load_tol:g})")
        return found


def compare_results(a: Path, b: Path) -> ResultsDifference:
    """How the results folders ``a`` and ``b`` (of one scene) differ."""
    return ResultsDifference(
        states=(_state(a), _state(b)),
        files=(written_files(a), written_files(b)),
        tables={name: compare_tables(a / name, b / name) for name in TABLES
                if (a / name).exists() or (b / name).exists()},
        critical=(_critical(a), _critical(b)))


def written_files(folder: Path) -> list[str]:
    """The files under ``folder``, relative to it, sorted; a ``.bp`` folder as itself."""
    found = []
    for path in sorted(folder.rglob("*")):
        if any(parent.suffix == ".bp" for parent in path.relative_to(folder).parents):
            continue
        if path.is_file() or path.suffix == ".bp":
            found.append(str(path.relative_to(folder)))
    return found


def compare_tables(a: Path, b: Path) -> TableDifference:
    """How the CSV tables ``a`` and ``b`` differ (:class:`TableDifference`)."""
    rows_a, rows_b = read_rows(a), read_rows(b)
    text_a, numbers_a = _split_columns(rows_a)
    text_b, numbers_b = _split_columns(rows_b)
    largest, column, other_iterations = 0.0, "", 0
    if len(rows_a) == len(rows_b):
        keys = sorted(numbers_a.keys() & numbers_b.keys())
        scales: dict[str, float] = {}
        for key in keys:
            scales[_unit(key)] = max(scales.get(_unit(key), 0.0),
                                     float(np.nanmax(np.abs(numbers_a[key]), initial=0.0)))
        for key in keys:
            x, y = numbers_a[key], numbers_b[key]
            if "iterations" in key:
                other_iterations = max(other_iterations, int(np.count_nonzero(x != y)))
                continue
            apart = np.where(np.isnan(x) & np.isnan(y), 0.0, np.abs(x - y))
            difference = float(np.nanmax(np.where(np.isnan(apart), np.inf, apart),
                                         initial=0.0)) / (scales[_unit(key)] or 1.0)
            if difference > largest:
                largest, column = difference, key
    return TableDifference((len(rows_a), len(rows_b)), text_a == text_b, largest, column,
                           other_iterations)


def _split_columns(rows: list[dict[str, str]]) -> tuple[dict[str, list[str]],
                                                         dict[str, np.ndarray]]:
    """(text columns, numeric columns) of a table; empty cells are NaN."""
    text, numbers = {}, {}
    for key in rows[0] if rows else []:
        values = [row[key] for row in rows]
        try:
            numbers[key] = np.array([float(v) if v != "" else np.nan for v in values])
        except ValueError:
            text[key] = values
    return text, numbers


def _unit(column: str) -> str:
    """A column's unit, the end of its name (``corner_uz_mm`` → ``mm``)."""
    return column.rsplit("_", 1)[-1]


def _state(folder: Path) -> str:
    path = folder / "status.json"
    return json.loads(path.read_text())["state"] if path.exists() else "no status.json"


def _critical(folder: Path) -> list[tuple[str, float]]:
    path = folder / "critical.json"
    if not path.exists():
        return []
    points = json.loads(path.read_text())
    # The load's key is the load's name with "_c": mu_c, stretch_c, ...
    return [(c["kind"], float(next(v for k, v in c.items() if k.endswith("_c"))))
            for c in points]
