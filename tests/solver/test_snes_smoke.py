"""dolfinx smoke test: a neo-Hookean block under large shear converges quadratically."""

import dolfinx
import numpy as np
import pytest
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from hydrofold.solver.snes import EnergyMinimiser

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def neo_hookean_block(shear: float, n: int = 4):
    """Unit cube, clamped at x = 0, face x = 1 sheared by ``shear`` in z (P2 tetrahedra)."""
    comm = MPI.COMM_WORLD
    mesh = dolfinx.mesh.create_box(
        comm, [np.zeros(3), np.ones(3)], [n, n, n], dolfinx.mesh.CellType.tetrahedron
    )
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    E = dolfinx.fem.Constant(mesh, 1.0)
    nu = dolfinx.fem.Constant(mesh, 0.3)
    mu_s = E / (2 * (1 + nu))
    lmbda = E * nu / ((1 + nu) * (1 - 2 * nu))
    F = ufl.Identity(3) + ufl.grad(u)
    J = ufl.det(F)
    psi = mu_s / 2 * (ufl.tr(F.T * F) - 3 - 2 * ufl.ln(J)) + lmbda / 2 * ufl.ln(J) ** 2
    energy = psi * ufl.dx(metadata={"quadrature_degree": 4})

    fdim = mesh.topology.dim - 1
    left = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda x: np.isclose(x[0], 0.0))
    right = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda x: np.isclose(x[0], 1.0))
    u_left = dolfinx.fem.Function(V)
    u_right = dolfinx.fem.Function(V)
    u_right.interpolate(lambda x: np.vstack([0 * x[0], 0 * x[0], np.full_like(x[0], shear)]))
    bcs = [
        dolfinx.fem.dirichletbc(u_left, dolfinx.fem.locate_dofs_topological(V, fdim, left)),
        dolfinx.fem.dirichletbc(u_right, dolfinx.fem.locate_dofs_topological(V, fdim, right)),
    ]
    return u, energy, bcs


def test_neo_hookean_converges_quadratically():
    u, energy, bcs = neo_hookean_block(shear=0.3)
    solver = EnergyMinimiser(energy, u, bcs, prefix="smoke_", options={"snes_rtol": 1e-12})
    result = solver.solve()
    setup = solver.describe()
    assert (setup["snes"], setup["linesearch"], setup["pc"], setup["factor_solver"]) == (
        "newtonls", "secant", "cholesky", "mumps")
    assert result.converged, result.reason
    r = np.array(result.residual_norms)
    assert 3 <= result.iterations <= 10
    # Convergence order p_k = log(r_{k+1}/r_k) / log(r_k/r_{k-1}) in the last step above
    # round-off: Newton with an exact tangent gives p ≈ 2; a wrong tangent gives p ≈ 1.
    above_roundoff = np.flatnonzero(r > 1e-13 * r[0])
    k = above_roundoff[-1] - 1
    order = np.log(r[k + 1] / r[k]) / np.log(r[k] / r[k - 1])
    assert order > 1.8, f"residual norms {r}"
    # The sheared block really deformed (not a trivial solve), identically on every rank.
    uz_max = u.function_space.mesh.comm.allreduce(np.max(u.x.array[2::3]), op=MPI.MAX)
    assert uz_max == pytest.approx(0.3, abs=1e-12)
    solver.destroy()


class _Tolerances:
    """Stands in for the SNES in :meth:`EnergyMinimiser._converged` (rtol, atol, stol, max_it
    of the solver's defaults)."""

    def getTolerances(self):
        return 1e-10, 1e-12, 0.0, 25


def _stop(norms: list[float]) -> tuple[int, str]:
    """Feed residual norms to the convergence test; (iteration, reason) where it stops."""
    test = EnergyMinimiser.__new__(EnergyMinimiser)
    names = {v: k for k, v in vars(PETSc.SNES.ConvergedReason).items() if not k.startswith("_")}
    for it, fnorm in enumerate(norms):
        reason = test._converged(_Tolerances(), it, (1.0, 1.0, fnorm))
        if reason != PETSc.SNES.ConvergedReason.ITERATING:
            return it, ("DIVERGED_STAGNATION" if test._stagnated else names[reason])
    return len(norms), "ITERATING"


