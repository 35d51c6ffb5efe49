"""Continuation in the load parameter with stability detection and branch switching.

The parameter is the solid's :attr:`~hydrofold.model.SwellingSolid.load`: the chemical
potential mu of the gels (called mu below), or the eigenstretch λs of a gel-free swelling
solid (the PEGDA/PPGDMA plates of :mod:`hydrofold.bilayer.plates`).

Each step: tangent predictor du/dmu = −K⁻¹ ∂R/∂mu (K factorised at the last converged state),
SNES corrector, then the inertia of the new tangent. The step grows when Newton is fast and
halves when it fails; below ``min_step`` the run stops with :class:`ContinuationError` and the
last converged state kept. When the number of negative eigenvalues changes between two
states, the critical chemical potential is bracketed on the inertia (trial points by regula
falsi on the crossing eigenvalue, see ``_trial_point``), its modes are computed and
classified, and (optionally) the solution is pushed off the unstable branch along the modes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from petsc4py import PETSc

from hydrofold.model import SwellingSolid
from hydrofold.solver.descent import DescentSettings, descend
from hydrofold.solver.settings import ContinuationSettings, CriticalPoint, StepRecord
from hydrofold.solver.snes import EnergyMinimiser, SolveResult
from hydrofold.solver.stability import Inertia, TangentAnalysis, nearest_of_sign


class ContinuationError(RuntimeError):
    """The path could not be continued; ``record`` is the last converged state."""

    def __init__(self, message: str, record: StepRecord | None) -> None:
        super().__init__(message)
        self.record = record


class Continuation:
    """Follow equilibria of ``solid`` from ``settings.mu_start`` to ``settings.mu_end``.

    ``on_state(record, solid)`` is called after every converged state that lies on the path
    (also after a branch switch), ``on_critical(point, modes)`` for every critical point.
    ``length_scale`` (mm) sets the size of the branch-switching perturbation.
    """

    def __init__(
        self,
        solid: SwellingSolid,
        minimiser: EnergyMinimiser,
        settings: ContinuationSettings,
        length_scale: float,
        on_state: Callable[[StepRecord, SwellingSolid], None] | None = None,
        on_critical: Callable[[CriticalPoint, list[PETSc.Vec]], None] | None = None,
        eigenvalue_count: int = 2,
        switch_directions: Callable[[list[PETSc.Vec]], list[PETSc.Vec]] | None = None,
    ) -> None:
        self.solid = solid
        self.minimiser = minimiser
        self.settings = settings
        self.length_scale = length_scale
        self.analysis = TangentAnalysis(minimiser, solid.load_derivative_energy())
        self.on_state = on_state or (lambda record, solid: None)
        self.on_critical = on_critical or (lambda point, modes: None)
        self.eigenvalue_count = eigenvalue_count
        self.switch_directions = switch_directions or _mode_sum_both_signs
        self.records: list[StepRecord] = []
        self.critical_points: list[CriticalPoint] = []
        self.total_iterations = 0
        self._last_eigenvalues = np.array([])  # solver units, set by _lowest_eigenvalue

    # -- helpers ---------------------------------------------------------------------------
    @property
    def u(self) -> PETSc.Vec:
        return self.solid.u.x.petsc_vec

    def _set_state(self, mu: float, x: PETSc.Vec) -> None:
        self.solid.load = mu
        x.copy(self.u)
        self.solid.u.x.scatter_forward()

    def _predict(self, mu: float, start: PETSc.Vec, direction: PETSc.Vec | None,
                 mu_from: float) -> None:
        self._set_state(mu, start)
        if direction is not None:
            self.u.axpy(mu - mu_from, direction)
            self.solid.u.x.scatter_forward()

    def _solve_at(self, mu: float, start: PETSc.Vec, direction: PETSc.Vec | None,
                  mu_from: float) -> SolveResult:
        """Predict from (mu_from, start) along ``direction`` and correct at ``mu``."""
        self._predict(mu, start, direction, mu_from)
        result = self.minimiser.solve()
        self.total_iterations += result.iterations
        return result

    def _eigenvalues_nearest_zero(self, count: int) -> np.ndarray:
        """The ``count`` eigenvalues nearest zero (solver units, ascending) of the tangent as
        last updated: subspace iteration on its factorisation, SLEPc if that does not
        settle."""
        values = self.analysis.eigenvalues_nearest_zero(count)
        if values is None:
            modes = self.analysis.modes_nearest_zero(count)
            for v in modes.vectors:
                v.destroy()
            values = modes.eigenvalues
        return values

    def _lowest_eigenvalue(self, negative: int) -> float:
        """Lowest of the eigenvalues nearest zero: asks for all ``negative`` ones (the
        inertia's count) and the smallest positive one, which a critical point's bracket
        needs, and for more while positive ones nearer zero hide negative ones (up to
        ``negative`` + 7); NaN if the negative ones are still not all found."""
        count = negative + 1
        values = self._eigenvalues_nearest_zero(count)
        while np.count_nonzero(values < 0) < negative and count < negative + 7:
            count += 2
            values = self._eigenvalues_nearest_zero(count)
        self._last_eigenvalues = values
        if not len(values) or np.count_nonzero(values < 0) < negative:
            return float("nan")
        return float(values.min()) * self.solid.stress_scale

    def _record(self, step: int, mu: float, dmu: float, result: SolveResult,
                inertia: Inertia, kind: str) -> StepRecord:
        lowest = (self._lowest_eigenvalue(inertia.negative) if self.settings.check_stability
                  else float("nan"))
        return StepRecord(
            step=step, mu=mu, dmu=dmu, iterations=result.iterations,
            energy=self.minimiser.assemble_energy() * self.solid.stress_scale,
            negative_eigenvalues=inertia.negative, lowest_eigenvalue=lowest, kind=kind,
        )

    def _inertia(self) -> Inertia:
        """Factorise the tangent at the current state (the predictor needs it) and count."""
        self.analysis.update()
        return self.analysis.inertia() if self.settings.check_stability else Inertia(0, 0, 0)

    # -- the path --------------------------------------------------------------------------
    def run(self) -> list[StepRecord]:
        s = self.settings
        sign = 1.0 if s.mu_end > s.mu_start else -1.0
        mu = s.mu_start
        self.solid.load = mu
        load = self.analysis.load_vector()
        self.minimiser.snes.setTolerances(atol=s.mu_tolerance * load.norm())
        load.destroy()
        result = self._solve_at(mu, self.u.copy(), None, mu)
        if not result.converged:
            raise ContinuationError(
                f"step 0: no equilibrium at mu = {mu:.6g} ({result.reason} after "
                f"{result.iterations} Newton iterations)", None)
        inertia = self._inertia()
        record = self._record(0, mu, 0.0, result, inertia, "step")
        self._accept(record)
        h = s.step
        step = 0
        while sign * (s.mu_end - mu) > 1e-14 * max(1.0, abs(mu)):
            step += 1
            x_old = self.u.copy()
            direction = self.analysis.tangent_direction()
            mu_try = mu + sign * min(h, abs(s.mu_end - mu))
            result = self._solve_at(mu_try, x_old, direction, mu)
            if not result.converged:
                h *= 0.5
                self._set_state(mu, x_old)
                self._inertia()
                x_old.destroy()
                direction.destroy()
                if h < s.min_step:
                    raise ContinuationError(
                        f"step {step}: Newton failed at mu = {mu_try:.8g} ({result.reason}, "
                        f"{result.iterations} iterations) and the step fell below min_step = "
                        f"{s.min_step:g}; last converged state at mu = {mu:.8g}",
                        self.records[-1])
                step -= 1
                continue
            new_inertia = self._inertia()
            if s.check_stability and new_inertia.negative != inertia.negative:
                mu, inertia = self._critical_point(step, mu, x_old, direction, mu_try,
                                                   inertia, new_inertia)
            else:
                record = self._record(step, mu_try, mu_try - mu, result, new_inertia, "step")
                self._accept(record)
                mu, inertia = mu_try, new_inertia
            if result.iterations <= s.easy_iterations:
                h = min(h * s.grow, s.max_step)
            x_old.destroy()
            direction.destroy()
        return self.records

    def _accept(self, record: StepRecord) -> None:
        self.records.append(record)
        self.on_state(record, self.solid)

    def _critical_point(self, step: int, mu_lo: float, x_lo: PETSc.Vec,
                        direction: PETSc.Vec, mu_hi: float, inertia_lo: Inertia,
                        inertia_hi: Inertia) -> tuple[float, Inertia]:
        """Shrink [mu_lo, mu_hi] on the inertia to ``bisection_tol`` (trial points from the
        eigenvalue nearest zero, see :meth:`_trial_point`) and classify the critical point;
        then switch branch a little past it (see ``switch_offset``), where the branches have
        separated but not by much. Returns the state the path continues from."""
        s = self.settings
        # The step's start and its tangent stay for predicting the switching state: near
        # mu_c the tangent is ill-conditioned (K is nearly singular along the mode).
        mu_start, x_start, direction_start = mu_lo, x_lo, direction
        x_lo = x_lo.copy()
        x_hi = self.u.copy()
        mu_end, x_end, inertia_end = mu_hi, self.u.copy(), inertia_hi
        direction = direction.copy()
        # The crossing eigenvalue: the one nearest zero, positive on the side with fewer
        # negative eigenvalues, negative on the other.
        sign_lo = 1.0 if inertia_hi.negative > inertia_lo.negative else -1.0
        f_lo = nearest_of_sign(self._last_eigenvalues, sign_lo)
        f_hi = self._nearest_eigenvalue(-sign_lo)
        kept = 0  # +1/−1: how often in a row the lo/hi end was kept (Illinois rule)
        while abs(mu_hi - mu_lo) > s.bisection_tol:
            mu_mid = self._trial_point(mu_lo, f_lo, mu_hi, f_hi)
            result = self._solve_at(mu_mid, x_lo, direction, mu_lo)
            if not result.converged:
                break  # keep the bracket we have; say so in the record
            mid = self._inertia()
            on_lo_side = mid.negative == inertia_lo.negative
            f_mid = self._nearest_eigenvalue(sign_lo if on_lo_side else -sign_lo)
            if on_lo_side:
                mu_lo, f_lo = mu_mid, f_mid
                self.u.copy(x_lo)
                direction.destroy()
                direction = self.analysis.tangent_direction()
                kept = min(kept, 0) - 1
                if kept <= -2:
                    f_hi *= 0.5
            else:
                mu_hi, inertia_hi, f_hi = mu_mid, mid, f_mid
                self.u.copy(x_hi)
                kept = max(kept, 0) + 1
                if kept >= 2:
                    f_lo *= 0.5
        # Modes at the unstable end of the bracket.
        self._set_state(mu_hi, x_hi)
        self.analysis.update()
        change = abs(inertia_hi.negative - inertia_lo.negative)
        modes = self.analysis.modes_nearest_zero(max(change, self.eigenvalue_count))
        critical = modes.vectors[:change]
        alignment = [self.analysis.load_alignment(v) for v in critical]
        kind = "bifurcation" if max(alignment, default=1.0) < 1e-3 else "limit point"
        point = CriticalPoint(
            mu_c=0.5 * (mu_lo + mu_hi), bracket=(mu_lo, mu_hi), found_by="inertia change",
            kind=kind, multiplicity=change,
            eigenvalues=[float(v) * self.solid.stress_scale for v in modes.eigenvalues[:change]],
            load_alignment=alignment,
        )
        bracket_end = SolveResult(True, "bisection", 0)
        self.critical_points.append(point)
        self.on_critical(point, critical)
        self._accept(self._record(step, mu_hi, mu_hi - mu_lo, bracket_end, inertia_hi,
                                  "bisection"))
        inertia, mu_next = inertia_end, mu_end
        kind, iterations = "step", 0
        if s.switch_branch and inertia_end.negative > inertia_lo.negative:
            mu_s, x_s, inertia_s = self._switching_state(point.mu_c, mu_start, x_start,
                                                         direction_start, mu_end, x_end,
                                                         inertia_end)
            switched, note, inertia_new = self._switch_branch(mu_s, x_s, critical, inertia_lo)
            point.switched, point.switch_note = switched, f"at mu = {mu_s:.8g}: {note}"
            if switched:
                inertia, kind, iterations = inertia_new, "switch", self._last_switch_its
                mu_next = mu_s
            if x_s is not x_end:
                x_s.destroy()
        if kind == "step":  # stay on the path through the critical point
            self._set_state(mu_end, x_end)
            self.analysis.update()
        self._accept(self._record(step, mu_next, mu_next - mu_hi,
                                  SolveResult(True, kind, iterations), inertia, kind))
        for v in modes.vectors:
            v.destroy()
        for v in (x_lo, x_hi, x_end, direction):
            v.destroy()
        return mu_next, inertia

    def _trial_point(self, mu_lo: float, f_lo: float, mu_hi: float, f_hi: float) -> float:
        """Next trial mu inside the bracket: where the eigenvalue nearest zero, linear between
        the ends (values f_lo, f_hi), changes sign, kept ``bisection_tol``/2 inside the
        bracket so that a good guess closes it at the next trial; the midpoint when the end
        values do not change sign. The inertia at the trial, not this guess, decides which
        end moves, so a poor guess costs a trial and never the bracket."""
        if not (np.isfinite(f_lo) and np.isfinite(f_hi)) or f_lo * f_hi >= 0:
            return 0.5 * (mu_lo + mu_hi)
        guess = mu_lo + f_lo / (f_lo - f_hi) * (mu_hi - mu_lo)
        lo, hi = sorted((mu_lo, mu_hi))
        margin = 0.5 * self.settings.bisection_tol
        return min(max(guess, lo + margin), hi - margin)

    def _nearest_eigenvalue(self, sign: float) -> float:
        """Estimate of the tangent's (as last updated) eigenvalue of that sign nearest zero."""
        if not self.settings.check_stability:
            return float("nan")
        return self.analysis.nearest_zero_estimate(sign)

    def _switching_state(self, mu_c: float, mu_from: float, x_from: PETSc.Vec,
                         direction: PETSc.Vec, mu_end: float, x_end: PETSc.Vec,
                         inertia_end: Inertia) -> tuple[float, PETSc.Vec, Inertia]:
        """The state on the unstable path at mu_c + switch_offset·(mu_c − mu_start), predicted
        from (mu_from, x_from) along ``direction``; the step's end if that comes first or the
        solve fails."""
        s = self.settings
        mu_s = mu_c + s.switch_offset * (mu_c - s.mu_start)
        if (mu_s - mu_end) * (mu_end - mu_c) >= 0:  # mu_s at or beyond the step's end
            return mu_end, x_end, inertia_end
        result = self._solve_at(mu_s, x_from, direction, mu_from)
        if not result.converged:
            return mu_end, x_end, inertia_end
        return mu_s, self.u.copy(), self._inertia()

    def _switch_branch(self, mu: float, x_unstable: PETSc.Vec, modes: list[PETSc.Vec],
                       target: Inertia) -> tuple[bool, str, Inertia]:
        """Push the unstable state off the branch and descend to a stable one.

        The pushes are ``switch_directions(modes)``, called with the unstable state set
        (default: the sum of the critical modes, then its negative), each scaled to
        max |δu| = perturbation·length_scale·2^k, k = 0, 1, ... in that order (skipping
        those where the energy is not finite, e.g. J ≤ 1 in the gel). From each start
        :func:`~hydrofold.solver.descent.descend` minimises Π (Newton on K + σM, σ raised
        until positive definite, with a line search on Π: it cannot return to the saddle
        the way plain Newton mostly does); the first start that ends converged with the
        stable side's inertia wins."""
        s = self.settings
        self._set_state(mu, x_unstable)
        directions = self.switch_directions(modes)
        peaks = [d.norm(PETSc.NormType.INFINITY) for d in directions]
        base = s.perturbation * self.length_scale
        starts = [(i, base * 2.0**k) for k in range(s.max_switch_attempts)
                  for i in range(len(directions))]
        self.analysis.update()
        lowest = self._eigenvalues_nearest_zero(target.negative + 1)
        sigma = 2.0 * abs(min(float(lowest.min()), 0.0))
        attempts = []
        self._last_switch_its = 0
        switched, inertia = False, target
        for i, amplitude in starts:
            self._set_state(mu, x_unstable)
            self.u.axpy(amplitude / peaks[i], directions[i])
            self.solid.u.x.scatter_forward()
            label = f"push {i + 1} × {amplitude:.3g} mm"
            if not np.isfinite(self.minimiser.assemble_energy()):
                attempts.append(f"{label}: energy not finite")
                continue
            result = descend(self.minimiser, self.analysis, sigma,
                             DescentSettings(max_iterations=s.switch_iterations))
            self.total_iterations += result.iterations
            if not result.converged:
                attempts.append(f"{label}: {result.reason} after {result.iterations}")
                continue
            inertia = self._inertia()
            attempts.append(f"{label}: {inertia.negative} negative after {result.iterations}")
            if inertia.negative == target.negative:
                self._last_switch_its = result.iterations
                switched = True
                break
        for d in directions:
            d.destroy()
        return switched, "; ".join(attempts), inertia if switched else target

    def destroy(self) -> None:
        self.analysis.destroy()


def _mode_sum_both_signs(modes: list[PETSc.Vec]) -> list[PETSc.Vec]:
    """The default switching pushes: the sum of the critical modes and its negative."""
    combined = modes[0].copy()
    for v in modes[1:]:
        combined.axpy(1.0, v)
    negative = combined.copy()
    negative.scale(-1.0)
    return [combined, negative]
