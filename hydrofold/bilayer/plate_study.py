"""The plates' axis study and its report: which axis a plate bends about, and what it costs.

:func:`compare_axes` runs a plate free, then with bending imposed about candidate axes
(:func:`hydrofold.bilayer.plates.run_bending`) and maps the elastic energy per area;
:class:`AxisComparison` holds the results and the energy comparison, keyed by the run: the
imposed axis in degrees from +x, None for the free run (as
:attr:`~hydrofold.bilayer.plate_records.BendingResult.constrained_axis_deg`).
:func:`write_comparison` writes a plate's CSV paths, figures and summary.json (whose keys are
the runs' :func:`run_label`), :func:`read_comparison` reads that summary back and
:func:`comparison_table` tabulates comparisons. Only :func:`compare_axes` needs the FE stack,
and imports it when called. Units: mm, mJ.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydrofold.bilayer.plate_records import BendingResult, PlateState
from hydrofold.io import atomic
from hydrofold.io.plots import figure, save_figure
from hydrofold.scene import EigenstretchLoading
from hydrofold.solver.settings import CriticalPoint

if TYPE_CHECKING:
    from hydrofold.geometry import PlateMesh

#: A run of the study: the imposed axis (degrees from +x), None for the free run.
Run = float | None
#: The candidate axes of :func:`comparison_table`'s columns, by name.
TABLE_AXES = {"y": 90.0, "x": 0.0}


def run_label(run: Run) -> str:
    """The run's name in summaries, progress lines and figures: ``free`` or ``axis 90°``."""
    return "free" if run is None else f"axis {run:g}°"


def run_file_tag(run: Run) -> str:
    """The run's part of a file name: ``free`` or ``axis90`` (path_axis90.csv)."""
    return "free" if run is None else f"axis{run:g}"


# -- the comparison ---------------------------------------------------------------------------
@dataclass
class AxisComparison:
    """The free run and runs with bending imposed about candidate axes (degrees from +x)."""

    name: str
    free: BendingResult
    imposed: dict[float, BendingResult]
    #: Per run (:data:`Run`): the :func:`edge_energy_ratios` of each outline edge.
    edge_ratios: dict[Run, list[float]]

    def runs(self) -> dict[Run, BendingResult]:
        """Every run, the free one first."""
        return {None: self.free, **self.imposed}

    @property
    def imposed_axis(self) -> float:
        """The candidate axis of lowest imposed energy at the final swelling (the paper's
        comparison); NaN if no imposed run finished."""
        finished = [a for a, r in self.imposed.items() if r.failure is None]
        return min(finished, key=lambda a: self.imposed[a].final.energy, default=float("nan"))

    @property
    def imposed_saving(self) -> float:
        """(E_other − E_lower) / E_other over the imposed runs of the two candidates; NaN
        unless both reached the final swelling."""
        return _saving([r.final.energy for r in self.imposed.values() if r.failure is None])

    @property
    def constraint_cost(self) -> float:
        """(E_imposed − E_free) / E_free for :attr:`imposed_axis`: what the extra
        constraints cost where they impose (nearly) the shape the plate takes anyway; a
        saving smaller than this is not resolved by the imposed runs."""
        e_free = self.free.final.energy
        if not np.isfinite(self.imposed_axis):
            return float("nan")
        return (self.imposed[self.imposed_axis].final.energy - e_free) / e_free

    @property
    def released_axis(self) -> float:
        """The candidate whose released cylinder (a free equilibrium) has the lower energy;
        NaN unless every release converged."""
        if any(r.released is None for r in self.imposed.values()):
            return float("nan")
        return min(self.imposed, key=lambda a: self.imposed[a].released.energy)

    @property
    def released_saving(self) -> float:
        """(E_other − E_lower) / E_other over the released cylinders of the two
        candidates; NaN unless both releases converged."""
        released = [r.released for r in self.imposed.values()]
        if any(state is None for state in released):
            return float("nan")
        return _saving([state.energy for state in released])

    @property
    def edge_threshold(self) -> float:
        """The mean of the edge ratios over all edges and runs of the plate: an edge whose
        ratio is below it counts as relaxing (edge effect)."""
        return float(np.mean([r for v in self.edge_ratios.values() for r in v]))

    def relaxing_edges(self, run: Run) -> int:
        """How many outline edges relax (ratio below :attr:`edge_threshold`) in ``run``."""
        threshold = self.edge_threshold
        return int(sum(r < threshold for r in self.edge_ratios[run]))


