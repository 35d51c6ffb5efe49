"""3D eigenstrain FEM of PEGDA/PPGDMA strips against the analytic bilayer model (Eqs. 9, 10).

    env/run python3 benchmarks/bilayer_strip_fem.py [--widths 0.5 1 2 5] [--times 5 20 60]
        [--length 20] [--size 0.25] [--skip-validation] [--skip-widths] [--out FILE]

Validation: the narrow strip (length × 0.635 mm, 51 µm PEGDA on 584 µm PPGDMA, Table 1,
nu = 0.49), whole strip on the three-point middle support, at equilibrium against Eq. (10)
and at ``--times`` of the transient (λs(z, t) of Eq. 3 on the quadrature points) against
Eq. (9); the same at Table 1 with Ω/400 (small strain, where Eqs. 9-10 hold); and the 1D
finite-strain arc references that explain the gap at the paper's swelling.
Width study: strips of ``--widths`` mm at the paper's swelling and at Ω/400 (quarter model
with mirror conditions; in-plane size min(size, width/4)): curvature along the mid-width line
and along the edge against Eq. (10), and the plane-strain references.
Results go to benchmarks/results/bilayer_strip_fem.json, rewritten atomically after each
section; a run with --skip-... keeps the other sections of an existing file, and
``provenance`` records the command, machine and date of each section.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
import time
from pathlib import Path

from mpi4py import MPI

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerMaterial,
    curvature,
    final_curvature,
    swelling_stretch_profile,
)
from hydrofold.bilayer.arc import finite_strain_arc
from hydrofold.bilayer.layers import PAPER_NU, LayerMaterials
from hydrofold.bilayer.strip_fem import BilayerStripFEM, StripGeometry
from hydrofold.io import atomic

H1, H2 = 0.051, 0.584  # mm
SMALL = TABLE1.replace(Omega=TABLE1.Omega / 400)  # λs − 1 = 6.3e-4: small strain
COMMAND = "env/run python3 benchmarks/bilayer_strip_fem.py"


def say(*args) -> None:
    if MPI.COMM_WORLD.rank == 0:
        print(*args, flush=True)


def ratios(measures: dict[str, float], reference: float) -> dict[str, float]:
    return {key: round(value / reference, 5) for key, value in measures.items()}


def arc_references(material: BilayerMaterial, stretch) -> dict[str, float]:
    """1D finite-strain arc curvatures (1/mm): the FEM's material with the three width
    conditions, and the variants that take the finite-strain effects apart."""
    materials = LayerMaterials.of(material)
    variants = {
        "free": {}, "plate": {"width": "plate"}, "plane_strain": {"width": "plane_strain"},
        "free_per_dry_volume": {"volume_factor": False},
        "free_hencky": {"law": "hencky"},
        "free_hencky_per_dry_volume": {"law": "hencky", "volume_factor": False},
    }
    out = {}
    for name, options in variants.items():
        solution = finite_strain_arc(H1, H2, materials, stretch, **options)
        out[name] = solution.curvature
        if name == "free":
            out["free_per_deformed_length"] = solution.deformed_curvature
    return out


def solve_equilibrium(strip: StripGeometry, material: BilayerMaterial, prefix: str) -> dict:
    start = time.perf_counter()
    model = BilayerStripFEM(strip, LayerMaterials.of(material), prefix=prefix)
    ramp = model.solve_to(material.equilibrium_stretch, steps=4)
    result = {"measures": model.measure(), "converged": ramp.converged,
              "load_steps": len(ramp.records) - 1, "newton_iterations": ramp.iterations,
              "dofs": model.V.dofmap.index_map.size_global * 3,
              "wall_seconds": round(time.perf_counter() - start, 1)}
    model.destroy()
    return result


def validation(strip: StripGeometry, material: BilayerMaterial, times: list[float],
               label: str) -> dict:
    """Equilibrium and transient of the narrow strip against Eqs. (10) and (9)."""
    eq10 = final_curvature(H1, H2, material.E1, material.E2, material.equilibrium_stretch)
    equilibrium = solve_equilibrium(strip, material, f"bench_{label}_eq_")
    arcs = arc_references(material, material.equilibrium_stretch)
    equilibrium.update(eq10=eq10, fem_over_eq10=ratios(equilibrium["measures"], eq10),
                       arc=arcs, arc_over_eq10=ratios(arcs, eq10))
    say(f"[{label}] equilibrium: Eq. 10 = {eq10:.6g} 1/mm, FEM/Eq.10 = "
        f"{equilibrium['fem_over_eq10']}, arc/Eq.10 = {equilibrium['arc_over_eq10']} "
        f"({equilibrium['wall_seconds']} s)")

    model = BilayerStripFEM(strip, LayerMaterials.of(material), field=True,
                            prefix=f"bench_{label}_t_")
    transient = []
    for t in times:
        start = time.perf_counter()
        profile = lambda x, t=t: swelling_stretch_profile(x, t, H1, material)  # noqa: E731
        ramp = model.solve_to(model.profile_values(profile), steps=2)
        eq9 = float(curvature(t, H1, H2, material))
        measures = model.measure()
        arcs = {width: finite_strain_arc(H1, H2, LayerMaterials.of(material), profile,
                                         width=width).curvature for width in ("free", "plate")}
        row = {"t_s": t, "eq9": eq9, "measures": measures, "fem_over_eq9": ratios(measures, eq9),
               "arc": arcs, "arc_over_eq9": ratios(arcs, eq9), "converged": ramp.converged,
               "newton_iterations": ramp.iterations,
               "wall_seconds": round(time.perf_counter() - start, 1)}
        transient.append(row)
        say(f"[{label}] t = {t:g} s: Eq. 9 = {eq9:.6g} 1/mm, FEM/Eq.9 = {row['fem_over_eq9']}, "
            f"arc/Eq.9 = {row['arc_over_eq9']} ({row['wall_seconds']} s)")
    model.destroy()
    return {"equilibrium": equilibrium, "transient": transient}


def width_study(widths: list[float], length: float, size: float,
                material: BilayerMaterial, label: str) -> list[dict]:
    eq10 = final_curvature(H1, H2, material.E1, material.E2, material.equilibrium_stretch)
    plane_strain_arc = finite_strain_arc(H1, H2, LayerMaterials.of(material),
                                         material.equilibrium_stretch,
                                         width="plane_strain").curvature
    rows = []
    for width in widths:
        strip = StripGeometry(length=length, width=width, size=min(size, width / 4),
                              quarter=True)
        result = solve_equilibrium(strip, material, f"bench_{label}_w{width:g}_")
        m = result["measures"]
        row = {"width_mm": width, "size_mm": strip.size, **result, "eq10": eq10,
               "mid_width_over_eq10": round(m["mid_width_interior"] / eq10, 5),
               "edge_over_eq10": round(m["edge_interior"] / eq10, 5),
               "mid_width_end_over_eq10": round(m["mid_width_end"] / eq10, 5),
               "edge_end_over_eq10": round(m["edge_end"] / eq10, 5),
               "transverse_over_eq10": round(m["transverse"] / eq10, 5),
               "bending_parameter": round(width**2 * m["mid_width_interior"] / (H1 + H2), 4),
               "plane_strain_linear_over_eq10": 1 + PAPER_NU,
               "plane_strain_arc_over_eq10": round(plane_strain_arc / eq10, 5)}
        rows.append(row)
        say(f"[{label}] width {width:g} mm: mid-width {row['mid_width_over_eq10']}, edge "
            f"{row['edge_over_eq10']}, across the width {row['transverse_over_eq10']} x Eq. 10 "
            f"(W² κ / h = {row['bending_parameter']}; {result['dofs']} dofs, "
            f"{result['wall_seconds']} s)")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--widths", type=float, nargs="+", default=[0.5, 1.0, 2.0, 5.0])
    parser.add_argument("--times", type=float, nargs="+", default=[5.0, 20.0, 60.0])
    parser.add_argument("--length", type=float, default=20.0)
    parser.add_argument("--size", type=float, default=0.25)
    parser.add_argument("--skip-validation", action="store_true")
    parser.add_argument("--skip-widths", action="store_true")
    parser.add_argument("--out", default="benchmarks/results/bilayer_strip_fem.json")
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    out = Path(args.out)
    results = json.loads(out.read_text()) if out.exists() else {}
    narrow = StripGeometry(length=args.length, size=args.size)
    command = f"{COMMAND} {' '.join(sys.argv[1:])}".strip()
    machine = f"{platform.node()} ({platform.machine()}), {comm.size} rank(s)"
    results["strip"] = {**dataclasses.asdict(narrow), "nu": PAPER_NU,
                        "material": dataclasses.asdict(TABLE1),
                        "small_strain_material": dataclasses.asdict(SMALL)}
    sections = []
    if not args.skip_validation:
        sections += [("validation", "paper", lambda: validation(narrow, TABLE1, args.times,
                                                                "paper")),
                     ("validation", "small_strain_omega_over_400",
                      lambda: validation(narrow, SMALL, args.times, "small"))]
    if not args.skip_widths:
        sections += [("widths", "paper", lambda: width_study(args.widths, args.length,
                                                             args.size, TABLE1, "paper")),
                     ("widths", "small_strain_omega_over_400",
                      lambda: width_study(args.widths, args.length, args.size, SMALL,
                                          "small"))]
    for group, name, run in sections:  # the file is rewritten after each section
        results.setdefault(group, {})[name] = run()
        results.setdefault("provenance", {})[f"{group}.{name}"] = {
            "command": command, "machine": machine, "date": time.strftime("%Y-%m-%d")}
        write(out, results)


def write(out: Path, results: dict) -> None:
    """Write ``results`` as JSON on rank 0: a temporary file, then os.replace."""
    if MPI.COMM_WORLD.rank == 0:
        atomic.write_text(out, json.dumps(results, indent=2) + "\n")
        print(f"wrote {out}", flush=True)


if __name__ == "__main__":
    main()
