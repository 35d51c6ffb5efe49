"""Cost of the per-state eigenvalue estimate on the CI square mesh (25 215 dofs).

    env/run python3 benchmarks/eigen_cost.py

Solves the square-ci scene to mu = -0.0104 (stable, next to the first bifurcation), factorises
the tangent as the continuation does for the inertia, and times: one triangular solve with
that factorisation; SLEPc shift-and-invert for the 1 and 3 eigenvalues nearest zero (which
factorises again); the subspace iteration of TangentAnalysis.eigenvalues_nearest_zero for the
eigenvalue nearest zero, cold (random start) and warm (started from the previous block).
"""

from __future__ import annotations

import time

from hydrofold.mesh import mesh_plate
from hydrofold.problem import build_problem
from hydrofold.scene import load_scene
from hydrofold.solver.stability import TangentAnalysis


def seconds(call, repeats: int = 3) -> tuple[float, object]:
    start = time.perf_counter()
    for _ in range(repeats):
        value = call()
    return (time.perf_counter() - start) / repeats, value


def main() -> None:
    scene = load_scene("square-ci")
    problem = build_problem(mesh_plate(scene.geometry), scene.materials,
                            scene.settings.support, prefix="eigen_cost_")
    solid, minimiser = problem.solid, problem.minimiser
    analysis = TangentAnalysis(minimiser, solid.load_derivative_energy())
    for mu in (-0.0101, -0.0102, -0.0103, -0.0104):
        solid.mu = mu
        assert minimiser.solve().converged
    analysis.update()
    b = analysis.load_vector()
    y = b.duplicate()
    solve, _ = seconds(lambda: analysis.ksp.solve(b, y), repeats=10)
    print(f"triangular solve: {solve:.4f} s")
    for count in (1, 3):
        t, modes = seconds(lambda count=count: analysis.modes_nearest_zero(count))
        print(f"SLEPc, {count} nearest zero: {t:.3f} s, {modes.eigenvalues}")
    start = time.perf_counter()
    cold = analysis.eigenvalues_nearest_zero(1)
    print(f"subspace iteration, cold: {time.perf_counter() - start:.3f} s, {cold}")
    t, warm = seconds(lambda: analysis.eigenvalues_nearest_zero(1))
    print(f"subspace iteration, warm: {t:.3f} s, {warm}")


if __name__ == "__main__":
    main()
