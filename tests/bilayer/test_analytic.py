"""The analytic PEGDA/PPGDMA bilayer model (second paper, Eqs. 3, 5, 6, 9, 10)."""

import math

import numpy as np
import pytest

from hydrofold.bilayer import analytic
from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerInputError,
    BilayerMaterial,
    actuation_time,
    blocked_force,
    blocked_moment,
    concentration,
    curvature,
    final_curvature,
    mean_swelling_stretch,
    swelling_stretch_profile,
)

LAMBDA_E = TABLE1.equilibrium_stretch


@pytest.mark.parametrize("tau", [0.02, 0.08, 0.1, 0.15, 0.5])
def test_short_and_long_time_series_agree(monkeypatch, tau):
    xi = np.linspace(0.0, 1.0, 21)
    monkeypatch.setattr(analytic, "SHORT_TIME_TAU", 10.0)
    short = analytic.relative_concentration(xi, tau)
    monkeypatch.setattr(analytic, "SHORT_TIME_TAU", 0.0)
    long = analytic.relative_concentration(xi, tau)
    np.testing.assert_allclose(short, long, atol=1e-13)


@pytest.mark.parametrize("tau", [1e-6, 1e-3, 0.05, 0.3, 2.0])
def test_concentration_solves_the_diffusion_problem(tau):
    """∂c/∂τ = ∂²c/∂ξ² inside, c = 1 at the wet face, ∂c/∂ξ = 0 at the interface, and the
    uptake matches Crank's M_t/M_∞ = 1 − Σ 8/((2n+1)²π²) exp(−(2n+1)²π²τ/4)."""
    c = analytic.relative_concentration
    d = 1e-4 * math.sqrt(tau)
    xi = 1.0 - np.linspace(0.5, 4.0, 8) * math.sqrt(tau) if tau < 0.05 else np.linspace(
        0.1, 0.9, 9)
    dt = 1e-4 * tau
    dc_dt = (c(xi, tau + dt) - c(xi, tau - dt)) / (2 * dt)
    d2c = (c(xi + d, tau) - 2 * c(xi, tau) + c(xi - d, tau)) / d**2
    np.testing.assert_allclose(dc_dt, d2c, rtol=2e-4, atol=1e-6 * np.abs(dc_dt).max())
    assert c(np.array([1.0]), tau)[0] == pytest.approx(1.0, abs=1e-14)
    assert (c(np.array([1e-6]), tau) - c(np.array([0.0]), tau))[0] == pytest.approx(0, abs=1e-9)
    xs, ws = np.polynomial.legendre.leggauss(200)
    lo = max(0.0, 1.0 - 14 * math.sqrt(tau))
    nodes, weights = lo + (1 - lo) * (xs + 1) / 2, (1 - lo) / 2 * ws
    uptake = np.dot(weights, c(nodes, tau))
    k = 2 * np.arange(2000) + 1
    crank = 1 - np.sum(8 / (k**2 * math.pi**2) * np.exp(-(k**2) * math.pi**2 * tau / 4))
    assert uptake == pytest.approx(crank, rel=1e-9, abs=1e-12)


def test_concentration_limits_and_units():
    h1 = 0.051
    assert np.all(concentration([0.0, 0.02], 0.0, h1) == 0.0)
    assert concentration(h1, 0.0, h1) == pytest.approx(TABLE1.C0)
    np.testing.assert_allclose(concentration([0.0, 0.03], 1e5, h1), TABLE1.C0, rtol=1e-12)
    np.testing.assert_allclose(swelling_stretch_profile([0.0, h1], 1e5, h1), LAMBDA_E)


def test_printed_omega_gives_the_reported_curvature():
    """Ω C0 = 0.18·4.2: λs = 1.206, and the 25 µm strip bends to 0.145 mm⁻¹ (paper: 0.14)."""
    assert LAMBDA_E == pytest.approx(1.756 ** (1 / 3))
    assert final_curvature(0.025, 0.61, 27.0, 10.0, LAMBDA_E) == pytest.approx(0.1446, abs=5e-4)


@pytest.mark.parametrize("h1, h2, E1, E2", [(0.025, 0.61, 27, 10), (0.3, 0.2, 5, 50),
                                           (0.1, 0.1, 1, 1)])
def test_final_curvature_is_timoshenkos_bilayer(h1, h2, E1, E2):
    """Timoshenko (1925): κ = 6ε(1+m)² / (h(3(1+m)² + (1+mn)(m² + 1/(mn)))), m = h1/h2,
    n = E1/E2, h = h1 + h2, for a mismatch strain ε = ln λs."""
    m, n, h, eps = h1 / h2, E1 / E2, h1 + h2, math.log(LAMBDA_E)
    timoshenko = 6 * eps * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n)
                                                * (m**2 + 1 / (m * n))))
    assert final_curvature(h1, h2, E1, E2, LAMBDA_E) == pytest.approx(timoshenko, rel=1e-12)


