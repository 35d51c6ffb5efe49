"""The rims' effect on the square of FIG. 2: corner displacements against mu, with and without.

Reads two finished runs (``hydrofold run square`` and ``hydrofold run square-norim``) and draws
the out-of-plane displacement of a corner of each diagonal against mu for both, critical
points and jumps marked, into one PNG:

    env/run python3 benchmarks/rim_effect.py results/square results/square-norim OUT.png

Only the runs' path.csv, critical.json and status.json are read (no FEniCSx needed); a run
that did not complete (e.g. the ``.partial`` folder of a stopped one) is labelled with the
last μ it reached.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from hydrofold.io.plots import figure, save_figure

CORNERS = {"corner": "corner (5, 5)", "corner2": "corner (5, −5)"}


def read_run(folder: Path) -> tuple[dict[str, list], list[dict]]:
    """path.csv as columns (floats where they parse) and critical.json of a finished run."""
    with open(folder / "path.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    columns: dict[str, list] = {key: [] for key in rows[0]}
    for row in rows:
        for key, value in row.items():
            try:
                columns[key].append(float(value))
            except ValueError:
                columns[key].append(value)
    return columns, json.loads((folder / "critical.json").read_text())


def finished(folder: Path) -> bool:
    """Whether the run in ``folder`` completed (a ``.partial`` folder of a stopped run has
    no status.json)."""
    status = folder / "status.json"
    return status.exists() and json.loads(status.read_text()).get("state") == "complete"


def plot(runs: dict[str, Path], out: Path) -> None:
    fig, ax = figure(size=(7.0, 4.5))
    styles = {0: "-", 1: "--"}
    for k, (label, folder) in enumerate(runs.items()):
        columns, critical = read_run(folder)
        mu = columns["mu"]
        if not finished(folder):
            label += f" (stopped at μ = {mu[-1]:.4g})"
        for j, (name, corner) in enumerate(CORNERS.items()):
            uz = columns[f"{name}_uz_mm"]
            ax.plot(mu, uz, styles[k], color=f"C{j}", lw=1.5, label=f"{label}: {corner}")
            jumps = [i for i, kind in enumerate(columns["kind"]) if kind == "jump"]
            for i in jumps:
                ax.plot([mu[i - 1], mu[i]], [uz[i - 1], uz[i]], ":", color="k", lw=1.0)
        for point in critical:
            ax.axvline(point["mu_c"], color="red" if k == 0 else "grey", lw=0.7, ls=":")
    ax.set_xlabel("chemical potential μ / kT")
    ax.set_ylabel("out-of-plane displacement u_z (mm)")
    ax.set_title("Square bilayer: rims (solid) against no rims (dashed)")
    ax.invert_xaxis()
    ax.legend(fontsize=8)
    save_figure(out, fig)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: rim_effect.py RIMMED_RUN RIMLESS_RUN OUT.png")
    plot({"rims": Path(sys.argv[1]), "no rims": Path(sys.argv[2])}, Path(sys.argv[3]))
