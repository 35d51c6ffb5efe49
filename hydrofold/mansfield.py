"""Mansfield's lenticular disc: the exact solution the plate model is checked against.

A free disc of radius R whose thickness is h0 (1 − r²/R²), with a natural curvature κ̄
uniform over it (heated with a temperature gradient through its thickness; Mansfield, Proc.
R. Soc. A 268 (1962) 316). In von Kármán theory its uniform-curvature states are exact; their
reduced energy ½ D̄ [(κ1 − κ̄)² + (κ2 − κ̄)² + 2ν (κ1 − κ̄)(κ2 − κ̄)] + ½ α D̄ (κ1κ2)²
gives the spherical cap κ1 = κ2 = κ with (1 + ν)(κ − κ̄) + α κ³ = 0, stable until
α κ² = 1 − ν, i.e. the cap's curvature κ_cr R²/h0 = √(2 (7 + ν)/(1 + ν)) at the natural
curvature κ̄_cr = 2 κ_cr / (1 + ν), κ̄_cr R²/h0 = 2√2 √(7 + ν) / (1 + ν)^{3/2} (5.1557 at
ν = 0.3; the legacy FEniCS-Shells demo's c_cr = 0.0516 for h0/R = 0.01). Past it the disc is
a cylinder (about any axis) with κ1 + κ2 = (1 + ν) κ̄ and κ1 κ2 = κ_cr². Curvatures in 1/mm.
"""

from __future__ import annotations

import math


def critical_cap_curvature(nu: float, thickness: float, radius: float) -> float:
    """κ_cr (1/mm): the cap's curvature where it loses stability."""
    return math.sqrt(2 * (7 + nu) / (1 + nu)) * thickness / radius**2


def critical_natural_curvature(nu: float, thickness: float, radius: float) -> float:
    """κ̄_cr (1/mm): the natural curvature at the sphere → cylinder bifurcation."""
    return 2 * critical_cap_curvature(nu, thickness, radius) / (1 + nu)


def cap_natural_curvature(cap: float, nu: float, thickness: float, radius: float) -> float:
    """κ̄ (1/mm) at which the spherical cap has the curvature ``cap``."""
    return cap + (1 - nu) * cap**3 / ((1 + nu) * critical_cap_curvature(nu, thickness, radius)**2)

