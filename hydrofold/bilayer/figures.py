"""Figures 3A–3D, 4 and 5 of the second paper from the analytic model (PNG + CSV each).

``hydrofold bilayer figure NAME --out DIR`` writes ``DIR/fig<NAME>.png`` and
``DIR/fig<NAME>.csv`` (the plotted numbers); ``all`` writes every figure and
``summary.json`` with the numbers quoted in the docs.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerMaterial,
    actuation_time,
    blocked_force,
    curvature,
    final_curvature,
)
from hydrofold.io import atomic
from hydrofold.io.plots import figure, save_figure
from hydrofold.io.tables import write_csv

#: The strips of Fig. 3A/3B: PEGDA thicknesses (mm) on a 0.635 mm total, 20 × 5 mm.
FIG3_PEGDA = (0.025, 0.038, 0.051, 0.076, 0.102)
TOTAL = 0.635
STRIP_LENGTH, STRIP_WIDTH = 20.0, 5.0
#: Fig. 3D: 51 µm PEGDA on these PPGDMA thicknesses (mm).
FIG3D_SUPPORT = (0.380, 0.635, 1.000)
#: "A conventional hydrogel layer with the identical geometry" (Fig. 3C): our choice of
#: E = 0.2 MPa ("a few hundreds of kPa" in the paper's introduction), with the PEGDA's
#: swelling and diffusivity, so that only the active layer's stiffness differs.
HYDROGEL = TABLE1.replace(E1=0.2)


def _figure(width: float = 8.0, height: float = 3.4, ncols: int = 2):
    """A figure of ``ncols`` axes side by side, ``width`` × ``height`` inches."""
    return figure(ncols=ncols, size=(width, height))


def _curvature_map(fig, ax, X, Y, K) -> None:
    """Filled contours of the final curvature on log-spaced levels, labelled lines."""
    from matplotlib.colors import LogNorm

    levels = np.geomspace(K.min(), K.max(), 25)
    filled = ax.contourf(X, Y, K, levels=levels, norm=LogNorm(), cmap="viridis")
    fig.colorbar(filled, ax=ax, label="final curvature (1/mm)", format="%.2g")
    lines = ax.contour(X, Y, K, levels=[0.05, 0.1, 0.2, 0.3, 0.5, 1.0], colors="w",
                       linewidths=0.6)
    ax.clabel(lines, fmt="%g", fontsize=7)


def _save(out: Path, name: str, fig, header: list[str], rows) -> dict[str, Path]:
    """``fig<name>.png`` and ``fig<name>.csv`` (the plotted numbers) in ``out``."""
    png = save_figure(out / f"fig{name}.png", fig)
    table = write_csv(out / f"fig{name}.csv", header, rows)
    return {"png": png, "csv": table}


def fig3ab(out: Path, material: BilayerMaterial = TABLE1) -> dict:
    """3A: κ(t) for the five PEGDA thicknesses; 3B: t85 and final κ against h1."""
    fig, (ax_a, ax_b) = _figure()
    t = np.linspace(0.0, 300.0, 301)
    rows, summary = [], {}
    for h1 in FIG3_PEGDA:
        kappa = curvature(t, h1, TOTAL - h1, material)
        ax_a.plot(t, kappa, label=f"{h1 * 1e3:.0f} µm")
        t85 = actuation_time(h1, TOTAL - h1, material)
        final = final_curvature(h1, TOTAL - h1, material.E1, material.E2,
                                material.equilibrium_stretch)
        summary[f"{h1 * 1e3:.0f}um"] = {"t85_s": t85, "final_curvature_per_mm": final}
        rows += [[h1, ti, ki] for ti, ki in zip(t, kappa)]
    ax_a.set_xlabel("time (s)")
    ax_a.set_ylabel("curvature κ (1/mm)")
    ax_a.set_title("Fig. 3A: total 0.635 mm")
    ax_a.legend(title="PEGDA")
    h = np.linspace(0.01, 0.15, 57)
    t85 = [actuation_time(x, TOTAL - x, material) for x in h]
    final = final_curvature(h, TOTAL - h, material.E1, material.E2, material.equilibrium_stretch)
    ax_b.plot(h * 1e3, t85, "C0")
    ax_b.plot([x * 1e3 for x in FIG3_PEGDA], [v["t85_s"] for v in summary.values()], "C0o")
    ax_b.set_xlabel("PEGDA thickness (µm)")
    ax_b.set_ylabel("actuation time t85 (s)", color="C0")
    twin = ax_b.twinx()
    twin.plot(h * 1e3, final, "C3--")
    twin.set_ylabel("final curvature (1/mm)", color="C3")
    ax_b.set_title("Fig. 3B")
    files = _save(out, "3ab", fig, ["h1_mm", "t_s", "curvature_per_mm"], rows)
    return {"files": files, "strips": summary}


def fig3c(out: Path, material: BilayerMaterial = TABLE1) -> dict:
    """3C: actuation (blocked) force of the 51 µm / 0.635 mm strip and of a hydrogel one."""
    fig, (ax, ax_ratio) = _figure()
    h1 = 0.051
    t = np.linspace(0.0, 300.0, 301)
    force = blocked_force(t, h1, TOTAL - h1, STRIP_LENGTH, STRIP_WIDTH, material)
    gel = blocked_force(t, h1, TOTAL - h1, STRIP_LENGTH, STRIP_WIDTH, HYDROGEL)
    ax.plot(t, force * 1e3, label=f"PEGDA, E1 = {material.E1:g} MPa")
    ax.plot(t, gel * 1e3, "--", label=f"hydrogel, E1 = {HYDROGEL.E1:g} MPa")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("blocked tip force (mN)")
    ax.set_title("Fig. 3C: 51 µm on 0.635 mm, 20 × 5 mm")
    ax.legend()
    ratio = force[1:] / gel[1:]
    ax_ratio.plot(t[1:], ratio)
    ax_ratio.set_xlabel("time (s)")
    ax_ratio.set_ylabel("PEGDA / hydrogel force")
    files = _save(out, "3c", fig, ["t_s", "pegda_force_N", "hydrogel_force_N"],
                  [[a, b, c] for a, b, c in zip(t, force, gel)])
    return {"files": files, "final_force_N": float(force[-1]),
            "final_hydrogel_force_N": float(gel[-1]), "final_ratio": float(ratio[-1])}


def fig3d(out: Path, material: BilayerMaterial = TABLE1) -> dict:
    """3D: 51 µm PEGDA on three PPGDMA thicknesses; relative curvature and t85."""
    fig, (ax, ax_rel) = _figure()
    h1 = 0.051
    t = np.linspace(0.0, 300.0, 301)
    rows, t85 = [], {}
    for h2 in FIG3D_SUPPORT:
        kappa = curvature(t, h1, h2, material)
        final = final_curvature(h1, h2, material.E1, material.E2, material.equilibrium_stretch)
        t85[f"{h2 * 1e3:.0f}um"] = actuation_time(h1, h2, material)
        ax.plot(t, kappa, label=f"PPGDMA {h2 * 1e3:.0f} µm")
        ax_rel.plot(t, kappa / final)
        rows += [[h2, ti, ki, ki / final] for ti, ki in zip(t, kappa)]
    for value in t85.values():
        ax_rel.axvline(value, color="k", lw=0.5, ls=":")
    ax_rel.axhline(0.85, color="k", lw=0.5, ls=":")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("curvature κ (1/mm)")
    ax.set_title("Fig. 3D: PEGDA 51 µm")
    ax.legend()
    ax_rel.set_xlabel("time (s)")
    ax_rel.set_ylabel("κ / κ_final")
    values = list(t85.values())
    spread = (max(values) - min(values)) / min(values)
    ax_rel.set_title(f"t85 {min(values):.1f}–{max(values):.1f} s ({spread:.1%} apart)")
    files = _save(out, "3d", fig, ["h2_mm", "t_s", "curvature_per_mm", "relative"], rows)
    return {"files": files, "t85_s": t85, "relative_spread": spread}


def fig4(out: Path, material: BilayerMaterial = TABLE1) -> dict:
    """4: t85 against h1 (any support; drawn for h2 = 0.635 − h1 and for h2 = 10 h1) and
    the final curvature over (h1, h2)."""
    fig, (ax_t, ax_k) = _figure(9.0, 3.6)
    h1 = np.geomspace(0.01, 0.2, 40)
    for label, support in (("h2 = 0.635 mm − h1", lambda x: TOTAL - x),
                           ("h2 = 10 h1", lambda x: 10 * x)):
        ax_t.plot([actuation_time(x, support(x), material) for x in h1], h1 * 1e3, label=label)
    ax_t.set_xscale("log")
    ax_t.set_xlabel("actuation time t85 (s)")
    ax_t.set_ylabel("PEGDA thickness (µm)")
    ax_t.legend()
    ax_t.set_title("Fig. 4: design diagram")
    H1, H2 = np.meshgrid(np.linspace(0.01, 0.2, 96), np.linspace(0.1, 2.0, 96))
    K = final_curvature(H1, H2, material.E1, material.E2, material.equilibrium_stretch)
    _curvature_map(fig, ax_k, H2, H1 * 1e3, K)
    ax_k.plot([TOTAL - 0.038], [38], "ro", label="38 µm sample of Fig. 3A")
    ax_k.set_xlabel("PPGDMA thickness (mm)")
    ax_k.legend(loc="upper right", fontsize=7)
    rows = [[a, b, c] for a, b, c in zip(H1.ravel(), H2.ravel(), K.ravel())]
    files = _save(out, "4", fig, ["h1_mm", "h2_mm", "final_curvature_per_mm"], rows)
    return {"files": files}


def fig5(out: Path, material: BilayerMaterial = TABLE1) -> dict:
    """5: total 0.635 mm: t85 against h1 and the final curvature over (h1, E2)."""
    fig, (ax_t, ax_k) = _figure(9.0, 3.6)
    h1 = np.linspace(0.01, 0.2, 40)
    for E2 in (2.0, 10.0, 30.0):
        designed = material.replace(E2=E2)
        ax_t.plot([actuation_time(x, TOTAL - x, designed) for x in h1], h1 * 1e3,
                  label=f"E2 = {E2:g} MPa")
    ax_t.set_xlabel("actuation time t85 (s)")
    ax_t.set_ylabel("PEGDA thickness (µm)")
    ax_t.legend()
    ax_t.set_title("Fig. 5: total 0.635 mm")
    H1, E2 = np.meshgrid(np.linspace(0.01, 0.2, 96), np.geomspace(1.0, 30.0, 96))
    K = final_curvature(H1, TOTAL - H1, material.E1, E2, material.equilibrium_stretch)
    _curvature_map(fig, ax_k, E2, H1 * 1e3, K)
    ax_k.set_xscale("log")
    ax_k.set_xlabel("PPGDMA modulus E2 (MPa)")
    rows = [[a, b, c] for a, b, c in zip(H1.ravel(), E2.ravel(), K.ravel())]
    files = _save(out, "5", fig, ["h1_mm", "E2_MPa", "final_curvature_per_mm"], rows)
    return {"files": files}


FIGURES: dict[str, Callable[[Path], dict]] = {
    "3ab": fig3ab, "3c": fig3c, "3d": fig3d, "4": fig4, "5": fig5,
}


def write_figures(names: list[str], out: Path) -> dict:
    """Write the named figures (or all for ``["all"]``) and, for all, ``summary.json``."""
    chosen = list(FIGURES) if names == ["all"] else names
    results = {name: FIGURES[name](out) for name in chosen}
    if names == ["all"]:
        summary = {name: {k: v for k, v in r.items() if k != "files"}
                   for name, r in results.items()}
        atomic.write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    return results
