"""The ``hydrofold`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import hydrofold
from hydrofold.io import atomic


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def parse_mu_range(text: str) -> np.ndarray:
    """``a:b`` (31 points) or ``a:b:n`` → array of chemical potentials from a to b."""
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise CliError(f"--mu: expected START:STOP or START:STOP:COUNT, got {text!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
        count = int(parts[2]) if len(parts) == 3 else 31
    except ValueError as err:
        raise CliError(f"--mu: {err} in {text!r}") from None
    if count < 2:
        raise CliError(f"--mu: COUNT must be >= 2, got {count}")
    if start == stop:
        raise CliError(f"--mu: START and STOP are equal ({start}); the range does not move")
    return np.linspace(start, stop, count)


def _swell(args: argparse.Namespace) -> int:
    from hydrofold.swelling import confined_swelling_stretch, free_swelling_stretch

    mu = parse_mu_range(args.mu)
    try:
        free = free_swelling_stretch(mu, args.Nv, args.chi)
        confined = confined_swelling_stretch(mu, args.Nv, args.chi)
    except ValueError as err:
        raise CliError(str(err)) from None

    out = Path(args.out)
    csv_path = out / "swelling.csv"
    plot_path = Path(args.plot) if args.plot else out / "swelling.png"

    header = "mu,free_stretch,free_J,confined_stretch"
    rows = [f"{m:.10g},{lf:.12g},{lf**3:.12g},{lc:.12g}" for m, lf, lc in zip(mu, free, confined)]
    print(f"Nv = {args.Nv}, chi = {args.chi}")
    print(f"{'mu':>12} {'free λ':>14} {'free J':>14} {'confined λ':>14}")
    for m, lf, lc in zip(mu, free, confined):
        print(f"{m:12.6g} {lf:14.9f} {lf**3:14.9f} {lc:14.9f}")

    atomic.write_text(csv_path, "\n".join([header, *rows]) + "\n")
    atomic.write_with(plot_path, lambda tmp: _plot_swelling(tmp, mu, free, confined, args))
    print(f"wrote {csv_path} and {plot_path}")
    return 0


def _plot_swelling(path: Path, mu, free, confined, args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.6), layout="constrained")
    ax.plot(mu, free, label="free swelling λ")
    ax.plot(mu, confined, "--", label="confined, thickness λ")
    ax.set_xlabel("chemical potential μ / kT")
    ax.set_ylabel("stretch λ (swollen / dry)")
    ax.set_title(f"Nv = {args.Nv:g}, χ = {args.chi:g}")
    ax.legend()
    fig.savefig(path, format="png", dpi=150)
    plt.close(fig)


def _run(args: argparse.Namespace) -> int:
    from hydrofold.config import ConfigError
    from hydrofold.scene import load_scene

    try:
        scene = load_scene(args.scene)
    except (ConfigError, ValueError) as err:
        raise CliError(str(err)) from None
    # The FEniCSx stack is imported only for a valid scene: bad files fail on any Python.
    from mpi4py import MPI

    from hydrofold.run import run_scene

    out = Path(args.out) if args.out else Path("results") / scene.name
    status = run_scene(scene, out, progress=not args.quiet)
    if MPI.COMM_WORLD.rank == 0:
        if status["state"] == "complete":
            print(f"hydrofold run: {scene.name} complete; results in {out}")
        else:
            print(f"hydrofold run: {scene.name} failed: {status.get('reason')}; "
                  f"converged states and status.json in {out}", file=sys.stderr)
    return 0 if status["state"] == "complete" else 1


def _bilayer_material(args: argparse.Namespace):
    from hydrofold.bilayer import TABLE1, BilayerInputError

    changes = {k: getattr(args, k) for k in ("D", "C0", "Omega", "E1", "E2")
               if getattr(args, k, None) is not None}
    try:
        return TABLE1.replace(**changes)
    except BilayerInputError as err:
        raise CliError(str(err)) from None


def _bilayer_curvature(args: argparse.Namespace) -> int:
    from hydrofold.bilayer import BilayerInputError, actuation_time, curvature, final_curvature

    material = _bilayer_material(args)
    try:
        times = np.array([float(v) for v in args.t.split(",")])
        kappa = np.atleast_1d(curvature(times, args.h1, args.h2, material))
        t85 = actuation_time(args.h1, args.h2, material, args.fraction)
        final = final_curvature(args.h1, args.h2, material.E1, material.E2,
                                material.equilibrium_stretch)
    except ValueError as err:  # BilayerInputError, or a bad number in --t
        raise CliError(str(err) if isinstance(err, BilayerInputError)
                       else f"--t: expected comma-separated times in s, got {args.t!r}") from None
    print(f"PEGDA h1 = {args.h1} mm, PPGDMA h2 = {args.h2} mm, E1 = {material.E1} MPa, "
          f"E2 = {material.E2} MPa, D = {material.D} mm²/s")
    print(f"final curvature {final:.6g} 1/mm; t{args.fraction * 100:g} = {t85:.6g} s")
    for t, k in zip(times, kappa):
        print(f"  t = {t:10.4g} s   κ = {k:.6g} 1/mm")
    return 0


def _bilayer_figure(args: argparse.Namespace) -> int:
    from hydrofold.bilayer.figures import FIGURES, write_figures

    names = args.names
    bad = [n for n in names if n not in FIGURES and n != "all"]
    if bad:
        raise CliError(f"unknown figure {bad}; figures are {sorted(FIGURES)} or all")
    results = write_figures(names, Path(args.out))
    for name, result in results.items():
        print(f"fig {name}: {result['files']['png']} and {result['files']['csv']}")
    return 0


def _bilayer_design(args: argparse.Namespace) -> int:
    from hydrofold.bilayer.design import DesignError, design_modulus, design_thicknesses

    material = _bilayer_material(args)
    try:
        if args.total_thickness is None:
            design = design_thicknesses(args.curvature, args.time, material, args.fraction)
        else:
            design = design_modulus(args.curvature, args.time, args.total_thickness, material,
                                    args.fraction)
    except DesignError as err:
        raise CliError(str(err)) from None
    print(f"PEGDA h1 = {design.h1:.6g} mm, PPGDMA h2 = {design.h2:.6g} mm, "
          f"E1 = {design.E1:g} MPa, E2 = {design.E2:.6g} MPa")
    print(f"final curvature {design.final_curvature:.6g} 1/mm, "
          f"t{args.fraction * 100:g} = {design.actuation_time:.6g} s")
    return 0


def _add_bilayer_parser(sub) -> None:
    bilayer = sub.add_parser("bilayer", help="PEGDA/PPGDMA bilayer model (second paper)")
    commands = bilayer.add_subparsers(dest="bilayer_command", required=True)

    def material_options(p) -> None:
        p.add_argument("--D", type=float, help="water diffusivity in PEGDA, mm²/s (2.7e-5)")
        p.add_argument("--C0", type=float, help="equilibrium water concentration, mol/L (4.2)")
        p.add_argument("--Omega", type=float, help="molar volume of water, L/mol (0.18)")
        p.add_argument("--E1", type=float, help="PEGDA modulus, MPa (27)")
        p.add_argument("--E2", type=float, help="PPGDMA modulus, MPa (10)")
        p.add_argument("--fraction", type=float, default=0.85,
                       help="actuation time = time to this fraction of the final curvature")

    kappa = commands.add_parser("curvature", help="curvature against time, t85 (Eqs. 9, 10)")
    kappa.add_argument("--h1", type=float, required=True, help="PEGDA thickness, mm")
    kappa.add_argument("--h2", type=float, required=True, help="PPGDMA thickness, mm")
    kappa.add_argument("--t", default="1,10,30,100,300", help="times in s, comma-separated")
    material_options(kappa)
    kappa.set_defaults(func=_bilayer_curvature)

    figure = commands.add_parser("figure", help="Figs. 3A/B, 3C, 3D, 4, 5 as PNG + CSV")
    figure.add_argument("names", nargs="+", help="3ab 3c 3d 4 5, or all")
    figure.add_argument("--out", default="results/bilayer", help="directory for the files")
    figure.set_defaults(func=_bilayer_figure)

    design = commands.add_parser("design", help="layer thicknesses (or E2) for a target")
    design.add_argument("--curvature", type=float, required=True, help="final curvature, 1/mm")
    design.add_argument("--time", type=float, required=True, help="actuation time, s")
    design.add_argument("--total-thickness", type=float, default=None,
                        help="fix h1 + h2 (mm) and design the PPGDMA modulus instead")
    material_options(design)
    design.set_defaults(func=_bilayer_design)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hydrofold", description=__doc__)
    parser.add_argument("--version", action="version", version=f"hydrofold {hydrofold.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    swell = sub.add_parser("swell", help="homogeneous swelling stretch λ(μ) of the gel")
    swell.add_argument(
        "--Nv", type=float, default=0.001, help="chains per dry volume × v (default 0.001)"
    )
    swell.add_argument("--chi", type=float, default=0.1, help="Flory parameter (default 0.1)")
    swell.add_argument("--mu", default="-0.03:0", help="START:STOP[:COUNT] in kT (default -0.03:0)")
    swell.add_argument("--out", default="results/swell", help="directory for swelling.csv")
    swell.add_argument("--plot", default=None, help="PNG path (default OUT/swelling.png)")
    swell.set_defaults(func=_swell)

    run = sub.add_parser("run", help="run a scene (a name in scenes/ or a path to a .toml)")
    run.add_argument("scene", help="scene name (e.g. square) or path/to/scene.toml")
    run.add_argument("--out", default=None, help="results directory (default results/<scene>)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)

    _add_bilayer_parser(sub)
    return parser


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """Let ``--mu -0.03:0`` through argparse, which takes ``-0.03:0`` for an option."""
    argv = list(argv)
    joined: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] == "--mu" and i + 1 < len(argv):
            joined.append(f"--mu={argv[i + 1]}")
            i += 2
        else:
            joined.append(argv[i])
            i += 1
    return joined


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    try:
        return args.func(args)
    except CliError as err:
        print(f"hydrofold {args.command}: error: {err}", file=sys.stderr)
        return 2
