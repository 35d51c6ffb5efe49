"""dolfinx smoke test: a neo-Hookean block under large shear converges quadratically."""

import dolfinx
import numpy as np
import pytest
import ufl
from mpi4py import MPI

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
        "newtonls", "cp", "cholesky", "mumps")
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
