"""Inverse design of PEGDA/PPGDMA bilayer strips (second paper, Sec. 3.3, Figs. 4–5).

Given a target final curvature κ* (1/mm) and actuation time t* (s, time to ``fraction`` of
the final curvature):

* free total thickness (Fig. 4): find the PEGDA and PPGDMA thicknesses h1, h2 with the
  materials fixed;
* fixed total thickness T (Fig. 5): find h1 (h2 = T − h1) and the PPGDMA modulus E2.

For a fixed h1, the final curvature rises and then falls with h2 (and with E2): a thin,
stiff active layer bends a thick support least. Like the paper (which only studies active
layers much thinner than the support) we take the branch beyond the maximum: h2 above the
curvature-maximising thickness, E2 above the curvature-maximising modulus. The actuation
time is set mainly by h1 (t ∝ h1²/D) and only weakly by the support. Both problems are
solved by nested one-dimensional root finding (Brent), with a :class:`DesignError` naming
the target that cannot be reached and the reachable range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerInputError,
    BilayerMaterial,
    actuation_time,
    final_curvature,
)


class DesignError(BilayerInputError):
    """The design target cannot be reached; the message names it and what is reachable."""


@dataclass(frozen=True)
class Design:
    """A bilayer strip that meets the targets (thicknesses in mm, moduli in MPa)."""

    h1: float
    h2: float
    E1: float
    E2: float
    final_curvature: float  # 1/mm
    actuation_time: float  # s


def _final(h1: float, h2: float, material: BilayerMaterial) -> float:
    return final_curvature(h1, h2, material.E1, material.E2, material.equilibrium_stretch)


def _peak(f, lo: float, hi: float) -> tuple[float, float]:
    """Maximiser and maximum of a single-peaked f on [lo, hi], searched in log scale."""
    result = minimize_scalar(lambda s: -f(math.exp(s)), bounds=(math.log(lo), math.log(hi)),
                             method="bounded", options={"xatol": 1e-10})
    return math.exp(result.x), -result.fun


def _on_falling_branch(f, target: float, start: float, stop: float) -> float | None:
    """x in [start, stop] (f falling there) with f(x) = target, or None."""
    if not f(stop) <= target <= f(start):
        return None
    return math.exp(brentq(lambda s: f(math.exp(s)) - target, math.log(start), math.log(stop),
                           xtol=1e-14, rtol=1e-12))


def support_thickness_for(kappa: float, h1: float, material: BilayerMaterial = TABLE1,
                          max_ratio: float = 1e4) -> float | None:
    """PPGDMA thickness h2 > argmax giving the final curvature κ (1/mm) on PEGDA h1."""
    f = lambda h2: _final(h1, h2, material)  # noqa: E731
    h_peak, _ = _peak(f, 1e-3 * h1, max_ratio * h1)
    return _on_falling_branch(f, kappa, h_peak, max_ratio * h1)


def design_thicknesses(target_curvature: float, target_time: float,
                       material: BilayerMaterial = TABLE1, fraction: float = 0.85,
                       h1_range: tuple[float, float] = (1e-3, 5.0)) -> Design:
    """Thicknesses (Fig. 4 scenario): h1 from the actuation time, h2 from the curvature."""
    _check_targets(target_curvature, target_time)
    lo, hi = h1_range

    def time_error(log_h1: float) -> float:
        h1 = math.exp(log_h1)
        h2 = support_thickness_for(target_curvature, h1, material)
        if h2 is None:
            return math.nan
        return actuation_time(h1, h2, material, fraction) - target_time

    # The largest reachable curvature falls like 1/h1 (the section scales with h1), the
    # time grows like h1²: scan h1 for the interval where the curvature is reachable.
    grid = np.geomspace(lo, hi, 60)
    errors = [time_error(math.log(h)) for h in grid]
    reachable = [h for h, e in zip(grid, errors) if np.isfinite(e)]
    if not reachable:
        raise DesignError(f"target_curvature = {target_curvature} 1/mm is not reachable with "
                          f"PEGDA thicknesses in {h1_range} mm")
    for (a, ea), (b, eb) in zip(zip(grid, errors), zip(grid[1:], errors[1:])):
        if np.isfinite(ea) and np.isfinite(eb) and ea * eb <= 0:
            h1 = math.exp(brentq(time_error, math.log(a), math.log(b), xtol=1e-12))
            h2 = support_thickness_for(target_curvature, h1, material)
            return Design(h1, h2, material.E1, material.E2, _final(h1, h2, material),
                          actuation_time(h1, h2, material, fraction))
    times = [e + target_time for e in errors if np.isfinite(e)]
    raise DesignError(
        f"target_time = {target_time} s cannot be reached together with target_curvature = "
        f"{target_curvature} 1/mm: reachable actuation times {min(times):.3g}–"
        f"{max(times):.3g} s (PEGDA {min(reachable):.3g}–{max(reachable):.3g} mm)")


def design_modulus(target_curvature: float, target_time: float, total_thickness: float,
                   material: BilayerMaterial = TABLE1, fraction: float = 0.85,
                   modulus_range: tuple[float, float] = (0.01, 1e4)) -> Design:
    """PEGDA thickness and PPGDMA modulus for a fixed total thickness (Fig. 5 scenario)."""
    _check_targets(target_curvature, target_time)
    if not total_thickness > 0:
        raise DesignError(f"total_thickness must be > 0 (mm), got {total_thickness}")

    def modulus_for(h1: float) -> float | None:
        h2 = total_thickness - h1
        f = lambda E2: _final(h1, h2, material.replace(E2=E2))  # noqa: E731
        E_peak, _ = _peak(f, *modulus_range)
        return _on_falling_branch(f, target_curvature, E_peak, modulus_range[1])

    def time_error(h1: float) -> float:
        E2 = modulus_for(h1)
        if E2 is None:
            return math.nan
        return actuation_time(h1, total_thickness - h1, material.replace(E2=E2),
                              fraction) - target_time

    grid = np.linspace(total_thickness * 1e-3, total_thickness * 0.999, 80)
    errors = [time_error(h) for h in grid]
    for (a, ea), (b, eb) in zip(zip(grid, errors), zip(grid[1:], errors[1:])):
        if np.isfinite(ea) and np.isfinite(eb) and ea * eb <= 0:
            h1 = brentq(time_error, a, b, xtol=1e-14)
            E2 = modulus_for(h1)
            designed = material.replace(E2=E2)
            h2 = total_thickness - h1
            return Design(h1, h2, material.E1, E2, _final(h1, h2, designed),
                          actuation_time(h1, h2, designed, fraction))
    times = [e + target_time for e in errors if np.isfinite(e)]
    reach = (f"reachable actuation times {min(times):.3g}–{max(times):.3g} s"
             if times else "no PEGDA thickness reaches that curvature")
    raise DesignError(
        f"target_curvature = {target_curvature} 1/mm with target_time = {target_time} s is "
        f"not reachable at total_thickness = {total_thickness} mm with PPGDMA moduli in "
        f"{modulus_range} MPa: {reach}")


def _check_targets(target_curvature: float, target_time: float) -> None:
    if not (math.isfinite(target_curvature) and target_curvature > 0):
        raise DesignError(f"target_curvature must be > 0 (1/mm), got {target_curvature}")
    if not (math.isfinite(target_time) and target_time > 0):
        raise DesignError(f"target_time must be > 0 (s), got {target_time}")