def test_curvature_rises_monotonically_to_the_final_value():
    h1, h2 = 0.051, 0.584
    t = np.concatenate([[0.0], np.geomspace(1e-3, 1e4, 80)])
    kappa = curvature(t, h1, h2)
    assert kappa[0] == 0.0 and np.all(np.diff(kappa) >= 0)
    assert np.all(np.diff(kappa[t < 300]) > 0)  # strictly until it has saturated
    assert kappa[-1] == pytest.approx(final_curvature(h1, h2, 27, 10, LAMBDA_E), rel=1e-10)
    assert curvature(10.0, h1, h2) == pytest.approx(kappa[np.argmin(np.abs(t - 10.0))], rel=0.2)


def test_actuation_time():
    h1, h2 = 0.038, 0.597
    t85 = actuation_time(h1, h2)
    final = final_curvature(h1, h2, 27, 10, LAMBDA_E)
    assert curvature(t85, h1, h2) == pytest.approx(0.85 * final, rel=1e-9)
    assert actuation_time(h1, h2, fraction=0.5) < t85
    # The paper: three times the PEGDA thickness, almost ten times the actuation time
    # (25 → 76 µm on a 0.635 mm strip).
    ratio = actuation_time(0.076, 0.559) / actuation_time(0.025, 0.61)
    assert 8.0 < ratio < 10.0
    # Only D/h1² sets the time scale of the diffusion.
    slow = TABLE1.replace(D=TABLE1.D / 4)
    assert actuation_time(h1, h2, slow) == pytest.approx(4 * t85, rel=1e-9)


def test_same_relative_speed_on_different_supports():
    """Fig. 3D: 51 µm PEGDA on 0.38, 0.635, 1 mm PPGDMA: t85 within 3 % of each other."""
    times = [actuation_time(0.051, h2) for h2 in (0.38, 0.635, 1.0)]
    assert (max(times) - min(times)) / min(times) < 0.03


def test_free_film_swells_to_equilibrium():
    stretch = mean_swelling_stretch([0.0, 10.0, 1e3, 1e6], 0.7)
    assert stretch[0] == 1.0 and np.all(np.diff(stretch) > 0)
    assert stretch[-1] == pytest.approx(LAMBDA_E, rel=1e-12)


def test_blocked_moment_holds_the_strip_flat():
    """The moment about the neutral axis of the stresses of the flat strip (κ = 0, free
    axial strain) equals the blocked moment, computed here from the strain field directly."""
    h1, h2, E1, E2 = 0.051, 0.584, 27.0, 10.0
    L = math.log(LAMBDA_E)
    A = E1 * h1 + E2 * h2
    eps_b = E1 * L * h1 / A  # zero axial force with κ = 0
    z_n = 0.5 * (E1 * h1**2 - E2 * h2**2) / A  # neutral axis
    moment = (E1 * (eps_b - L) * (h1**2 / 2 - z_n * h1)
              + E2 * eps_b * (-(h2**2) / 2 - z_n * h2))
    assert abs(moment) == pytest.approx(float(blocked_moment(1e6, h1, h2)), rel=1e-9)
    force = blocked_force(1e6, h1, h2, length=20.0, width=5.0)
    assert force == pytest.approx(1.5 * 5.0 * abs(moment) / 20.0, rel=1e-9)
    soft = blocked_force(1e6, h1, h2, 20.0, 5.0, TABLE1.replace(E1=0.2))
    assert 50 < force / soft < 200  # "two orders of magnitude" (Fig. 3C)


@pytest.mark.parametrize("call, name", [
    (lambda: final_curvature(0.0, 0.6, 27, 10, 1.2), "h1"),
    (lambda: final_curvature(0.05, -0.6, 27, 10, 1.2), "h2"),
    (lambda: final_curvature(0.05, 0.6, 27, 0, 1.2), "E2"),
    (lambda: curvature(-1.0, 0.05, 0.6), "time"),
    (lambda: curvature(1.0, 0.05, 0.6, TABLE1.replace(D=0.0)), "D"),
    (lambda: BilayerMaterial(E1=-27), "E1"),
    (lambda: actuation_time(0.05, 0.6, fraction=1.0), "fraction"),
    (lambda: blocked_force(1.0, 0.05, 0.6, length=0.0, width=5.0), "length"),
])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(BilayerInputError, match=name):
        call()
