"""Eigenvalues of the tangent: the subspace iteration on the shared factorisation against
SLEPc's shift-and-invert, and the inertia count against them."""

import numpy as np
import pytest
import ufl

from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.solver.stability import FactorisationError, TangentAnalysis
from tests.solver.test_snes_smoke import neo_hookean_block

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


@pytest.fixture(scope="module")
def analysis():
    """The sheared block's tangent at its equilibrium, factorised."""
    u, energy, bcs = neo_hookean_block(shear=0.3)
    minimiser = EnergyMinimiser(energy, u, bcs, prefix="stability_test_")
    assert minimiser.solve().converged
    x = ufl.SpatialCoordinate(u.function_space.mesh)
    analysis = TangentAnalysis(minimiser, x[0] * ufl.dx)  # load form unused here
    analysis.update()
    yield analysis
    analysis.destroy()
    minimiser.destroy()


def test_subspace_iteration_matches_slepc(analysis):
    reference = analysis.modes_nearest_zero(3)
    for v in reference.vectors:
        v.destroy()
    assert len(reference.eigenvalues) == 3
    values = analysis.eigenvalues_nearest_zero(3, tol=1e-10, max_iterations=200)
    assert values is not None
    np.testing.assert_allclose(values, reference.eigenvalues, rtol=1e-8)
    # Warm-started from that block, a second call settles at once to the same values.
    again = analysis.eigenvalues_nearest_zero(3, tol=1e-10, max_iterations=3)
    np.testing.assert_allclose(again, reference.eigenvalues, rtol=1e-8)


def test_estimate_of_sign_and_inertia_agree(analysis):
    assert analysis.inertia().negative == 0  # a clamped, sheared block is stable
    positive = analysis.nearest_zero_estimate(1.0, tol=1e-8, max_iterations=100)
    values = analysis.eigenvalues_nearest_zero(1, tol=1e-10, max_iterations=200)
    assert positive == pytest.approx(values[0], rel=1e-6)
    assert np.isnan(analysis.nearest_zero_estimate(-1.0, max_iterations=5))


def test_a_failed_factorisation_raises_instead_of_leaving_a_stale_inertia():
    """PETSc reports a MUMPS failure in the tangent's factorisation only in the PC's state;
    the analysis raises instead of counting the inertia of the previous factorisation.
    (A 1 MB MUMPS memory cap, ICNTL 23, makes it fail: INFOG(1) = -19.)"""
    u, energy, bcs = neo_hookean_block(shear=0.3, n=6)
    minimiser = EnergyMinimiser(energy, u, bcs, prefix="stability_fail_test_",
                                options={"mat_mumps_icntl_23": 1})
    x = ufl.SpatialCoordinate(u.function_space.mesh)
    analysis = TangentAnalysis(minimiser, x[0] * ufl.dx)
    with pytest.raises(FactorisationError, match="INFOG\\(1\\) = -"):
        analysis.update()
    analysis.destroy()
    minimiser.destroy()
