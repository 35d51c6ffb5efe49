"""Cost of one residual and one tangent assembly, and of one factorisation of that tangent,
on the CI square mesh (25 215 dofs).

    env/run python3 benchmarks/assembly_cost.py [-O3 -march=native ...]

Extra arguments are passed to the C compiler of the FFCx JIT (hydrofold's default,
``hydrofold.solver.snes.OPTIMISED_JIT``, otherwise).
Prints the JIT time, the mean of three assemblies of each form at mu = -0.0102, and the
mean of three MUMPS LDLᵀ factorisations of the tangent (as a run's stability check makes
them, after the first) with the ordering MUMPS used (INFOG(7)), its flops and factor entries.
"""

from __future__ import annotations

import sys
import time

import dolfinx.fem.petsc
from petsc4py import PETSc

from hydrofold.mesh import mesh_plate
from hydrofold.model import SwellingSolid
from hydrofold.scene import load_scene
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.solver.stability import TangentAnalysis


def mean_seconds(assemble, repeats: int = 3) -> float:
    assemble()  # warm-up
    start = time.perf_counter()
    for _ in range(repeats):
        assemble().destroy()
    return (time.perf_counter() - start) / repeats


def main() -> None:
    flags = sys.argv[1:]
    scene = load_scene("square-ci")
    plate = mesh_plate(scene.geometry)
    solid = SwellingSolid(plate.mesh, plate.cell_tags, plate.materials,
                          {k: scene.materials[k] for k in plate.materials})
    start = time.perf_counter()
    jit = {"cffi_extra_compile_args": flags} if flags else None
    minimiser = EnergyMinimiser(solid.energy, solid.u, [], prefix="assembly_cost_",
                                jit_options=jit)
    print(f"compiler flags: {flags or 'hydrofold defaults'}")
    print(f"jit (s, 0 if cached): {time.perf_counter() - start:.2f}")
    solid.mu = -0.0102
    residual = mean_seconds(lambda: dolfinx.fem.petsc.assemble_vector(minimiser.parts[0][1]))
    tangent = mean_seconds(lambda: dolfinx.fem.petsc.assemble_matrix(minimiser.parts[0][2]))
    print(f"residual assembly (s): {residual:.4f}")
    print(f"tangent assembly (s): {tangent:.4f}")
    seconds, factor = factorisation_seconds(minimiser, solid)
    print(f"MUMPS LDLT factorisation (s): {seconds:.4f} (ordering INFOG(7) = "
          f"{factor.getMumpsInfog(7)}, {factor.getMumpsRinfog(3):.3g} flops, "
          f"{factor.getMumpsInfog(29)} factor entries)")


def factorisation_seconds(minimiser: EnergyMinimiser, solid: SwellingSolid,
                          repeats: int = 3) -> tuple[float, PETSc.Mat]:
    """Mean time of a numerical factorisation of the tangent the way a run makes it (the
    stability check's :meth:`TangentAnalysis.refactorise`, MUMPS LDLᵀ with hydrofold's
    controls), after the first, which also analyses; and the factor (for its statistics)."""
    analysis = TangentAnalysis(minimiser, solid.load_derivative_energy())
    analysis.update()
    seconds = 0.0
    for _ in range(repeats):
        minimiser.assemble_tangent(analysis.A)  # new values: the next set-up factorises
        start = time.perf_counter()
        analysis.refactorise()
        seconds += time.perf_counter() - start
    return seconds / repeats, analysis.ksp.getPC().getFactorMatrix()


if __name__ == "__main__":
    main()
