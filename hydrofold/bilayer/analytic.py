"""Diffusion-driven bending of a hydrophilic/hydrophobic (PEGDA/PPGDMA) bilayer strip.

Second paper (Zhao, Kuang, Yuan, Qi, Fang 2018), Sec. 2.3. Water diffuses one-dimensionally
into the PEGDA layer (thickness h1, 0 ≤ x ≤ h1, x measured from the PEGDA/PPGDMA interface,
which is impermeable; x = h1 is wet, C = C0 there from t = 0), Eqs. (1)–(3); the PEGDA swells
with the stretch λs = (1 + ΩC)^(1/3), Eq. (5); the PPGDMA (thickness h2, −h2 ≤ x ≤ 0) does
not swell. Beam strains e1 = ε_b − ln λs + κx (PEGDA), e2 = ε_b + κx (PPGDMA), Eq. (7), with
zero axial force and moment, Eq. (8), give the curvature κ(t), Eq. (9), and at equilibrium
Eq. (10). Units: mm, s, MPa, mol/L, L/mol; curvature in 1/mm.

The concentration profile depends on x/h1 and τ = D t / h1² only, so κ(t) is computed from
two profile integrals g0(τ) = ∫₀¹ ln λs dξ and g1(τ) = ∫₀¹ ln λs ξ dξ (ξ = x/h1):
I0 = ∫ E1 ln λs dx = E1 h1 g0 and I1 = ∫ E1 ln λs x dx = E1 h1² g1.

Table 1's Ω = 0.18 L/mol is ten times the molar volume of liquid water (0.018 L/mol). Only
the product ΩC0 enters the model; with the printed values ΩC0 = 0.756 (λs = 1.206 at
equilibrium, 75 % volume swelling), and Eq. (10) gives κ = 0.145 mm⁻¹ for the 25 µm PEGDA
strip of 0.635 mm, which is what the paper reports (0.14 mm⁻¹ in Fig. 3A). With 0.018 L/mol
the same strip would reach only 0.019 mm⁻¹. We keep the printed value as the default.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import erfc


class BilayerInputError(ValueError):
    """A parameter of the bilayer model is out of range; the message names it."""


def _require_positive(**values: float) -> None:
    for name, value in values.items():
        if not (np.all(np.isfinite(value)) and np.all(np.asarray(value) > 0)):
            raise BilayerInputError(f"{name} must be > 0, got {value}")


@dataclass(frozen=True)
class BilayerMaterial:
    """Material set of the bilayer model; defaults are the paper's Table 1."""

    D: float = 2.7e-5  # mm²/s, water diffusivity in PEGDA (fitted)
    C0: float = 4.2  # mol/L, equilibrium water concentration in PEGDA (fitted)
    Omega: float = 0.18  # L/mol, as printed (see the module docstring)
    E1: float = 27.0  # MPa, PEGDA (DMA, rubbery plateau)
    E2: float = 10.0  # MPa, PPGDMA

    def __post_init__(self) -> None:
        _require_positive(D=self.D, C0=self.C0, Omega=self.Omega, E1=self.E1, E2=self.E2)

    @property
    def equilibrium_stretch(self) -> float:
        """λs at equilibrium, (1 + Ω C0)^(1/3)."""
        return (1.0 + self.Omega * self.C0) ** (1.0 / 3.0)

    def replace(self, **changes: float) -> BilayerMaterial:
        return dataclasses.replace(self, **changes)


TABLE1 = BilayerMaterial()

#: Below this τ = D t / h², the concentration uses the short-time (erfc image) series.
SHORT_TIME_TAU = 0.1
_GAUSS_POINTS, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(64)


# -- diffusion and swelling -------------------------------------------------------------------
def relative_concentration(xi, tau) -> np.ndarray:
    """C/C0 at ξ = x/h (0 interface, 1 wet surface) and τ = D t/h², Eq. (3).

    For τ ≥ SHORT_TIME_TAU the Fourier series of Eq. (3); below, the equivalent image series
    Σ (−1)ⁿ [erfc(((2n+1) − ξ)/(2√τ)) + erfc(((2n+1) + ξ)/(2√τ))], which converges in a few
    terms at small τ where the Fourier series would need thousands. Both are summed until
    the next term is below 1e-16. ``xi`` and ``tau`` broadcast against each other."""
    xi, tau = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(tau, dtype=float))
    if np.any(tau < 0):
        raise BilayerInputError(f"time must be >= 0, got tau = {tau.min()}")
    out = np.zeros(xi.shape)
    short = tau < SHORT_TIME_TAU
    if np.any(short & (tau > 0)):
        m = short & (tau > 0)
        x, s = xi[m], 2.0 * np.sqrt(tau[m])
        total = np.zeros(x.shape)
        for n in range(50):
            k = 2 * n + 1
            term = (-1) ** n * (erfc((k - x) / s) + erfc((k + x) / s))
            total += term
            if np.all(np.abs(term) < 1e-16):
                break
        out[m] = total
    out[short & (tau == 0)] = (xi[short & (tau == 0)] >= 1.0).astype(float)
    if np.any(~short):
        m = ~short
        x, t = xi[m], tau[m]
        series = np.zeros(x.shape)
        n_max = int(math.ceil(0.5 * (math.sqrt(4 * 40.0 / (math.pi**2 * t.min())) - 1))) + 1
        for n in range(n_max + 1):
            k = 2 * n + 1
            series += (-1) ** n / k * np.exp(-k * k * math.pi**2 * t / 4) * np.cos(
                k * math.pi * x / 2)
        out[m] = 1.0 - 4.0 / math.pi * series
    return out