def _saving(energies: list[float]) -> float:
    """(E_second − E_lowest) / E_second; NaN for fewer than two energies."""
    if len(energies) < 2:
        return float("nan")
    lowest, second = sorted(energies)[:2]
    return (second - lowest) / second


def edge_energy_ratios(outline: np.ndarray, shapes: np.ndarray, density: np.ndarray,
                       band: float) -> list[float]:
    """For each edge of the polygon ``outline`` (k × 2, mm, in order), the mean areal energy
    density of the columns (footprints ``shapes``, m × 4 × 2 mm; ``density``, m, mJ/mm²)
    within ``band`` (mm) of the edge's middle 60 %, divided by that of the interior (farther
    than 2·band from every edge). Below 1: the edge relaxes (edge effect)."""
    centres = shapes.mean(axis=1)
    k = len(outline)
    distances = []
    for i in range(k):
        a, b = outline[i], outline[(i + 1) % k]
        t = np.clip((centres - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        distances.append((t, np.linalg.norm(centres - (a + t[:, None] * (b - a)), axis=1)))
    nearest = np.min([d for _, d in distances], axis=0)
    interior = density[nearest > 2 * band].mean()
    ratios = []
    for t, d in distances:
        chosen = (d <= band) & (t > 0.2) & (t < 0.8)
        ratios.append(float(density[chosen].mean() / interior))
    return ratios


def compare_axes(plate: PlateMesh, axes: Sequence[float] = (90.0, 0.0),
                 loading: EigenstretchLoading = EigenstretchLoading(),  # noqa: B008 (frozen)
                 band: float = 1.0, progress: Callable[[str, PlateState], None] | None = None
                 ) -> tuple[AxisComparison, dict]:
    """The free run, then one run per candidate axis with bending imposed about it.
    Returns the comparison and, on rank 0, the energy maps {run: (shapes, density)} of
    :func:`~hydrofold.bilayer.plates.areal_energy_density` (``band``, mm: the edge band of
    :func:`edge_energy_ratios`). ``progress(label, state)`` sees every converged state."""
    from hydrofold.bilayer.plates import areal_energy_density, outline_polygon, run_bending

    polygon = outline_polygon(plate)
    maps, ratios, results = {}, {}, {}
    for axis in (None, *axes):
        label = run_label(axis)
        result, solid = run_bending(plate, loading, constrained_axis_deg=axis,
                                    progress=None if progress is None
                                    else (lambda s, label=label: progress(label, s)))
        results[axis] = result
        gathered = areal_energy_density(solid)
        if gathered is not None:
            maps[axis] = gathered
            ratios[axis] = edge_energy_ratios(polygon, *gathered, band)
        ratios[axis] = plate.mesh.comm.bcast(ratios.get(axis), root=0)
    free = results.pop(None)
    return AxisComparison(plate.geometry.name, free, results, ratios), maps


# -- files: summary, paths, figures -----------------------------------------------------------
def comparison_summary(comparison: AxisComparison) -> dict:
    """The comparison as summary.json records it (runs keyed by :func:`run_label`)."""
    runs = comparison.runs()
    return {
        "name": comparison.name,
        "critical_points": [dataclasses.asdict(c) for c in comparison.free.critical],
        "runs": {run_label(run): _final_summary(r) for run, r in runs.items()},
        "imposed_axis_deg": comparison.imposed_axis,
        "imposed_saving": comparison.imposed_saving,
        "constraint_cost": comparison.constraint_cost,
        "released_axis_deg": comparison.released_axis,
        "released_saving": comparison.released_saving,
        "edge_ratios": {run_label(run): v for run, v in comparison.edge_ratios.items()},
        "edge_threshold": comparison.edge_threshold,
        "edges_with_edge_effect": {run_label(run): comparison.relaxing_edges(run)
                                   for run in comparison.edge_ratios},
    }


def read_comparison(summary: dict) -> AxisComparison:
    """The comparison of a :func:`comparison_summary` (e.g. read from summary.json), with
    each run's final state only (``states`` = [final], kind ``final``; the summary keeps
    no path) and the free run's critical points."""
    free, imposed, ratios = None, {}, {}
    for label, record in summary["runs"].items():
        run = record["imposed_axis_deg"]
        released = record.get("released")
        result = BendingResult(
            [_read_state(record, "final")], constrained_axis_deg=run,
            failure=record["failure"],
            released=None if released is None else _read_state(released, "released"))
        ratios[run] = summary["edge_ratios"][label]
        if run is None:
            result.critical = [CriticalPoint(**c) for c in summary["critical_points"]]
            free = result
        else:
            imposed[run] = result
    return AxisComparison(summary["name"], free, imposed, ratios)


def write_comparison(out, comparison: AxisComparison, maps: dict,
                     polygon: np.ndarray) -> dict:
    """path_<run>.csv, energy_density.png, curvatures.png and summary.json in ``out``;
    returns the summary (:func:`comparison_summary`). ``maps``: the energy maps of
    :func:`compare_axes`; ``polygon``: the plate's outline (k × 2, mm). An edge counts as
    relaxing (edge effect) where its ratio of :func:`edge_energy_ratios` is below
    :attr:`AxisComparison.edge_threshold`. Rank 0 writes (call on every rank)."""
    from mpi4py import MPI

    out = Path(out)
    summary = comparison_summary(comparison)
    if MPI.COMM_WORLD.rank != 0:
        return summary
    for run, result in comparison.runs().items():
        atomic.write_text(out / f"path_{run_file_tag(run)}.csv", _path_csv(result))
    _plot_maps(out / "energy_density.png", comparison, maps, polygon)
    _plot_curvatures(out / "curvatures.png", comparison)
    atomic.write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def _path_csv(result: BendingResult) -> str:
    rows = ["stretch,kind,negative_eigenvalues,kappa1_per_mm,kappa2_per_mm,axis_deg,"
            "energy_mJ"]
    rows += [f"{s.stretch:.8g},{s.kind},{s.negative_eigenvalues},{s.curvatures[0]:.6g},"
             f"{s.curvatures[1]:.6g},{s.axis_deg:.3f},{s.energy:.10g}" for s in result.states]
    return "\n".join(rows) + "\n"


def _final_summary(result: BendingResult) -> dict:
    summary = _state_summary(result.final)
    summary.update(imposed_axis_deg=result.constrained_axis_deg, failure=result.failure)
    if result.constrained_axis_deg is not None:
        summary["released"] = None if result.released is None else \
            _state_summary(result.released)
    return summary


def _state_summary(state: PlateState) -> dict:
    return {"stretch": state.stretch, "energy_mJ": state.energy,
            "kappa_per_mm": list(state.curvatures), "axis_deg": state.axis_deg,
            "negative_eigenvalues": state.negative_eigenvalues}


def _read_state(record: dict, kind: str) -> PlateState:
    """The :class:`PlateState` of a :func:`_state_summary` (which does not keep the kind)."""
    k1, k2 = record["kappa_per_mm"]
    return PlateState(record["stretch"], kind, record["negative_eigenvalues"], (k1, k2),
                      record["axis_deg"], record["energy_mJ"])


# -- the table over plates --------------------------------------------------------------------
def comparison_table(comparisons: Sequence[AxisComparison]) -> str:
    """Markdown table of comparisons with runs about y = 90° and x = 0° (:data:`TABLE_AXES`):
    the free run's critical points and final state, the imposed runs (the paper's
    comparison: lower one, saving, the constraint's own cost), the released cylinders (free
    equilibria: energy, negative eigenvalues, lower one, saving) and the relaxing-edge
    counts (free / y / x)."""
    rows = ["| plate | critical points of the free run (λs) | free: axis (°), negative | "
            "κ1, κ2 free (1/mm) | E free (mJ) | imposed about y / x: E (mJ, negative) | "
            "imposed: lower, saving | constraint cost | released about y / x: E (mJ, "
            "negative) | released: lower, saving | relaxing edges free / y / x |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    rows += [_table_row(comparison) for comparison in comparisons]
    return "\n".join(rows) + "\n"


def _table_row(comparison: AxisComparison) -> str:
    free = comparison.free.final
    y, x = (comparison.imposed[TABLE_AXES[name]] for name in ("y", "x"))
    critical = ", ".join(f"{c.load_c:.4f} ({c.kind} ×{c.multiplicity}"
                         f"{', switched' if c.switched else ''})"
                         for c in comparison.free.critical) or "none"
    imposed = {name: (r.final.energy if r.failure is None else None)
               for name, r in (("y", y), ("x", x))}
    released = {name: (None if r.released is None else r.released.energy)
                for name, r in (("y", y), ("x", x))}
    cost = "—" if imposed["y"] is None or imposed["x"] is None else \
        f"{100 * (min(imposed.values()) - free.energy) / free.energy:.4f} %"
    k1, k2 = free.curvatures
    edges = " / ".join(str(comparison.relaxing_edges(run))
                       for run in (None, TABLE_AXES["y"], TABLE_AXES["x"]))
    return (f"| {comparison.name} | {critical} | {free.axis_deg:.2f}, "
            f"{free.negative_eigenvalues} | {k1:+.3f}, {k2:+.3f} | "
            f"{_energy_cell(free, comparison.free.failure)} | "
            f"{_energy_cell(y.final, y.failure)} / {_energy_cell(x.final, x.failure)} | "
            f"{_lower(imposed)} | {cost} | "
            f"{_energy_cell(y.released)} / {_energy_cell(x.released)} | {_lower(released)} | "
            f"{edges} |")


def _energy_cell(state: PlateState | None, failure: str | None = None) -> str:
    """A state's energy (mJ) and negative eigenvalues, or where its run stopped."""
    if state is None:
        return "not converged"
    if failure is not None:
        return f"stopped at λs = {state.stretch:.4f}"
    return f"{state.energy:.6f} ({state.negative_eigenvalues})"


def _lower(energies: dict[str, float | None]) -> str:
    """The name of the lower of two energies and its saving, ``equal`` at round-off, ``—``
    if one is missing."""
    if any(e is None for e in energies.values()):
        return "—"
    (a, ea), (b, eb) = sorted(energies.items(), key=lambda item: item[1])
    if eb - ea <= 1e-12 * eb:  # round-off: equivalent axes
        return f"equal ({(eb - ea) / eb:.0e})"
    return f"{a}, {100 * (eb - ea) / eb:.4f} %"


# -- figures ----------------------------------------------------------------------------------
def _plot_maps(path, comparison: AxisComparison, maps: dict, polygon: np.ndarray) -> None:
    from matplotlib.collections import PolyCollection

    runs = comparison.runs()
    threshold = comparison.edge_threshold
    vmax = max(float(np.percentile(d, 99)) for _, d in maps.values())
    fig, axes = figure(ncols=len(runs), size=(4.2 * len(runs), 4.2))
    for ax, (run, result) in zip(axes, runs.items()):
        shapes, density = maps[run]
        collection = PolyCollection(shapes, array=density, cmap="viridis", clim=(0, vmax),
                                    edgecolors="none")
        ax.add_collection(collection)
        axis = result.final.axis_deg if result.constrained_axis_deg is None \
            else result.constrained_axis_deg
        a, r = np.radians(axis), np.abs(polygon).max()
        ax.plot([-r * np.cos(a), r * np.cos(a)], [-r * np.sin(a), r * np.sin(a)], "w--", lw=1)
        for i, ratio in enumerate(comparison.edge_ratios[run]):
            if ratio < threshold:
                ax.plot(*(0.5 * (polygon[i] + polygon[(i + 1) % len(polygon)])), "rx", ms=9,
                        mew=2)
        closed = np.vstack([polygon, polygon[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "k-", lw=0.8)
        ax.set_aspect("equal")
        ax.set_title(f"{run_label(run)}: E = {result.final.energy:.4f} mJ", fontsize=9)
        ax.set_xlabel("x (mm)")
    fig.colorbar(collection, ax=axes, label="elastic energy per area (mJ/mm²)")
    fig.suptitle(f"{comparison.name}: imposed about {comparison.imposed_axis:g}° saves "
                 f"{100 * comparison.imposed_saving:.3f} %, released cylinders: "
                 f"{comparison.released_axis:g}° lower by {100 * comparison.released_saving:.4f} %"
                 " (x: edge effect)")
    save_figure(path, fig)


def _plot_curvatures(path, comparison: AxisComparison) -> None:
    fig, ax = figure()
    states = comparison.free.states
    s = np.array([st.stretch for st in states])
    k = np.array([st.curvatures for st in states])
    ax.plot(s, np.abs(k[:, 0]), "o-", ms=3, label="|κ1| (free)")
    ax.plot(s, np.abs(k[:, 1]), "s-", ms=3, label="|κ2| (free)")
    for c in comparison.free.critical:
        ax.axvline(c.load_c, color="k", ls=":", lw=0.8)
    ax.set_xlabel("PEGDA eigenstretch λs")
    ax.set_ylabel("principal curvature at the centre (1/mm)")
    ax.set_title(f"{comparison.name}: sphere → cylinder (dotted: critical points)")
    ax.legend(fontsize=8)
    save_figure(path, fig)
