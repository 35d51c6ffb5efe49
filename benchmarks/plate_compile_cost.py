"""Compile and assembly cost of the plate model's tangent (hydrofold.plate): each part (a
kind of stack's cells, the facets) as the model hands it to the minimiser (the cells' by
the chain rule through their strain coordinates, hydrofold.plate.strain_energy; the
facets' by UFL) against UFL's second derivative of the same part's energy.

    env/run python3 benchmarks/plate_compile_cost.py [SCENE]   (default: square-plate)

Each form is compiled into a fresh JIT cache (a temporary folder) with hydrofold's
optimisation flags, so the times are those of a first build: FFCx and the C compiler.
Assembly: the mean of 5 assemblies of the tangent at a curved, stretched state. Prints one
row per part and kind of tangent.
"""

from __future__ import annotations

import sys
import tempfile
import time

import dolfinx
import numpy as np
import ufl
from dolfinx.fem.petsc import assemble_matrix

from hydrofold.plate import PlateSolid, mesh_midsurface
from hydrofold.scene import load_scene
from hydrofold.solver.snes import OPTIMISED_JIT


def compiled(form: ufl.Form, cache: str) -> tuple[dolfinx.fem.Form, float]:
    """``form`` compiled into the JIT cache ``cache``, and the seconds it took."""
    start = time.perf_counter()
    result = dolfinx.fem.form(form, jit_options={**OPTIMISED_JIT, "cache_dir": cache})
    return result, time.perf_counter() - start


def assembly_seconds(form: dolfinx.fem.Form, repeat: int = 5) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        matrix = assemble_matrix(form)
        matrix.assemble()
        matrix.destroy()
    return (time.perf_counter() - start) / repeat


def main(name: str) -> None:
    scene = load_scene(name)
    solid = PlateSolid(mesh_midsurface(scene.geometry), scene.materials,
                       scene.settings.model.plate)
    solid.mu = -0.011
    solid.u.sub(0).interpolate(lambda x: np.stack([
        0.01 * x[1], -0.002 * x[0] * x[1], 0.05 * x[0] * x[1] - 0.02 * x[0] ** 2]))
    solid.u.x.scatter_forward()
    names = [f"cells {group}" for group in solid.groups] + ["facets"]
    print(f"{name}: {solid.W.dofmap.index_map.size_global * solid.W.dofmap.index_map_bs} "
          "dofs")
    print("part            tangent      compile (s)  assembly (s)")
    for label, part in zip(names, solid.parts):
        residual = ufl.derivative(part.energy, solid.u)
        for kind, form in (("the model's", part.tangent),
                           ("UFL", ufl.derivative(residual, solid.u))):
            with tempfile.TemporaryDirectory() as cache:
                tangent, seconds = compiled(form, cache)
                print(f"{label:15s} {kind:12s} {seconds:11.1f} {assembly_seconds(tangent):13.4f}",
                      flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "square-plate")