def concentration(x, t, h1: float, material: BilayerMaterial = TABLE1) -> np.ndarray:
    """Water concentration C(x, t) (mol/L) in a PEGDA layer of thickness h1 (mm), x in mm
    from the interface, t in s, dry at t = 0, Eq. (3)."""
    _require_positive(h1=h1)
    _require_nonnegative_time(t)
    return material.C0 * relative_concentration(np.asarray(x) / h1,
                                                material.D * np.asarray(t) / h1**2)


def swelling_stretch(C, material: BilayerMaterial = TABLE1) -> np.ndarray:
    """Linear swelling stretch λs = (1 + ΩC)^(1/3) of PEGDA at concentration C, Eq. (5)."""
    return (1.0 + material.Omega * np.asarray(C, dtype=float)) ** (1.0 / 3.0)


def swelling_stretch_profile(x, t, h1: float, material: BilayerMaterial = TABLE1) -> np.ndarray:
    """λs(x, t) in a PEGDA layer of thickness h1 (mm), x in [0, h1] from the interface."""
    return swelling_stretch(concentration(x, t, h1, material), material)


def _require_nonnegative_time(t) -> None:
    t = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise BilayerInputError(f"time t must be >= 0 (s), got {t.min() if t.size else t}")


def _layer_points(tau: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss points ξ and weights on [0, 1], packed into the wet boundary layer at small τ
    (beyond 12 √τ from the wet surface C/C0 < 1e-30)."""
    width = min(1.0, 12.0 * math.sqrt(tau))
    xi = 1.0 - width * 0.5 * (_GAUSS_POINTS + 1.0)
    return xi, width * 0.5 * _GAUSS_WEIGHTS


def profile_integrals(tau, omega_c0: float) -> tuple[np.ndarray, np.ndarray]:
    """g0(τ) = ∫₀¹ ln λs dξ and g1(τ) = ∫₀¹ ln λs ξ dξ, with ln λs = ln(1 + ΩC0 C/C0)/3."""
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    g0, g1 = np.zeros(tau.shape), np.zeros(tau.shape)
    for i, t in enumerate(tau):
        if t == 0:
            continue
        xi, w = _layer_points(float(t))
        log_stretch = np.log1p(omega_c0 * relative_concentration(xi, t)) / 3.0
        g0[i], g1[i] = np.dot(w, log_stretch), np.dot(w, log_stretch * xi)
    return g0, g1


def mean_relative_concentration(tau: float) -> float:
    """The mean C/C0 across a layer (∫₀¹ C/C0 dξ) at τ = D t/h², Eq. (3)."""
    if tau < 0:
        raise BilayerInputError(f"time must be >= 0, got tau = {tau}")
    if tau == 0:
        return 0.0
    xi, w = _layer_points(float(tau))
    return float(np.dot(w, relative_concentration(xi, tau)))


def mean_swelling_stretch(t, thickness: float, material: BilayerMaterial = TABLE1) -> np.ndarray:
    """Average linear swelling stretch of a free PEGDA film of ``thickness`` = 2h (mm)
    wetted on both faces, Eq. (6) (the disc of Fig. 2B)."""
    _require_positive(thickness=thickness)
    _require_nonnegative_time(t)
    h = 0.5 * thickness
    taus = np.atleast_1d(material.D * np.asarray(t, dtype=float) / h**2)
    out = np.empty(taus.shape)
    for i, tau in enumerate(taus):
        if tau == 0:
            out[i] = 1.0
            continue
        xi, w = _layer_points(float(tau))
        out[i] = np.dot(w, swelling_stretch(material.C0 * relative_concentration(xi, tau),
                                            material)) + (1.0 - w.sum())
    return out.reshape(np.shape(t))


# -- curvature --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Section:
    """Sums of the two-layer section (per unit width): A = ∫E, B = ∫E x, Dm = ∫E x²."""

    A: float  # N/mm
    B: float  # N
    Dm: float  # N·mm

    @classmethod
    def of(cls, h1: float, h2: float, E1: float, E2: float) -> Section:
        _require_positive(h1=h1, h2=h2, E1=E1, E2=E2)
        return cls(A=E1 * h1 + E2 * h2, B=0.5 * (E1 * h1**2 - E2 * h2**2),
                   Dm=(E1 * h1**3 + E2 * h2**3) / 3.0)

    @property
    def determinant(self) -> float:
        """A Dm − B² > 0."""
        return self.A * self.Dm - self.B**2

    @property
    def bending_stiffness(self) -> float:
        """Bending stiffness per unit width about the neutral axis, Dm − B²/A (N·mm)."""
        return self.determinant / self.A

    def curvature(self, I0, I1):
        """κ for the eigenstrain integrals I0 = ∫E1 ln λs dx, I1 = ∫E1 ln λs x dx, Eq. (9):
        κ = (½(E1h1² − E2h2²) I0 − (E1h1 + E2h2) I1) / (¼(E1h1² − E2h2²)² − ⅓(E1h1 + E2h2)
        (E1h1³ + E2h2³)), i.e. (A I1 − B I0)/(A Dm − B²)."""
        return (self.A * np.asarray(I1) - self.B * np.asarray(I0)) / self.determinant


def final_curvature(h1, h2, E1, E2, stretch) -> float | np.ndarray:
    """Equilibrium curvature (1/mm) of a bilayer, Eq. (10): PEGDA thickness h1 (mm) and
    modulus E1 (MPa) swollen by the linear stretch ``stretch``, on PPGDMA h2, E2.
    Vectorised over array arguments."""
    h1, h2, E1, E2, stretch = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                   for v in (h1, h2, E1, E2, stretch)))
    _require_positive(h1=h1, h2=h2, E1=E1, E2=E2, stretch=stretch)
    section = Section(A=E1 * h1 + E2 * h2, B=0.5 * (E1 * h1**2 - E2 * h2**2),
                      Dm=(E1 * h1**3 + E2 * h2**3) / 3.0)
    L = np.log(stretch)
    value = section.curvature(E1 * L * h1, E1 * L * h1**2 / 2)
    return float(value) if value.ndim == 0 else value


def curvature(t, h1: float, h2: float, material: BilayerMaterial = TABLE1):
    """Curvature κ(t) (1/mm) of a PEGDA (h1) / PPGDMA (h2) strip put into water at t = 0,
    Eq. (9); t in s (scalar or array)."""
    section = Section.of(h1, h2, material.E1, material.E2)
    _require_nonnegative_time(t)
    tau = material.D * np.asarray(t, dtype=float) / h1**2
    g0, g1 = profile_integrals(tau, material.Omega * material.C0)
    value = section.curvature(material.E1 * h1 * g0, material.E1 * h1**2 * g1)
    return float(value[0]) if np.ndim(t) == 0 else value.reshape(np.shape(t))


def actuation_time(h1: float, h2: float, material: BilayerMaterial = TABLE1,
                   fraction: float = 0.85) -> float:
    """Time (s) for the curvature to reach ``fraction`` of its final value (t85 by default).
    κ(t)/κ(∞) rises monotonically (both profile integrals grow with time)."""
    if not 0 < fraction < 1:
        raise BilayerInputError(f"fraction must be in (0, 1), got {fraction}")
    section = Section.of(h1, h2, material.E1, material.E2)
    L = math.log(material.equilibrium_stretch)
    final = section.curvature(material.E1 * h1 * L, material.E1 * h1**2 * L / 2)

    def shortfall(log_tau: float) -> float:
        g0, g1 = profile_integrals(math.exp(log_tau), material.Omega * material.C0)
        return float(section.curvature(material.E1 * h1 * g0[0],
                                       material.E1 * h1**2 * g1[0])) / final - fraction

    log_tau = brentq(shortfall, math.log(1e-12), math.log(50.0), xtol=1e-12, rtol=1e-12)
    return math.exp(log_tau) * h1**2 / material.D


# -- actuation force --------------------------------------------------------------------------
def blocked_moment(t, h1: float, h2: float, material: BilayerMaterial = TABLE1):
    """Moment per unit width (N·mm/mm) that keeps the strip straight at time t (s): the
    free curvature κ(t) times the section's bending stiffness, (A Dm − B²)/A κ(t)."""
    section = Section.of(h1, h2, material.E1, material.E2)
    return section.bending_stiffness * np.asarray(curvature(t, h1, h2, material))


def blocked_force(t, h1: float, h2: float, length: float, width: float,
                  material: BilayerMaterial = TABLE1):
    """Actuation force (N) at time t (s): the transverse force at the free end of a strip
    clamped at the other end (``length``, ``width`` in mm) that keeps that end from moving.
    With the swelling curvature κ(t) uniform, tip deflection κL²/2 − F L³/(3 EI) = 0, so
    F = 3 EI κ(t) / (2 L), EI = width · (A Dm − B²)/A."""
    _require_positive(length=length, width=width)
    return 1.5 * width * np.asarray(blocked_moment(t, h1, h2, material)) / length
