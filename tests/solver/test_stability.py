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


def _held_square_spectrum(arm: float, free: bool) -> tuple[np.ndarray, int]:
    """The three eigenvalues nearest zero and the negative count of the rimmed square's
    plate (2 mm triangles) at μ = −0.0101, before its first buckling, held by the 3-2-1
    support with the given arm (mm); ``free``: the mass of the part M-orthogonal to the
    rigid motions (the free plate's deformation modes)."""
    import dataclasses

    from hydrofold.plate import mesh_midsurface
    from hydrofold.problem import build_plate_problem
    from hydrofold.scene import load_scene

    scene = load_scene("square-ci")
    geometry = dataclasses.replace(scene.geometry, mesh=dataclasses.replace(
        scene.geometry.mesh, structured=False, size=2.0, rim_size=1.0))
    support = dataclasses.replace(scene.settings.support, arm=arm)
    problem = build_plate_problem(mesh_midsurface(geometry), scene.materials, support,
                                  prefix=f"stability_held_{int(10 * arm)}_")
    assert problem.free_motions == (0, 1, 2, 3, 4, 5)
    for mu in (-0.01005, -0.0101):
        problem.solid.mu = mu
        assert problem.minimiser.solve().converged
    analysis = TangentAnalysis(problem.minimiser, problem.solid.load_derivative_energy(),
                               rigid_motions=problem.rigid_motions if free else None)
    analysis.update()
    values = analysis.eigenvalues_nearest_zero(3, tol=1e-10, max_iterations=300)
    modes = analysis.modes_nearest_zero(3)
    np.testing.assert_allclose(values, modes.eigenvalues, rtol=1e-6)
    for v in modes.vectors:
        v.destroy()
    negative = analysis.inertia().negative
    analysis.destroy()
    problem.destroy()
    return values, negative


def test_the_free_plates_spectrum_does_not_depend_on_the_points_that_hold_it():
    """Three points hold a plate with near-rigid modes (a rigid motion undone next to the
    points) whose eigenvalues in the L² mass lie below the deformation modes' and move
    with the points; in the mass of the part M-orthogonal to the rigid motions the
    eigenvalues are the free plate's, the same for any arm, and the inertia is unchanged."""
    held = {arm: _held_square_spectrum(arm, free=False) for arm in (1.0, 3.0)}
    free = {arm: _held_square_spectrum(arm, free=True) for arm in (1.0, 3.0)}
    np.testing.assert_allclose(free[1.0][0], free[3.0][0], rtol=1e-4)
    assert held[1.0][0][0] < 0.5 * free[1.0][0][0]
    assert abs(held[1.0][0][0] - held[3.0][0][0]) > 0.1 * held[1.0][0][0]
    assert held[1.0][1] == held[3.0][1] == free[1.0][1] == 0
