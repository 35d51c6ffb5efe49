"""Homogeneous swelling of the Hong–Liu–Suo gel (hydrofold.swelling)."""

import itertools

import numpy as np
import pytest
from scipy.optimize import brentq

from hydrofold.swelling import (
    confined_swelling_mu,
    confined_swelling_stretch,
    free_swelling_mu,
    free_swelling_stretch,
)

NV_GRID = [1e-4, 1e-3, 1e-2, 1e-1]
CHI_GRID = [0.0, 0.1, 0.5, 0.8, 1.2]
MU_GRID = np.concatenate([-np.logspace(-8, 0, 40), [0.0]])


def free_mu_reference(lam, Nv, chi):
    """The issue's equation, written independently of the package (in λ, not λ − 1)."""
    return Nv * (1 / lam - 1 / lam**3) + np.log(1 - 1 / lam**3) + 1 / lam**3 + chi / lam**6


def confined_mu_reference(lam, Nv, chi):
    return np.log(1 - 1 / lam) + 1 / lam + chi / lam**2 + Nv * (lam - 1 / lam)


def test_paper_values():
    # First paper: Nv = 0.001, chi = 0.1, mu = -0.01 gives the initial swelling ratio 1.87888.
    assert free_swelling_stretch(-0.01, 0.001, 0.1) == pytest.approx(1.878879, abs=5e-7)
    assert free_swelling_stretch(0.0, 0.001, 0.1) == pytest.approx(3.389954, abs=5e-7)


@pytest.mark.parametrize("Nv, chi", itertools.product(NV_GRID, CHI_GRID))
def test_free_round_trip(Nv, chi):
    lam = free_swelling_stretch(MU_GRID, Nv, chi)
    assert np.all(lam > 1.0)
    np.testing.assert_allclose(free_swelling_mu(lam, Nv, chi), MU_GRID, rtol=0, atol=1e-12)


@pytest.mark.parametrize("Nv, chi", itertools.product(NV_GRID, CHI_GRID))
def test_confined_round_trip(Nv, chi):
    lam = confined_swelling_stretch(MU_GRID, Nv, chi)
    assert np.all(lam > 1.0)
    np.testing.assert_allclose(confined_swelling_mu(lam, Nv, chi), MU_GRID, rtol=0, atol=1e-12)


@pytest.mark.parametrize("Nv, chi", itertools.product(NV_GRID, CHI_GRID))
def test_free_against_independent_root(Nv, chi):
    """1e-10 relative against brentq on the plain formula (one sign change for mu <= 0)."""
    mu = MU_GRID[::4]
    lam = free_swelling_stretch(mu, Nv, chi)
    for m, got in zip(mu, lam):
        ref = brentq(lambda x, m=m: free_mu_reference(x, Nv, chi) - m, 1 + 1e-12, 1e3,
                     xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
        assert got == pytest.approx(ref, rel=1e-10)


@pytest.mark.parametrize("Nv", NV_GRID)
@pytest.mark.parametrize("chi", [0.0, 0.1, 0.5])
def test_confined_against_independent_root(Nv, chi):
    mu = MU_GRID[::4]
    lam = confined_swelling_stretch(mu, Nv, chi)
    for m, got in zip(mu, lam):
        ref = brentq(lambda x, m=m: confined_mu_reference(x, Nv, chi) - m, 1 + 1e-14, 1e4,
                     xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
        assert got == pytest.approx(ref, rel=1e-10)


def test_confined_poor_solvent_picks_lowest_energy_stable_root():
    """chi = 1.2, Nv = 1e-4: mu(λ) rises to 0.116 (λ ≈ 1.7), falls to 0.0036 (λ ≈ 24) and rises
    again, so mu between those values has two stable roots."""
    Nv, chi, mu = 1e-4, 1.2, 0.05
    lam_grid = np.linspace(1.0001, 2000.0, 2_000_000)
    residual = confined_mu_reference(lam_grid, Nv, chi) - mu
    crossings = lam_grid[:-1][np.sign(residual[1:]) != np.sign(residual[:-1])]
    assert len(crossings) == 3  # the case is really non-unique
    got = confined_swelling_stretch(mu, Nv, chi)
    stable = [crossings[0], crossings[2]]  # the middle root lies on a falling branch

    def grand_energy(lam):
        return (0.5 * Nv * (lam**2 - 1 - 2 * np.log(lam))
                - ((lam - 1) * np.log(lam / (lam - 1)) + chi / lam) - mu * (lam - 1))

    expected = min(stable, key=grand_energy)
    assert got == pytest.approx(expected, rel=1e-3)


def test_vectorised_shape():
    mu = np.linspace(-0.05, 0.0, 12).reshape(3, 4)
    lam = free_swelling_stretch(mu)
    assert lam.shape == (3, 4)
    assert np.all(np.diff(lam.ravel()) > 0)  # more solvent, more swelling


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"mu": -0.01, "Nv": 0.0, "chi": 0.1}, "Nv"),
        ({"mu": -0.01, "Nv": -1e-3, "chi": 0.1}, "Nv"),
        ({"mu": -0.01, "Nv": float("nan"), "chi": 0.1}, "Nv"),
        ({"mu": -0.01, "Nv": 1e-3, "chi": float("inf")}, "chi"),
        ({"mu": float("nan"), "Nv": 1e-3, "chi": 0.1}, "mu"),
        ({"mu": [-0.01, float("inf")], "Nv": 1e-3, "chi": 0.1}, "mu"),
    ],
)
@pytest.mark.parametrize("solve", [free_swelling_stretch, confined_swelling_stretch])
def test_bad_parameters_name_the_parameter(solve, kwargs, word):
    with pytest.raises(ValueError, match=word):
        solve(**kwargs)


def test_free_swelling_positive_mu_without_root():
    with pytest.raises(ValueError, match="mu must not exceed"):
        free_swelling_stretch(0.5, 0.001, 0.1)


def test_stretch_to_mu_rejects_unswollen():
    with pytest.raises(ValueError, match="stretch"):
        free_swelling_mu(0.9)
