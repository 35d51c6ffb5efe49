"""Equilibrium swelling of a Flory–Rehner gel with a neo-Hookean network (Hong, Liu & Suo 2009).

Free energy per unit *dry* volume, normalised by kT/v (v: volume of a solvent molecule)::

    W(F, mu) = ½·Nv·(I1 − 3 − 2 ln J) − [(J − 1)·ln(J/(J − 1)) + chi/J] − mu·(J − 1)

with ``Nv`` the number of chains per dry volume times v, ``chi`` the Flory interaction
parameter and ``mu`` the solvent chemical potential divided by kT. Two homogeneous states are
solved here without any finite elements:

* free swelling, ``F = λ I``::

      mu = Nv (1/λ − 1/λ³) + ln(1 − 1/λ³) + 1/λ³ + chi/λ⁶

* laterally confined swelling, ``F = diag(1, 1, λ)``::

      mu = ln(1 − 1/λ) + 1/λ + chi/λ² + Nv (λ − 1/λ)

For a given ``mu`` the stretch is the root of that equation on a branch where ``mu`` rises with
``λ`` (a stable state). Where several stable roots exist (poor solvents, ``chi > 1/2``), the one
with the lowest grand free energy ``W`` is returned. Where none exists (``mu`` above every stable
state, possible for ``mu > 0``) a ``ValueError`` says so.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike

# Search range of the stretch, as u = ln(λ − 1): λ − 1 from 1e-17 to 1e6.
_U_MIN, _U_MAX = np.log(1e-17), np.log(1e6)
_SCAN_POINTS = 4000
_BISECTIONS = 200


@dataclass(frozen=True)
class _HomogeneousState:
    """mu(λ), dmu/dλ and W(λ) of one homogeneous deformation, written in d = λ − 1."""

    name: str
    mu: Callable[[np.ndarray, float, float], np.ndarray]
    dmu: Callable[[np.ndarray, float, float], np.ndarray]
    energy: Callable[[np.ndarray, float, float, np.ndarray], np.ndarray]


def _mixing_energy(J_minus_1: np.ndarray, chi: float) -> np.ndarray:
    """−[(J − 1) ln(J/(J − 1)) + chi/J], accurate for J → 1."""
    J = 1.0 + J_minus_1
    return -(J_minus_1 * (np.log1p(J_minus_1) - np.log(J_minus_1)) + chi / J)


def _free_J_minus_1(d: np.ndarray) -> np.ndarray:
    """λ³ − 1 for λ = 1 + d, without cancellation."""
    return d * (3.0 + d * (3.0 + d))


def _free_mu(d: np.ndarray, Nv: float, chi: float) -> np.ndarray:
    lam = 1.0 + d
    Jm1 = _free_J_minus_1(d)
    J = 1.0 + Jm1
    return Nv * (1.0 / lam - 1.0 / lam**3) + np.log(Jm1 / J) + 1.0 / J + chi / J**2


def _free_dmu(d: np.ndarray, Nv: float, chi: float) -> np.ndarray:
    lam = 1.0 + d
    Jm1 = _free_J_minus_1(d)
    return (
        Nv * (-1.0 / lam**2 + 3.0 / lam**4)
        + 3.0 / (lam * Jm1)
        - 3.0 / lam**4
        - 6.0 * chi / lam**7
    )


def _free_energy(d: np.ndarray, Nv: float, chi: float, mu: np.ndarray) -> np.ndarray:
    lam = 1.0 + d
    Jm1 = _free_J_minus_1(d)
    elastic = 0.5 * Nv * (3.0 * lam**2 - 3.0 - 6.0 * np.log(lam))
    return elastic + _mixing_energy(Jm1, chi) - mu * Jm1


def _confined_mu(d: np.ndarray, Nv: float, chi: float) -> np.ndarray:
    lam = 1.0 + d
    return np.log(d / lam) + 1.0 / lam + chi / lam**2 + Nv * (lam - 1.0 / lam)


def _confined_dmu(d: np.ndarray, Nv: float, chi: float) -> np.ndarray:
    lam = 1.0 + d
    return 1.0 / (lam**2 * d) - 2.0 * chi / lam**3 + Nv * (1.0 + 1.0 / lam**2)


def _confined_energy(d: np.ndarray, Nv: float, chi: float, mu: np.ndarray) -> np.ndarray:
    lam = 1.0 + d
    elastic = 0.5 * Nv * (lam**2 - 1.0 - 2.0 * np.log(lam))
    return elastic + _mixing_energy(d, chi) - mu * d


FREE = _HomogeneousState("free swelling", _free_mu, _free_dmu, _free_energy)
CONFINED = _HomogeneousState("confined swelling", _confined_mu, _confined_dmu, _confined_energy)


#: The model's range: Nv = 1 is a chain per solvent molecule's volume (a gel that hardly
#: swells; the paper's is 0.001), and |χ| = 10 is far beyond any polymer–solvent pair's; past
#: them the scan's numbers overflow.
NV_MAX, CHI_MAX = 1.0, 10.0


def _check_parameters(mu: np.ndarray, Nv: float, chi: float) -> None:
    if not (np.isfinite(Nv) and 0.0 < Nv <= NV_MAX):
        raise ValueError(f"Nv must be a number in (0, {NV_MAX:g}] (chains per dry volume × v), "
                         f"got {Nv!r}")
    if not (np.isfinite(chi) and abs(chi) <= CHI_MAX):
        raise ValueError(f"chi must be a number in [-{CHI_MAX:g}, {CHI_MAX:g}], got {chi!r}")
    if not np.all(np.isfinite(mu)):
        raise ValueError(f"mu must be finite, got {mu[~np.isfinite(mu)][:3].tolist()}")


def _bisect(f: Callable[[np.ndarray], np.ndarray], lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Vectorised bisection in u for f(lo) < 0 < f(hi); to the last bit of u."""
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        negative = f(mid) < 0.0
        lo = np.where(negative, mid, lo)
        hi = np.where(negative, hi, mid)
    return 0.5 * (lo + hi)


