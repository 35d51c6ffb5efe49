"""Cost of one residual and one tangent assembly, and of one factorisation of that tangent,
on the CI square mesh (25 215 dofs).

    env/run python3 benchmarks/assembly_cost.py [-O3 -march=native ...]

Extra arguments are passed to the C compiler of the FFCx JIT (hydrofold's default,
``hydrofold.solver.snes.OPTIMISED_JIT``, otherwise).
Prints the JIT time, the mean of three assemblies of each form at mu = -0.0102, and the
mean of three MUMPS LDLᵀ factorisations of the tangent (hydrofold's MUMPS controls, after
one analysis) with the ordering MUMPS used (INFOG(7)), its flops and factor entries.
"""

from __future__ import annotations

import sys
import time

import dolfinx.fem.petsc
from petsc4py import PETSc

from hydrofold.mesh import mesh_plate
from hydrofold.model import SwellingSolid
from hydrofold.scene import load_scene
from hydrofold.solver.snes import DEFAULT_OPTIONS, EnergyMinimiser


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
    residual = mean_seconds(lambda: dolfinx.fem.petsc.assemble_vector(minimiser.residual_form))
    tangent = mean_seconds(lambda: dolfinx.fem.petsc.assemble_matrix(minimiser.tangent_form))
    print(f"residual assembly (s): {residual:.4f}")
    print(f"tangent assembly (s): {tangent:.4f}")
    A = dolfinx.fem.petsc.assemble_matrix(minimiser.tangent_form)
    A.assemble()
    seconds, factor = factorisation_seconds(A, lambda: reassemble(A, minimiser.tangent_form))
    print(f"MUMPS LDLT factorisation (s): {seconds:.4f} (ordering INFOG(7) = "
          f"{factor.getMumpsInfog(7)}, {factor.getMumpsRinfog(3):.3g} flops, "
          f"{factor.getMumpsInfog(29)} factor entries)")


def reassemble(A: PETSc.Mat, form) -> None:
    """Assemble ``form`` into ``A`` again (a new matrix state: the next set-up factorises)."""
    A.zeroEntries()
    dolfinx.fem.petsc.assemble_matrix(A, form)
    A.assemble()


def factorisation_seconds(A: PETSc.Mat, renew, repeats: int = 3) -> tuple[float, PETSc.Mat]:
    """Mean time of a numerical LDLᵀ factorisation of ``A`` by MUMPS with hydrofold's MUMPS
    controls, after one analysis (``renew()`` before each makes PETSc factorise again); and
    the factor (for its statistics)."""
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("cholesky")
    pc.setFactorSolverType("mumps")
    pc.setFactorSetUpSolverType()
    factor = pc.getFactorMatrix()
    for key, value in DEFAULT_OPTIONS.items():
        if key.startswith("mat_mumps_icntl_"):
            factor.setMumpsIcntl(int(key.rsplit("_", 1)[1]), int(value))
    ksp.setUp()  # analysis and a first factorisation
    seconds = 0.0
    for _ in range(repeats):
        renew()
        start = time.perf_counter()
        ksp.setOperators(A)  # as hydrofold does: set-up then factorises the new values
        ksp.setUp()
        seconds += time.perf_counter() - start
    return seconds / repeats, factor


if __name__ == "__main__":
    main()