# Residual norms of Newton solves next to the square's branch end (scenes/square.toml,
# 2026-12-17, snes_monitor): two that crept to snes_max_it, and the slowest that converged.
CREEPING = [0.969, 0.10897, 0.108967, 0.108963, 0.108959, 0.108956, 0.108952, 0.108949,
            0.108945, 0.108942, 0.108939]
CREEPING_LATER = [1.486, 2.415e-3, 1.088e-2, 7.045e-3, 4.997e-4, 4.988e-4, 4.980e-4,
                  4.972e-4, 4.965e-4, 4.958e-4, 4.952e-4, 4.946e-4, 4.941e-4]
SLOW_BUT_CONVERGING = [0.3214, 2.257e-4, 1.873e-3, 1.509e-5, 1.268e-5, 9.844e-6, 6.547e-6,
                       3.743e-6, 6.843e-6, 1.541e-5, 2.956e-5, 5.309e-5, 4.232e-5, 2.846e-6,
                       3.779e-7, 4.536e-10, 2.0e-12]  # the last one added (rtol 1e-10 here)


def test_newton_stops_when_the_residual_stagnates_and_not_before():
    assert _stop(CREEPING) == (7, "DIVERGED_STAGNATION")
    assert _stop(CREEPING_LATER) == (10, "DIVERGED_STAGNATION")
    assert _stop(SLOW_BUT_CONVERGING) == (16, "CONVERGED_FNORM_RELATIVE")
    assert _stop([1.0, 0.5, float("nan")]) == (2, "DIVERGED_FNORM_NAN")
    assert _stop([1.0] + [0.99 ** k for k in range(1, 30)])[1] == "DIVERGED_STAGNATION"
    assert _stop([1.0, 0.5] + [0.5 * 0.7 ** k for k in range(1, 40)])[1] == "DIVERGED_MAX_IT"


def barrier_problem(start: float):
    """Π(u) = ∫ (u − ln(1 + u)) dx on (0, 1), u a DG0 field starting at ``start``: the
    minimum is u = 0 and Π's domain u > −1. From u = 20 Newton's full step lands at about
    −400, far outside it (the gel's J → 1 in one dimension)."""
    mesh = dolfinx.mesh.create_unit_interval(MPI.COMM_WORLD, 4)
    u = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, ("DG", 0)))
    u.x.array[:] = start
    one = dolfinx.fem.Constant(mesh, 1.0)
    energy = (u - ufl.ln(one + u)) * ufl.dx(metadata={"quadrature_degree": 1})
    return u, energy


def test_newton_steps_stay_in_the_energys_domain():
    """The line search's pre-check halves a step that leaves Π's domain: every residual
    Newton asks for is at a point of the domain, and it converges to the minimum (without
    the pre-check its first trial point is outside and the solve fails with NaN)."""
    u, energy = barrier_problem(20.0)
    solver = EnergyMinimiser(energy, u, prefix="barrier_")
    visited = []
    residual = solver.residual

    def recording(x, b):
        visited.append(x.min()[1])
        residual(x, b)

    solver.residual = recording
    result = solver.solve()
    assert result.converged, result.reason
    assert min(visited) > -1.0, visited
    assert np.allclose(u.x.array, 0.0, atol=1e-8)


def test_a_start_outside_the_domain_is_a_named_failure():
    u, energy = barrier_problem(-3.0)
    solver = EnergyMinimiser(energy, u, prefix="barrier_outside_")
    result = solver.solve()
    assert not result.converged
    assert result.reason.startswith("DIVERGED_OUTSIDE_DOMAIN"), result.reason
    chord = solver.solve_chord()
    assert not chord.converged and chord.reason == "chord DIVERGED_OUTSIDE_DOMAIN"