def _rising_branches(state: _HomogeneousState, Nv: float, chi: float) -> list[tuple[float, float]]:
    """Intervals [u_a, u_b] of u = ln(λ − 1) on which mu(λ) increases."""
    u = np.linspace(_U_MIN, _U_MAX, _SCAN_POINTS)
    slope = state.dmu(np.exp(u), Nv, chi)
    rising = slope > 0.0
    changes = np.flatnonzero(rising[1:] != rising[:-1])
    edges = []
    for k in changes:
        sign = 1.0 if rising[k] else -1.0
        edges.append(
            float(_bisect(lambda x, s=sign: -s * state.dmu(np.exp(x), Nv, chi), u[k], u[k + 1]))
        )
    bounds = [_U_MIN, *edges, _U_MAX]
    starts_rising = bool(rising[0])
    return [
        (bounds[i], bounds[i + 1])
        for i in range(len(bounds) - 1)
        if (i % 2 == 0) == starts_rising
    ]


def _stable_stretch(state: _HomogeneousState, mu: ArrayLike, Nv: float, chi: float) -> np.ndarray:
    mu = np.asarray(mu, dtype=float)
    _check_parameters(mu, Nv, chi)
    flat = mu.ravel()
    best_d = np.full(flat.shape, np.nan)
    best_energy = np.full(flat.shape, np.inf)
    mu_max = -np.inf
    for u_a, u_b in _rising_branches(state, Nv, chi):
        d_a, d_b = np.exp(u_a), np.exp(u_b)
        mu_a, mu_b = state.mu(np.array(d_a), Nv, chi), state.mu(np.array(d_b), Nv, chi)
        mu_max = max(mu_max, float(mu_b))
        inside = (flat > mu_a) & (flat <= mu_b)
        if not np.any(inside):
            continue
        target = flat[inside]
        u = _bisect(
            lambda x, t=target: state.mu(np.exp(x), Nv, chi) - t,
            np.full(target.shape, u_a),
            np.full(target.shape, u_b),
        )
        d = np.exp(u)
        energy = state.energy(d, Nv, chi, target)
        idx = np.flatnonzero(inside)
        better = energy < best_energy[idx]
        best_d[idx[better]] = d[better]
        best_energy[idx[better]] = energy[better]
    if np.any(np.isnan(best_d)):
        bad = flat[np.isnan(best_d)]
        raise ValueError(
            f"{state.name}: no stable equilibrium for mu = {bad[:3].tolist()} with Nv = {Nv}, "
            f"chi = {chi}; mu must not exceed {mu_max:.6g} (largest mu of a stable state)"
        )
    return (1.0 + best_d).reshape(mu.shape)


