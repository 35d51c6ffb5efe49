"""The hydrofold command: swell, run, list, check and bilayer (``hydrofold --help``).

Commands import what they need when they run: ``--help`` and ``list`` read TOML only and
need no FEniCSx stack.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import numbers
import os
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

import hydrofold
from hydrofold.config import ConfigError, load_toml
from hydrofold.io import atomic

#: The checkout (or install prefix) hydrofold is imported from; its scenes/ is searched last.
REPOSITORY = Path(hydrofold.__file__).resolve().parent.parent

DESCRIPTION = """\
Design and simulate self-folding soft bilayers with FEniCSx.

Hydrogel/film bilayers with programmed holes and rolled edges are scenes (TOML files): a
geometry, materials and a path in the solvent's chemical potential mu, followed with
stability checks, critical points and branch switching. PEGDA/PPGDMA photopolymer bilayers
have an analytic diffusion-bending model (the bilayer commands).
Units: mm, MPa, N, s; mu in units of kT."""

EPILOG = """\
examples:
  hydrofold list                        scenes and geometries found, with descriptions
  hydrofold check square                validate a scene, print its settings after defaults
  hydrofold run square                  run it; results in results/square/
  mpirun -n 2 hydrofold run square-ci   the same on two MPI ranks
  hydrofold swell --mu -0.03:0          homogeneous swelling stretch of the gel
  hydrofold bilayer curvature --h1 0.051 --h2 0.584

