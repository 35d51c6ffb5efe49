"""Code-generation cost of the plate model's forms (hydrofold.plate), per form and number of
through-thickness points: how long FFCx takes to turn each residual and tangent into C.

    env/run python3 benchmarks/plate_compile_cost.py [Z_POINTS ...]   (default: 1 2)

The rimmed square of geometries/square.toml on a coarse unstructured triangle mesh (the
mesh does not change the generated code). Prints, per number of Gauss points per layer,
the FFCx seconds and the size of the generated C (MB) of the cells' and the facets'
residual and tangent; no C compiler runs (that comes on top: see benchmarks/RESULTS.md).
"""

from __future__ import annotations

import dataclasses
import sys
import time

import ffcx.compiler
import ffcx.options
import ufl

from hydrofold.geometry import load_geometry
from hydrofold.materials import DEFAULT_MATERIALS
from hydrofold.plate import PlateSettings, PlateSolid, mesh_midsurface


def generated(form: ufl.Form) -> tuple[float, float]:
    """FFCx seconds and MB of C for ``form``."""
    start = time.perf_counter()
    code = ffcx.compiler.compile_ufl_objects([form], options=ffcx.options.get_options())
    seconds = time.perf_counter() - start
    return seconds, sum(len(part) for part in code) / 1e6


def main(z_points: list[int]) -> None:
    geometry = load_geometry("square")
    geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
        geometry.mesh, structured=False, size=2.0, rim_size=1.0))
    surface = mesh_midsurface(geometry)
    print("points/layer  form              FFCx s   C MB")
    for points in z_points:
        solid = PlateSolid(surface, DEFAULT_MATERIALS, PlateSettings(z_points=points))
        for name, energy in (("cells", solid.cell_energy), ("facets", solid.facet_energy)):
            residual = ufl.derivative(energy, solid.u)
            for kind, form in (("residual", residual),
                               ("tangent", ufl.derivative(residual, solid.u))):
                seconds, size = generated(form)
                print(f"{points:12d}  {name:6s} {kind:9s} {seconds:8.1f} {size:6.2f}",
                      flush=True)


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [1, 2])