def free_swelling_stretch(mu: ArrayLike, Nv: float = 0.001, chi: float = 0.1) -> np.ndarray:
    """Isotropic stress-free stretch λ (swollen/dry length) of the gel at chemical potential mu.

    ``mu`` is normalised by kT and may be an array; ``Nv`` and ``chi`` are dimensionless.
    """
    return _stable_stretch(FREE, mu, float(Nv), float(chi))


def confined_swelling_stretch(mu: ArrayLike, Nv: float = 0.001, chi: float = 0.1) -> np.ndarray:
    """Thickness stretch λ of a gel layer held at λ1 = λ2 = 1 in its plane, at mu (by kT)."""
    return _stable_stretch(CONFINED, mu, float(Nv), float(chi))


def free_swelling_mu(stretch: ArrayLike, Nv: float = 0.001, chi: float = 0.1) -> np.ndarray:
    """Chemical potential (by kT) in equilibrium with isotropic stretch λ > 1."""
    return _mu_of_stretch(FREE, stretch, Nv, chi)


def confined_swelling_mu(stretch: ArrayLike, Nv: float = 0.001, chi: float = 0.1) -> np.ndarray:
    """Chemical potential (by kT) of a laterally confined layer with thickness stretch λ > 1."""
    return _mu_of_stretch(CONFINED, stretch, Nv, chi)


def _mu_of_stretch(
    state: _HomogeneousState, stretch: ArrayLike, Nv: float, chi: float
) -> np.ndarray:
    lam = np.asarray(stretch, dtype=float)
    _check_parameters(np.zeros(1), float(Nv), float(chi))
    if not np.all(np.isfinite(lam)) or np.any(lam <= 1.0):
        raise ValueError(f"{state.name}: stretch must be finite and > 1 (swollen/dry), got {lam}")
    return state.mu(lam - 1.0, float(Nv), float(chi))


def clamped_strip_buckling_mu(
    length: float, thickness: float, mu0: float = -0.01, Nv: float = 0.001, chi: float = 0.1
) -> float:
    """Chemical potential at which a gel strip clamped at both ends, swelling from its
    stress-free state at ``mu0``, buckles as an Euler column (docs/theory.md).

    The clamps block the axial swelling strain ε_s = λ(mu)/λ(mu0) − 1, so the strip carries
    P = E A ε_s, with E the gel's drained (fixed-mu) Young's modulus; it buckles when
    P = 4π² E I / L². E cancels: ε_c = 4π² I / (A L²) = π² h² / (3 L²) for a rectangular
    section of thickness h (the buckling direction), independent of the gel's stiffness.
    """
    if not (length > 0 and thickness > 0):
        raise ValueError(f"length and thickness must be > 0, got {length}, {thickness}")
    strain = np.pi**2 * thickness**2 / (3.0 * length**2)
    lam0 = free_swelling_stretch(mu0, Nv, chi)
    return float(free_swelling_mu(lam0 * (1.0 + strain), Nv, chi))
