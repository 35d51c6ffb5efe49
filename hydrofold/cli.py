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
    from mpi4py import MPI

    from hydrofold.config import ConfigError
    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    try:
        scene = load_scene(args.scene)
    except (ConfigError, ValueError) as err:
        raise CliError(str(err)) from None
    out = Path(args.out) if args.out else Path("results") / scene.name
    status = run_scene(scene, out, progress=not args.quiet)
    if MPI.COMM_WORLD.rank == 0:
        if status["state"] == "complete":
            print(f"hydrofold run: {scene.name} complete; results in {out}")
        else:
            print(f"hydrofold run: {scene.name} failed: {status.get('reason')}; "
                  f"converged states and status.json in {out}", file=sys.stderr)
    return 0 if status["state"] == "complete" else 1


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