Each command's --help says what it writes and where. A scene NAME is looked up in ./scenes,
then $HYDROFOLD_SCENES, then the source tree's scenes/; a path to a .toml file also works.
Exit status: 0 done, 1 a run failed (its converged states are kept), 2 bad input (one line
on stderr naming the problem; nothing written).
Scene and geometry keys: docs/scenes.md; the model: docs/theory.md."""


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

    atomic.write_all([  # both or neither
        (csv_path, lambda tmp: tmp.write_text("\n".join([header, *rows]) + "\n")),
        (plot_path, lambda tmp: _plot_swelling(tmp, mu, free, confined, args))])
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
    from hydrofold.overrides import parse_setting
    from hydrofold.scene import load_scene

    try:
        overrides = [(key, values[0]) for key, values in map(parse_setting, args.set)]
        if args.branch:
            overrides.append(("loading.branch", args.branch))
        scene = load_scene(args.scene, overrides)
    except (ConfigError, ValueError) as err:
        raise CliError(str(err)) from None
    # The FEniCSx stack is imported only for a valid scene: bad files fail on any Python.
    from mpi4py import MPI

    from hydrofold.interrupt import STOP_SIGNALS, stop_at_next_state
    from hydrofold.io.lock import ResultsBusy
    from hydrofold.io.summary import run_summary
    from hydrofold.run import run_scene

    out = Path(args.out) if args.out else Path("results") / (
        scene.name + {"+": "-plus", "-": "-minus", None: ""}[args.branch])
    try:
        with stop_at_next_state(announce=MPI.COMM_WORLD.rank == 0):
            status = run_scene(scene, out, progress=not args.quiet, resume=args.resume)
    except (ConfigError, ResultsBusy) as err:  # found before the run starts: nothing written
        raise CliError(str(err)) from None
    except KeyboardInterrupt as err:
        if MPI.COMM_WORLD.rank == 0:
            print(f"hydrofold run: {scene.name} {err or 'interrupted (SIGINT)'}; its converged "
                  f"states and status.json are in {out}", file=sys.stderr)
        return 128 + next((s.value for s in STOP_SIGNALS if s.name in str(err)), signal.SIGINT)
    except OSError as err:  # the disk filled up or the folder became unwritable mid-run
        if MPI.COMM_WORLD.rank == 0:
            partial = Path(f"{out}.partial")
            # The run's end frees its checkpoint first: its outputs may fit then.
            where = (f"what it wrote is in {partial}, which the next run into {out} moves "
                     "aside" if partial.exists() else
                     f"its converged states and status.json (failed) are in {out}")
            print(f"hydrofold run: {scene.name} failed: cannot write its results "
                  f"({_why_unwritable(err, out)}); {where}", file=sys.stderr, flush=True)
        if MPI.COMM_WORLD.size > 1:  # rank 0 writes: the others wait for it in a collective
            MPI.COMM_WORLD.Abort(1)
        return 1
    except Exception:
        if MPI.COMM_WORLD.size == 1:
            raise
        # The other ranks wait for this one in a collective: stop them all, with the cause.
        partial = Path(f"{out}.partial")
        kept = f" (what it wrote is in {partial})" if partial.exists() else ""
        print(f"hydrofold run: {scene.name} failed on rank {MPI.COMM_WORLD.rank} of "
              f"{MPI.COMM_WORLD.size}; stopping every rank{kept}:\n"
              f"{traceback.format_exc()}", file=sys.stderr, flush=True)
        MPI.COMM_WORLD.Abort(1)
    if MPI.COMM_WORLD.rank == 0:
        if (out / "status.json").exists():
            print(f"hydrofold run: {run_summary(out)}")
        if status["state"] == "complete":
            stopped = f" (stopped: {status['stopped']})" if "stopped" in status else ""
            print(f"hydrofold run: {scene.name} complete{stopped}; results in {out}")
        else:
            print(f"hydrofold run: {scene.name} failed: {status.get('reason')}; "
                  f"converged states and status.json in {out}", file=sys.stderr)
    return 0 if status["state"] == "complete" else 1


def _why_unwritable(err: OSError, out: Path) -> str:
    """``err``, said to be a full disk where it is one (a short write, e.g. numpy's, has no
    errno: then the free space of ``out``'s file system tells)."""
    import errno
    import shutil

    folder = next((p for p in (out, *out.parents) if p.exists()), Path("."))
    try:
        full = err.errno == errno.ENOSPC or shutil.disk_usage(folder).free < 1 << 20
    except OSError:
        full = err.errno == errno.ENOSPC
    return f"the disk is full: {err}" if full and "No space left" not in str(err) else str(err)


def _sweep(args: argparse.Namespace) -> int:
    from hydrofold.config import ConfigError
    from hydrofold.overrides import parse_setting
    from hydrofold.sweep import parse_shard, run_sweep

    try:
        settings = [parse_setting(text, multiple=True) for text in args.set]
        if not settings:
            raise ConfigError("give at least one --set KEY=V1,V2,...")
        name, out, failed = run_sweep(args.scene, settings,
                                      Path(args.out) if args.out else None, jobs=args.jobs,
                                      shard=parse_shard(args.shard), at=args.at,
                                      progress=not args.quiet, zipped=args.zip,
                                      track=args.track)
    except (ConfigError, ValueError) as err:
        raise CliError(str(err)) from None
    print(f"hydrofold sweep: {name}: sweep.csv and sweep.png in {out}"
          + (f"; {failed} point(s) failed (see {out}/logs)" if failed else ""))
    return 1 if failed else 0


def scene_roots() -> list[Path]:
    """The folders a scene name is looked up in, in order (as hydrofold.scene.find_scene)."""
    roots = [Path.cwd() / "scenes", REPOSITORY / "scenes"]
    if os.environ.get("HYDROFOLD_SCENES"):
        roots.insert(1, Path(os.environ["HYDROFOLD_SCENES"]))
    return roots


def _existing_folders(folders: list[Path]) -> list[Path]:
    """The folders that exist, each once, in the given order."""
    seen: set[Path] = set()
    kept = []
    for folder in folders:
        if folder.is_dir() and folder.resolve() not in seen:
            seen.add(folder.resolve())
            kept.append(folder)
    return kept


def _count(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _tables(table: dict, key: str) -> list[dict]:
    """``table[key]`` as a list of tables (empty if absent or malformed)."""
    value = table.get(key, [])
    return [t for t in value if isinstance(t, dict)] if isinstance(value, list) else []


def _unique(items) -> list:
    return list(dict.fromkeys(items))


def _layer_materials(table: dict) -> list[str]:
    """A geometry table's layer materials, bottom first (repeats kept)."""
    return [str(layer.get("material", "?")) for layer in _tables(table, "layers")]


def _rim_materials(table: dict) -> list[str]:
    return _unique(str(rim.get("material", "rim")) for rim in _tables(table, "rims"))


def _region_materials(table: dict) -> list[str]:
    materials = [r.get("materials") for r in _tables(table, "regions")]
    return _unique(str(m) for table in materials if isinstance(table, dict)
                   for m in table.values())


def _geometry_materials(table: dict) -> list[str]:
    """Material names a geometry table uses: layers (bottom first), rims, regions."""
    return _unique([*_layer_materials(table), *_rim_materials(table),
                    *_region_materials(table)])


def _geometry_summary(path: Path) -> tuple[str, str]:
    """(description, what it is made of) of a geometry file, from its TOML only."""
    try:
        table = load_toml(path)
    except ConfigError as err:
        return "(cannot be read)", str(err)
    holes = len(_tables(table, "holes")) + sum(
        row.get("count", 0) for row in _tables(table, "hole_rows")
        if isinstance(row.get("count", 0), int))
    rims, regions = _tables(table, "rims"), _tables(table, "regions")
    details = f"layers {'/'.join(_layer_materials(table)) or 'none'} (bottom first)"
    if rims:
        details += f", rims {', '.join(_rim_materials(table))}"
    if _region_materials(table):
        details += f", regions {', '.join(_region_materials(table))}"
    details += (f"; {_count(holes, 'hole')}, {_count(len(rims), 'rim')}, "
                f"{_count(len(regions), 'region')}")
    return str(table.get("description", "")), details


def _scene_summary(path: Path) -> tuple[str, str]:
    """(description, loading, geometry and materials) of a scene file, from TOML only."""
    try:
        table = load_toml(path)
    except ConfigError as err:
        return "(cannot be read)", str(err)
    loading = table.get("loading", {})
    kind = loading.get("kind", "mu") if isinstance(loading, dict) else "?"
    geometry = str(table.get("geometry", "?"))
    materials = table.get("materials", {})
    names = list(materials) if isinstance(materials, dict) else []
    try:
        names = _unique([*_geometry_materials(load_toml(path.parent / geometry)), *names])
    except (ConfigError, OSError):
        geometry += " (missing)"
    details = (f"loading {kind}; geometry {Path(geometry).stem}; "
               f"materials {', '.join(names) or 'none'}")
    return str(table.get("description", "")), details


def _print_files(folders: list[Path], summarise: Callable[[Path], tuple[str, str]],
                 shadowing: bool) -> None:
    """Each folder and its TOML files, two lines a file: name and description, details."""
    files = [(folder, sorted(folder.glob("*.toml"))) for folder in folders]
    width = max((len(f.stem) for _, paths in files for f in paths), default=0) + 2
    seen: set[str] = set()
    for folder, paths in files:
        print(f"  {folder}{os.sep}")
        for path in paths:
            description, details = summarise(path)
            hidden = shadowing and path.stem in seen
            seen.add(path.stem)
            note = " (hidden: a folder above has this name)" if hidden else ""
            print(f"    {path.stem:<{width}}{description}{note}")
            print(f"    {'':<{width}}{details}")


def _list(args: argparse.Namespace) -> int:
    roots = scene_roots()
    scene_folders = _existing_folders(roots)
    geometry_folders = _existing_folders([root.parent / "geometries" for root in roots])
    looked_in = ", ".join(str(r) for r in roots)
    print("Scenes (hydrofold run NAME; a name is taken from the first folder that has it):")
    if scene_folders:
        _print_files(scene_folders, _scene_summary, shadowing=True)
    else:
        print(f"  none found (looked in {looked_in})")
    print()
    print("Geometries (a scene's geometry key is a path to one):")
    if geometry_folders:
        _print_files(geometry_folders, _geometry_summary, shadowing=False)
    else:
        print("  none found (looked in the geometries/ folders beside the scene folders)")
    return 0


def _check(args: argparse.Namespace) -> int:
    from hydrofold.scene import load_scene

    try:
        scene = load_scene(args.scene)
    except (ConfigError, ValueError) as err:
        raise CliError(str(err)) from None
    if args.json:
        print(json.dumps(_resolved(scene), indent=1, default=str))
    else:
        print("\n".join(_check_report(scene)))
    return 0


def _material_table(material) -> dict:
    """A resolved material as its scene table: ``kind`` and every parameter."""
    from hydrofold.scene import material_kind

    return {"kind": material_kind(material), **dataclasses.asdict(material)}


def _geometry_path(scene) -> Path:
    return (scene.path.parent / scene.settings.geometry).resolve()


def _resolved(scene) -> dict:
    """Everything ``check`` reports, as plain data: scene file, settings after defaults (the
    materials resolved), the geometry as read."""
    from hydrofold.scene import loading_kind

    settings = dataclasses.asdict(scene.settings)
    settings["loading"] = {"kind": loading_kind(scene.settings.loading), **settings["loading"]}
    settings["materials"] = {name: _material_table(m) for name, m in scene.materials.items()}
    return {"scene": {"name": scene.name, "path": str(scene.path), "sha256": scene.sha256},
            "settings": settings,
            "geometry": {"path": str(_geometry_path(scene)),
                         **dataclasses.asdict(scene.geometry)}}


def _plain(value) -> str:
    """A short human-readable number, point or flag."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, numbers.Real):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "(" + ", ".join(_plain(v) for v in value) + ")"
    return str(value)


def _in_rows(items: list[str], per_row: int) -> list[str]:
    """``items`` joined by commas, ``per_row`` to a line."""
    return [", ".join(items[i:i + per_row]) for i in range(0, len(items), per_row)]


def _mesh_value(value) -> str:
    """A mesh setting for the report: None is the default, an empty list none."""
    if value is None:
        return "default"
    return "none" if isinstance(value, list | tuple) and not value else _plain(value)


def _shape_text(shape) -> str:
    """``kind`` and the keys that are set, e.g. ``rectangle, width 10, height 10`` (a centre
    at the origin is left out)."""
    table = dataclasses.asdict(shape)
    parts = [table.pop("kind")]
    table.pop("name", None)
    points = table.pop("points", None)
    parts += [f"{k} {_plain(v)}" for k, v in table.items()
              if v not in (0, "", None, [], (), (0, 0))]
    if points:
        parts.append(f"{len(points)} points")
    return ", ".join(parts)


def _rim_text(rim) -> str:
    if not rim.is_beam:
        return f"{rim.label()}: {rim.material} band {rim.width:g} mm wide"
    section = rim.section
    size = (f"radius {section.radius:g} mm" if section.kind == "circle"
            else f"{section.width:g} x {section.height:g} mm")
    return f"{rim.label()}: {rim.material} beam, {section.kind} {size}, {rim.placement}"


def _profile_text(profile) -> list[str]:
    if profile is None:
        return []
    return [f"scaled by the {profile.kind} profile 1 - r²/{profile.radius:g}² about "
            f"{_plain(profile.center)} (thinning to 0 at r = {profile.radius:g} mm)"]


def _geometry_report(geometry, path: Path) -> list[str]:
    """The geometry after the scene's mesh overrides: a line a part (layers, rims and regions
    a line each)."""
    holes = geometry.all_holes()
    rows = {
        "outline": [_shape_text(geometry.outline)],
        "layers": [f"{layer.name}: {layer.material} {layer.thickness:g} mm, "
                   f"{_count(layer.cells, 'cell')}" for layer in geometry.layers]
                  + [f"(bottom first; {geometry.thickness:g} mm in all)"]
                  + _profile_text(geometry.thickness_profile),
        "holes": [f"{len(holes)}: {', '.join(h.name for h in holes)}" if holes else "none"],
        "rims": [_rim_text(r) for r in geometry.rims] or ["none"],
        "regions": [f"{r.name} ({_shape_text(r.shape)}): "
                    + ", ".join(f"layer {k} of {v}" for k, v in r.materials.items())
                    for r in geometry.regions] or ["none"],
        "mesh": _in_rows([f"{k} {_mesh_value(v)}"
                          for k, v in dataclasses.asdict(geometry.mesh).items()], 3),
        "points": [", ".join(f"{k} {_plain(v)}" for k, v in geometry.points.items()) or "none"],
        "folds": [f"{f.name}: line {' '.join(_plain(p) for p in f.line)}, sides "
                  f"{' '.join(_plain(p) for p in f.sides)}" for f in geometry.folds] or ["none"],
        "faces": [", ".join(geometry.face_names())],
    }
    lines = [f"geometry {geometry.name}: {path}"]
    if geometry.description:
        lines.append(f"  {geometry.description}")
    for key, texts in rows.items():
        lines += [f"  {key if i == 0 else '':<9}{text}" for i, text in enumerate(texts)]
    return lines


def _check_report(scene) -> list[str]:
    """The report of ``check``: comments, then the scene as TOML with every default spelled
    out (a valid scene file, saved beside the original: ``geometry`` stays relative)."""
    resolved = _resolved(scene)
    kind, why = scene.model
    lines = [f"hydrofold check: {scene.path} is a valid scene (sha256 {scene.sha256[:12]})",
             f"it runs on the {kind} model ({why})"]
    lines += ["", *_geometry_report(scene.geometry, _geometry_path(scene)), "",
              "The scene with every default written out and the materials resolved "
              "(keys: docs/scenes.md):"]
    return [f"# {line}".rstrip() for line in lines] + ["", *_toml_lines(resolved["settings"])]


def _toml_key(key: str) -> str:
    bare = key.replace("_", "").replace("-", "").isalnum() and key.isascii()
    return key if bare else json.dumps(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()
                               if v is not None) + "}"
    return json.dumps(str(value), ensure_ascii=False)


def _is_table(value) -> bool:
    return isinstance(value, dict) and bool(value)


def _is_table_list(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _toml_lines(table: dict, prefix: str = "") -> list[str]:
    """``table`` as TOML: its plain keys, then its sub-tables; unset (None) keys as comments."""
    lines = []
    for key, value in table.items():
        if value is None:
            lines.append(f"# {key}: not set (its default: docs/scenes.md)")
        elif not (_is_table(value) or _is_table_list(value)):
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for key, value in table.items():
        name = f"{prefix}.{_toml_key(key)}" if prefix else _toml_key(key)
        if _is_table(value):
            plain = any(not (_is_table(v) or _is_table_list(v)) for v in value.values())
            lines += ["", f"[{name}]"] if plain else []
            lines += _toml_lines(value, name)
        elif _is_table_list(value):
            for item in value:
                lines += ["", f"[[{name}]]", *_toml_lines(item, name)]
    return lines


def _bilayer_material(args: argparse.Namespace):
    from hydrofold.bilayer.analytic import TABLE1, BilayerInputError

    changes = {k: getattr(args, k) for k in ("D", "C0", "Omega", "E1", "E2")
               if getattr(args, k, None) is not None}
    try:
        return TABLE1.replace(**changes)
    except BilayerInputError as err:
        raise CliError(str(err)) from None


def _out_of_range(args: argparse.Namespace) -> str:
    """The message for numbers the bilayer model cannot evaluate (overflow, 0/0)."""
    given = ", ".join(f"--{k.replace('_', '-')} {v:g}" for k, v in sorted(vars(args).items())
                      if isinstance(v, float))
    return f"the model's numbers overflow or are undefined for {given}: out of range"


def _bilayer_curvature(args: argparse.Namespace) -> int:
    from hydrofold.bilayer.analytic import (
        BilayerInputError,
        actuation_time,
        curvature,
        final_curvature,
    )

    material = _bilayer_material(args)
    try:  # non-finite numbers are refused below; an exponent's overflow to -inf is exact
        times = np.array([float(v) for v in args.t.split(",")])
        with np.errstate(all="ignore"):
            kappa = np.atleast_1d(curvature(times, args.h1, args.h2, material))
            t85 = actuation_time(args.h1, args.h2, material, args.fraction)
            final = final_curvature(args.h1, args.h2, material.E1, material.E2,
                                    material.equilibrium_stretch)
    except ValueError as err:  # BilayerInputError, or a bad number in --t
        raise CliError(str(err) if isinstance(err, BilayerInputError)
                       else f"--t: expected comma-separated times in s, got {args.t!r}") from None
    except ArithmeticError:  # e.g. a thickness so large that its square overflows
        raise CliError(_out_of_range(args)) from None
    if not (np.all(np.isfinite(kappa)) and np.isfinite(t85) and np.isfinite(final)):
        raise CliError(_out_of_range(args))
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
    from hydrofold.bilayer.analytic import BilayerInputError
    from hydrofold.bilayer.design import design_modulus, design_thicknesses

    material = _bilayer_material(args)
    try:  # non-finite numbers are refused below
        with np.errstate(all="ignore"):
            if args.total_thickness is None:
                design = design_thicknesses(args.curvature, args.time, material, args.fraction)
            else:
                design = design_modulus(args.curvature, args.time, args.total_thickness,
                                        material, args.fraction)
    except BilayerInputError as err:  # a DesignError, or a parameter out of range
        raise CliError(str(err)) from None
    except ArithmeticError:
        raise CliError(_out_of_range(args)) from None
    if not all(np.isfinite([design.h1, design.h2, design.E2, design.final_curvature,
                            design.actuation_time])):
        raise CliError(_out_of_range(args))
    print(f"PEGDA h1 = {design.h1:.6g} mm, PPGDMA h2 = {design.h2:.6g} mm, "
          f"E1 = {design.E1:g} MPa, E2 = {design.E2:.6g} MPa")
    print(f"final curvature {design.final_curvature:.6g} 1/mm, "
          f"t{args.fraction * 100:g} = {design.actuation_time:.6g} s")
    return 0


def _add_parser(sub, name: str, summary: str, details: str) -> argparse.ArgumentParser:
    """A subcommand with a one-line summary (in ``hydrofold --help``) and a description that
    says what it writes and where (in ``hydrofold NAME --help``)."""
    description = f"{summary[0].upper()}{summary[1:]}.\n\n{details}"
    return sub.add_parser(name, help=summary, description=description,
                          formatter_class=argparse.RawDescriptionHelpFormatter)


SWELL_DETAILS = """\
Prints λ(μ) of free and laterally confined swelling (J = λ³) and writes
  OUT/swelling.csv   mu, free_stretch, free_J, confined_stretch (one row per mu)
  OUT/swelling.png   the plot (or the path given by --plot)
OUT is results/swell unless --out says otherwise; files are written atomically. Bad
parameters exit with status 2 and write nothing."""

RUN_DETAILS = """\
Meshes the scene's geometry, follows its loading path with stability checks, locates
critical points and switches branches, and writes into OUT (default results/<scene name>/):
  path.csv           one row per state: step, kind (step, bisection, switch, jump),
                     mu, dmu, Newton iterations, energy, tracked displacements, negative
                     eigenvalues, lowest eigenvalue, a jump's energy before
  critical.json      critical points: mu_c, bracket, type, multiplicity, branch switch
  displacement.bp, cells.bp   VTX series for ParaView (unless [output] fields = false)
  snapshot_mu*.png   deformed shapes at the [output] snapshots
  tracked.png        displacement of the tracked points against mu
  sequence.png       deformed shapes at the [output] sequence loads side by side
  folds.csv, folds.png  the geometry's designed folds: dihedral angle, hinge line per state
  folding.gif        the plate folding along the path (unless [output] animation = false)
  shape_mu*.stl, .ply   the deformed plate's closed surface (mm) at the [output] export loads
  run.json           scene file and hash, settings after defaults, versions, sizes, timings,
                     iterations and factorisations per phase (steps, failed steps,
                     critical points, switches, jumps)
  status.json        complete, or failed / interrupted with the reason and the last
                     converged mu
The run writes into OUT.partial/ and moves it onto OUT at the end, so OUT only ever holds a
finished run; a second run into OUT meanwhile is refused (OUT.lock). Ctrl-C, SIGTERM or
SIGUSR1 stops at the next converged state, keeping every output (twice: at once; under
mpirun, which kills its ranks on SIGINT and SIGTERM, kill -USR1 <mpirun's pid>); a killed run's
OUT.partial/ is moved to OUT.interrupted/ by the next run. --resume goes on from the
checkpoint such a run left (OUT/checkpoint/) along the path it would have followed.
Exit status 0 complete, 1 failed (converged states kept), 2 bad scene or busy OUT (nothing
written), 130 / 143 / 138 interrupted (SIGINT / SIGTERM / SIGUSR1). Runs under mpirun -n N
as well."""

SWEEP_DETAILS = """\
Runs the scene once for every combination of the --set values, each a `hydrofold run SCENE
--set KEY=V ...` in its own process (--jobs at a time), into OUT/points/<index>/, with its
log in OUT/logs/. Every variant is checked before anything runs (a key that does not exist,
a value of the wrong type: exit 2). A finished point is never run again: rerun the same
command to resume an interrupted sweep. --shard I/N runs every N-th point (a cluster job
array: N jobs, one folder). After each point OUT/sweep.csv (settings, state, first critical
load and type, jumps, the --track columns of path.csv (default: every tracked u_z) at the
--at loads, and with designed folds each fold's angle at the end and at the --at loads and
the fold selected) and OUT/sweep.png (first critical load against the first key) are
rewritten from all finished points. Example:
  hydrofold sweep square --set geometry.rims.0.width=0.25,0.5,1.0 --set loading.mu_end=-0.0106
Exit status 0 all points complete, 1 some failed, 2 bad input."""

LIST_DETAILS = """\
Writes nothing. Prints every scene found in ./scenes, $HYDROFOLD_SCENES and the source
tree's scenes/ (the folders hydrofold run searches, in that order), with its description,
loading (the [loading] kind, or mu for gel scenes), geometry and materials; then every
geometry in the geometries/ folders beside them, with its layers' materials and its numbers
of holes, rims and regions. Reads the TOML files only."""

CHECK_DETAILS = """\
Writes nothing. Reads the scene and its geometry with every check hydrofold run makes
before it writes anything, then prints the geometry (after the scene's [mesh] overrides)
and the scene with every default written out and its materials resolved, as TOML with
comments (or as JSON with --json). Exit status 0 valid, 2 not (one line on stderr naming
the file, the key and what is allowed)."""


def _add_bilayer_parser(sub) -> None:
    bilayer = _add_parser(
        sub, "bilayer", "PEGDA/PPGDMA bilayer model (second paper)",
        "The analytic diffusion-bending model of a PEGDA/PPGDMA strip: curvature against\n"
        "time, figures of the paper, inverse design. Material options default to Table 1.\n"
        "curvature and design print only; figure writes PNG + CSV files (default into\n"
        "results/bilayer/).")
    commands = bilayer.add_subparsers(dest="bilayer_command", required=True)

    def material_options(p) -> None:
        p.add_argument("--D", type=float, help="water diffusivity in PEGDA, mm²/s (2.7e-5)")
        p.add_argument("--C0", type=float, help="equilibrium water concentration, mol/L (4.2)")
        p.add_argument("--Omega", type=float, help="molar volume of water, L/mol (0.18)")
        p.add_argument("--E1", type=float, help="PEGDA modulus, MPa (27)")
        p.add_argument("--E2", type=float, help="PPGDMA modulus, MPa (10)")
        p.add_argument("--fraction", type=float, default=0.85,
                       help="actuation time = time to this fraction of the final curvature")

    kappa = _add_parser(commands, "curvature", "curvature against time, t85 (Eqs. 9, 10)",
                        "Writes nothing: prints the final curvature, the actuation time and\n"
                        "the curvature at each time of --t.")
    kappa.add_argument("--h1", type=float, required=True, help="PEGDA thickness, mm")
    kappa.add_argument("--h2", type=float, required=True, help="PPGDMA thickness, mm")
    kappa.add_argument("--t", default="1,10,30,100,300", help="times in s, comma-separated")
    material_options(kappa)
    kappa.set_defaults(func=_bilayer_curvature)

    figure = _add_parser(commands, "figure", "Figs. 3A/B, 3C, 3D, 4, 5 as PNG + CSV",
                         "Writes OUT/fig<NAME>.png and OUT/fig<NAME>.csv (the plotted numbers)\n"
                         "for each NAME; all also writes OUT/summary.json. OUT is\n"
                         "results/bilayer unless --out says otherwise.")
    figure.add_argument("names", nargs="+", help="3ab 3c 3d 4 5, or all")
    figure.add_argument("--out", default="results/bilayer", help="directory for the files")
    figure.set_defaults(func=_bilayer_figure)

    design = _add_parser(commands, "design", "layer thicknesses (or E2) for a target",
                         "Writes nothing: prints the PEGDA and PPGDMA thicknesses (or, with\n"
                         "--total-thickness, the PPGDMA modulus) that reach the final curvature\n"
                         "in the actuation time.")
    design.add_argument("--curvature", type=float, required=True, help="final curvature, 1/mm")
    design.add_argument("--time", type=float, required=True, help="actuation time, s")
    design.add_argument("--total-thickness", type=float, default=None,
                        help="fix h1 + h2 (mm) and design the PPGDMA modulus instead")
    material_options(design)
    design.set_defaults(func=_bilayer_design)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hydrofold", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"hydrofold {hydrofold.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    swell = _add_parser(sub, "swell", "homogeneous swelling stretch λ(μ) of the gel",
                        SWELL_DETAILS)
    swell.add_argument(
        "--Nv", type=float, default=0.001, help="chains per dry volume × v (default 0.001)"
    )
    swell.add_argument("--chi", type=float, default=0.1, help="Flory parameter (default 0.1)")
    swell.add_argument("--mu", default="-0.03:0", help="START:STOP[:COUNT] in kT (default -0.03:0)")
    swell.add_argument("--out", default="results/swell", help="directory for swelling.csv")
    swell.add_argument("--plot", default=None, help="PNG path (default OUT/swelling.png)")
    swell.set_defaults(func=_swell)

    run = _add_parser(sub, "run", "run a scene (a name in scenes/ or a path to a .toml)",
                      RUN_DETAILS)
    run.add_argument("scene", help="scene name (e.g. square) or path/to/scene.toml")
    run.add_argument("--out", default=None, help="results directory (default results/<scene>)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--resume", action="store_true",
                     help="go on from where an interrupted or killed run into the same OUT, "
                     "of the same scene and --set options, stopped")
    run.add_argument("--branch", choices=["+", "-"], default=None,
                     help="at each bifurcation follow the side that raises (+) or lowers (-) "
                          "the first tracked point (loading.branch); default results "
                          "folder results/<scene>-plus or -minus")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="change a setting of the scene (loading.mu_end=-0.02) or its "
                          "geometry (geometry.layers.film.thickness=0.05); repeatable")
    run.set_defaults(func=_run)

    sweep = _add_parser(sub, "sweep", "run a scene for every combination of settings",
                        SWEEP_DETAILS)
    sweep.add_argument("scene", help="scene name (e.g. square) or path/to/scene.toml")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,...",
                       help="a setting and its values (keys as for run --set); repeatable")
    sweep.add_argument("--out", default=None,
                       help="sweep directory (default results/<scene>-sweep)")
    sweep.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    sweep.add_argument("--shard", default=None, metavar="I/N",
                       help="run only the points with index = I-1 mod N (a job array)")
    sweep.add_argument("--zip", action="store_true",
                       help="take the i-th values of every --set together instead of every "
                            "combination (e.g. a thickness split with a fixed total)")
    sweep.add_argument("--at", type=float, action="append", default=[], metavar="LOAD",
                       help="also report tracked displacements at this load; repeatable")
    sweep.add_argument("--track", action="append", default=[], metavar="COLUMN",
                       help="path.csv column to report at the --at loads, e.g. "
                            "corner_uz_mm (default: every tracked u_z); repeatable")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(func=_sweep)

    listing = _add_parser(sub, "list", "the scenes and geometries found, with what they use",
                          LIST_DETAILS)
    listing.set_defaults(func=_list)

    check = _add_parser(sub, "check", "validate a scene and its geometry, print the settings",
                        CHECK_DETAILS)
    check.add_argument("scene", help="scene name (e.g. square) or path/to/scene.toml")
    check.add_argument("--json", action="store_true",
                       help="print JSON (scene, settings, the whole geometry) instead of TOML")
    check.set_defaults(func=_check)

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
        print(f"hydrofold {args.command}: error: {_one_line(str(err))}", file=sys.stderr)
        return 2
    except OSError as err:  # a path the system refuses (too long, not permitted, ...)
        where = f": {err.filename}" if err.filename else ""
        print(f"hydrofold {args.command}: error: {_one_line(f'{err.strerror or err}{where}')}",
              file=sys.stderr)
        return 2


def _one_line(message: str) -> str:
    """``message`` with line breaks and other control characters (from a user's value)
    escaped, so that it stays one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)
