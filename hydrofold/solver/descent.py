"""Newton descent on Π: the tangent shifted until positive definite, a line search on Π.

Plain Newton finds stationary points of Π, saddles included: pushed off an unstable branch it
mostly returns to it. :func:`descend` keeps every step a descent direction instead. Each
iteration factorises K + σM (M the mass matrix; MUMPS LDLᵀ reports the inertia of what it
factorises, so positive definiteness costs nothing extra); while that has a negative
eigenvalue σ grows. The step d = −(K + σM)⁻¹R is then backtracked until Π falls enough
(Armijo), and σ shrinks after a full step, so that near a stable minimum the iteration is
plain Newton and converges quadratically (Nocedal & Wright, Numerical Optimization, 2nd ed.,
§3.4, Hessian modification with a multiple of a positive definite matrix). A factorisation
is kept for a few steps while they contract |R| well and need no backtracking (a modified
Newton; the assembly and factorisation of K are the cost of an iteration, a step on an old
factorisation is a residual and two triangular solves).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from petsc4py import PETSc

from hydrofold.solver.snes import EnergyMinimiser, SolveResult
from hydrofold.solver.stability import TangentAnalysis
from hydrofold.timing import TIMINGS


@dataclass(frozen=True)
class DescentSettings:
    """Iteration limits and the shift's control (σ in the eigenvalue units of K φ = λ M φ)."""

    max_iterations: int = 80  # factorisations of K + σM (assembly and LDLᵀ: the cost)
    #: Steps on one factorisation before the next: each a residual, two triangular solves
    #: and the line search's energies. A new factorisation comes sooner when a step was cut
    #: by the line search or |R| fell by less than ``lag_contraction``.
    lagged_steps: int = 6
    lag_contraction: float = 0.5
    shift_floor: float = 1e-6  # smallest non-zero σ tried when K itself is indefinite
    shift_growth: float = 4.0  # σ ← growth·σ while K + σM is indefinite
    shift_decay: float = 0.25  # σ ← decay·σ after a full step (0 below shift_floor)
    armijo: float = 1e-4  # sufficient decrease: ΔΠ ≤ armijo · t · R·d
    backtracks: int = 30  # halvings of the step before the iteration gives up


def descend(minimiser: EnergyMinimiser, analysis: TangentAnalysis, shift: float = 0.0,
            settings: DescentSettings = DescentSettings()) -> SolveResult:
    """Minimise Π from the current ``u`` (which holds the last iterate afterwards).

    ``shift`` is the first σ to try (e.g. twice the most negative eigenvalue at the start).
    Converged when |R| meets the minimiser's SNES tolerances (atol, or rtol relative to the
    start). Every step lowers Π, so the result is a minimum or, where an unstable direction
    is exactly unexcited (a symmetric start on a symmetric problem), a saddle: the caller
    checks the inertia. A factorisation serves up to ``lagged_steps`` steps (a modified
    Newton; each step is still a descent direction, K + σM being positive definite), so
    the long creeps of a branch switch or a jump cost triangular solves, not factorisations.
    ``iterations`` counts the steps. Reasons: CONVERGED_FNORM_ABS / CONVERGED_FNORM_RELATIVE,
    DIVERGED_MAX_IT (``max_iterations`` factorisations), DIVERGED_LINE_SEARCH (no decrease
    along a freshly factorised descent direction, or Π not finite)."""
    rtol, atol, _, _ = minimiser.snes.getTolerances()
    x = minimiser.u.x.petsc_vec.copy()  # the iterate; u holds trial states meanwhile
    residual = x.duplicate()
    step = x.duplicate()
    trial = x.duplicate()
    norms: list[float] = []
    sigma = max(shift, 0.0)
    M = analysis.mass_matrix()
    minimiser.shift_matrix = M
    reason = "DIVERGED_MAX_IT"
    steps = factorisations = since = 0
    refactorise, fresh = True, False
    energy = minimiser.assemble_energy()
    try:
        with TIMINGS.measure("descent"):
            while True:
                minimiser.residual(x, residual)
                norms.append(residual.norm())
                if norms[-1] <= max(atol, rtol * norms[0]):
                    reason = ("CONVERGED_FNORM_ABS" if norms[-1] <= atol
                              else "CONVERGED_FNORM_RELATIVE")
                    break
                if (since >= settings.lagged_steps or len(norms) > 1
                        and norms[-1] > settings.lag_contraction * norms[-2]):
                    refactorise = True
                if refactorise:
                    if factorisations == settings.max_iterations:
                        break
                    sigma = _factorise_definite(minimiser, analysis, sigma, settings)
                    factorisations += 1
                    refactorise, fresh, since = False, True, 0
                analysis.ksp.solve(residual, step)
                step.scale(-1.0)
                slope = residual.dot(step)  # dΠ/dt at t = 0, negative
                t, accepted = 1.0, False
                for _ in range(settings.backtracks):
                    x.copy(trial)
                    trial.axpy(t, step)
                    minimiser.set_u(trial)
                    new = minimiser.assemble_energy()
                    # round-off slack: next to the minimum the decrease is below ε·|Π|
                    if np.isfinite(new) and new - energy <= (settings.armijo * t * slope
                                                             + 1e-13 * abs(energy)):
                        accepted = True
                        break
                    t *= 0.5
                if not accepted:
                    if not fresh:  # the old factorisation no longer points downhill enough
                        refactorise = True
                        norms.pop()
                        continue
                    reason = "DIVERGED_LINE_SEARCH"
                    break
                trial.copy(x)
                energy = new
                steps += 1
                since += 1
                if t < 1.0:
                    refactorise = True
                elif fresh:
                    sigma *= settings.shift_decay
                    if sigma < settings.shift_floor:
                        sigma = 0.0
                fresh = False
    finally:
        TIMINGS.count("descent_steps", steps)
        minimiser.shift = 0.0
        minimiser.set_u(x)
        for v in (x, residual, step, trial):
            v.destroy()
    return SolveResult(reason.startswith("CONVERGED"), reason, steps, norms)


def _factorise_definite(minimiser: EnergyMinimiser, analysis: TangentAnalysis, sigma: float,
                        settings: DescentSettings) -> float:
    """Factorise K + σM at the current u, raising σ until it is positive definite (K alone
    first when σ = 0); returns the σ used. K is assembled once; a larger σ adds the
    difference times M to it. The factorisation stays in ``analysis.ksp``."""
    minimiser.shift = sigma
    analysis.update()
    while analysis.inertia().negative or analysis.inertia().zero:
        larger = max(sigma * settings.shift_growth, settings.shift_floor)
        analysis.A.axpy(larger - sigma, minimiser.shift_matrix,
                        structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        sigma = minimiser.shift = larger
        analysis.refactorise()
    return sigma
