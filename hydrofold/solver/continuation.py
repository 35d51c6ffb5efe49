"""Continuation in a load parameter with stability detection and branch switching.

The one stepping loop of hydrofold: every load path (a gel scene in mu, a PEGDA plate in its
eigenstretch, a strip or a water-driven plate blended between two eigenstretch fields) is
followed by :class:`Continuation`. The load is any object with a ``load`` attribute (get/set,
a float) and ``load_derivative_energy()`` (the UFL form of ∂(Π/S)/∂load): a
:class:`~hydrofold.model.SwellingSolid` itself (mu of its gels, or its uniform λs) or a
:class:`~hydrofold.loads.StretchBlend`.

Each step: a predictor (the tangent du/dload = −K⁻¹ ∂R/∂load with K factorised at the last
converged state, optionally bent through the one or two states before it, or the secant
through the last two states), the SNES corrector, then
(optionally) the inertia of the new tangent. The step grows when Newton is fast, shrinks
when it is slow and halves when it fails (:meth:`~hydrofold.solver.settings.StepControl.
next_step`); below ``min_step`` the path stops, the last converged state kept and the
reason in :attr:`PathResult.failure`. When the number of negative eigenvalues changes between
two states, the critical load is bracketed on the inertia (trial points by regula falsi on
the crossing eigenvalue, see ``_trial_point``), its modes are computed and classified, and
(optionally) the solution is switched onto a stable branch (:mod:`hydrofold.solver.switching`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import dolfinx
import numpy as np
import ufl
from petsc4py import PETSc

from hydrofold.model import SwellingSolid
from hydrofold.solver.descent import DescentSettings, descend
from hydrofold.solver.settings import (
    ContinuationSettings,
    CriticalPoint,
    PathFailure,
    PathResult,
    StepRecord,
)
from hydrofold.solver.snes import EnergyMinimiser, LoadFailure, SolveResult
from hydrofold.solver.stability import Inertia, TangentAnalysis, nearest_of_sign
from hydrofold.solver.switching import mode_sum_both_signs, switch_branch
from hydrofold.timing import TIMINGS

#: Newton iterations the check for a subcritical bifurcation (:meth:`Continuation._snapped`)
#: allows its solve before the critical point.
SNAP_CHECK_ITERATIONS = 10


class LoadParameter(Protocol):
    """What the path steps: a scalar ``load`` and the form of ∂(Π/S)/∂load."""

    load: float

    def load_derivative_energy(self) -> ufl.Form: ...


class ContinuationError(RuntimeError):
    """A path that stopped short, raised by callers that cannot go on without its end;
    ``failure`` says why and where."""

    def __init__(self, failure: PathFailure) -> None:
        super().__init__(failure.reason)
        self.failure = failure


class StopPath(Exception):
    """Raised by an ``on_state`` callback to end the path at the state it was just given:
    :meth:`Continuation.run` returns, the solid at that state, with the exception's message
    as :attr:`PathResult.stopped` (and no failure)."""


@dataclass
class PathCursor:
    """Where the path stands between two steps: the next step's number, the load and
    inertia of the current state (the last record's), the step size, and what else the
    steps ahead read: the loads of the predictor's earlier states on the branch (newest
    first), the load of the last jump's start, the Newton solver's absolute tolerance.
    With the current state's ``u`` and the records so far, :meth:`Continuation.run` goes
    on from here as if it had never stopped."""

    step: int
    load: float
    h: float
    inertia: Inertia
    records: int
    earlier_loads: list[float]
    jump_tried_at: float | None
    atol: float


@dataclass
class Resume:
    """What :meth:`Continuation.run` resumes from: a :class:`PathCursor`, the records and
    critical points up to it, the predictor's earlier states (one per cursor's
    ``earlier_loads``; the path takes them over; the caller sets ``u`` to the current state)
    and the iteration counts so far."""

    cursor: PathCursor
    records: list[StepRecord]
    critical_points: list[CriticalPoint]
    earlier: list[PETSc.Vec]
    iterations: tuple[int, int, int] = (0, 0, 0)  # all, Newton, chord


#: How many earlier states of the branch each predictor uses (the secant's direction, the
#: quadratic's and the cubic's bends).
EARLIER_STATES = {"tangent": 0, "quadratic": 1, "cubic": 2, "secant": 1, "none": 0}


class _StepFailed(Exception):
    """Internal: the path cannot go on (becomes :attr:`PathResult.failure`)."""

    def __init__(self, reason: str, step: int) -> None:
        super().__init__(reason)
        self.step = step


class Continuation:
    """Follow equilibria of ``solid`` from ``settings.load_start`` to ``settings.load_end``.

    ``load``: what is stepped (default: the solid's own ``load``, see the module docstring).
    ``on_state(record, solid)`` is called after every converged state that lies on the path
    (also after a branch switch; it may raise :class:`StopPath` to end the path there),
    ``on_critical(point, modes)`` for every critical point.
    ``length_scale`` (mm) sets the size of the branch-switching perturbation;
    ``switch_directions(modes)`` gives the pushes (default: the sum of the modes, ± it).
    ``rigid_motions()``: the rigid motions the supports hold at points only, in the current
    configuration (``Problem.rigid_motions``; see :mod:`hydrofold.solver.stability`).
    :meth:`run` may be called again (e.g. after the load's target moved).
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
        load: LoadParameter | None = None,
        on_cursor: Callable[[PathCursor, Continuation], None] | None = None,
        rigid_motions: Callable[[], list[dolfinx.fem.Function]] | None = None,
    ) -> None:
        self.solid = solid
        self.minimiser = minimiser
        self.settings = settings
        self.length_scale = length_scale
        self.parameter: LoadParameter = load if load is not None else solid
        self.analysis = TangentAnalysis(minimiser, self.parameter.load_derivative_energy(),
                                        rigid_motions=rigid_motions)
        self.on_state = on_state or (lambda record, solid: None)
        self.on_critical = on_critical or (lambda point, modes: None)
        self.eigenvalue_count = eigenvalue_count
        self.switch_directions = switch_directions or mode_sum_both_signs
        self.on_cursor = on_cursor or (lambda cursor, path: None)
        self.result = PathResult()
        self._last_eigenvalues = np.array([])  # solver units, set by _lowest_eigenvalue
        #: The predictor's earlier states on the branch, newest first: (load, u), as many as
        #: it uses (:data:`EARLIER_STATES`).
        self._earlier: list[tuple[float, PETSc.Vec]] = []
        self._jump_tried_at: float | None = None  # load of the last state a jump started from

    # -- helpers ---------------------------------------------------------------------------
    @property
    def u(self) -> PETSc.Vec:
        return self.solid.u.x.petsc_vec

    @property
    def records(self) -> list[StepRecord]:
        return self.result.records

    @property
    def critical_points(self) -> list[CriticalPoint]:
        return self.result.critical_points

    @property
    def total_iterations(self) -> int:
        return self.result.iterations

    def _set_state(self, load: float, x: PETSc.Vec) -> None:
        self.parameter.load = load
        x.copy(self.u)
        self.solid.u.x.scatter_forward()

    def _predict(self, load: float, start: PETSc.Vec, direction: PETSc.Vec | None,
                 load_from: float, bend: bool = False) -> None:
        """u = start + Δ·direction, Δ = load − load_from; with ``bend`` (and the
        ``quadratic`` or ``cubic`` predictor) that tangent bent through the earlier states
        on the branch instead (:meth:`_bent_prediction`, through one, or one and then two),
        whichever prediction has the smallest residual (a residual assembly each, a
        hundredth of a Newton iteration's cost)."""
        self._set_state(load, start)
        delta = load - load_from
        if direction is not None:
            self.u.axpy(delta, direction)
        self.solid.u.x.scatter_forward()
        earlier = self._earlier  # as many as the predictor uses (_remember_from)
        if not (bend and direction is not None and earlier
                and self.settings.predictor in ("quadratic", "cubic")):
            return
        straight = self.u.copy()
        candidates = [straight] + [
            self._bent_prediction(straight, start, direction, load_from, delta, earlier[:n])
            for n in range(1, len(earlier) + 1)]
        residual = straight.duplicate()
        norms = []
        for candidate in candidates:
            self.minimiser.residual(candidate, residual)
            norms.append(residual.norm())
        self.minimiser.set_u(candidates[int(np.argmin(norms))])
        for v in (*candidates, residual):
            v.destroy()

    @staticmethod
    def _bent_prediction(straight: PETSc.Vec, start: PETSc.Vec, direction: PETSc.Vec,
                         load_from: float, delta: float,
                         earlier: list[tuple[float, PETSc.Vec]]) -> PETSc.Vec:
        """The prediction at Δ of the polynomial u(Δ) = start + Δ·direction + Δ²·(…) of the
        lowest degree that passes through the ``earlier`` states (load, u): with one, the
        quadratic; with two, the cubic. ``straight`` is start + Δ·direction. It is
        straight + Σⱼ Lⱼ(Δ) rⱼ, rⱼ = uⱼ − start − bⱼ·direction, bⱼ = loadⱼ − load_from, with
        the weights Lⱼ(Δ) = (Δ/bⱼ)² Πᵢ≠ⱼ (Δ − bᵢ)/(bⱼ − bᵢ) (zero value and slope at Δ = 0,
        one at bⱼ, zero at the other bᵢ). Along a fold the plate rotates: a straight tangent
        stretches its mid-surface (a point moves along the circle's tangent instead of its
        arc), which the bend takes out."""
        offsets = [load - load_from for load, _ in earlier]
        bent = straight.copy()
        for j, (b_j, (_, x_j)) in enumerate(zip(offsets, earlier)):
            weight = (delta / b_j) ** 2 * math.prod(
                (delta - b_i) / (b_j - b_i) for i, b_i in enumerate(offsets) if i != j)
            bent.axpy(weight, x_j)
            bent.axpy(-weight, start)
            bent.axpy(-weight * b_j, direction)
        return bent

    def _solve_at(self, load: float, start: PETSc.Vec, direction: PETSc.Vec | None,
                  load_from: float, bend: bool = False) -> SolveResult:
        """Predict from (load_from, start) along ``direction`` (bent with ``bend``, see
        :meth:`_predict`) and correct at ``load``: by Newton-chord on the last factorised
        tangent when the settings ask for it and there is one (a tangent prediction), by
        Newton if that does not converge."""
        s = self.settings
        try:
            self._predict(load, start, direction, load_from, bend)
        except LoadFailure as err:
            return SolveResult(False, str(err), 0)
        chord = None
        if s.corrector == "chord" and s.predictor != "secant" and direction is not None:
            chord = self.minimiser.solve_chord(s.chord_iterations)
            self.result.iterations += chord.iterations
            self.result.chord_iterations += chord.iterations
            if chord.converged:
                return chord
        result = self.minimiser.solve()
        self._count(result)
        if chord is not None:
            result.iterations += chord.iterations
            result.chord_iterations += chord.iterations
            result.reason = f"{chord.reason}, then {result.reason}"
        return result

    def _count(self, result: SolveResult) -> None:
        """Add a Newton solve's iterations (with its chord ones) to the path's."""
        self.result.iterations += result.iterations
        self.result.newton_iterations += result.newton_iterations
        self.result.chord_iterations += result.chord_iterations

    def _direction(self, load: float) -> PETSc.Vec | None:
        """The predictor's du/dload at the current state (at ``load``): the tangent from the
        last factorisation, or the secant from the previous state (None for the first, and
        for the ``none`` predictor)."""
        if self.settings.predictor == "none":
            return None
        if self.settings.predictor != "secant":
            return self.analysis.tangent_direction()
        if not self._earlier:
            return None
        load_prev, x_prev = self._earlier[0]
        secant = self.u.copy()
        secant.axpy(-1.0, x_prev)
        secant.scale(1.0 / (load - load_prev))
        return secant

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

    def _record(self, step: int, load: float, dload: float, result: SolveResult,
                inertia: Inertia, kind: str, energy_before: float = float("nan")
                ) -> StepRecord:
        """The current state as a row; a ``step`` with negative eigenvalues is ``unstable``."""
        lowest = (self._lowest_eigenvalue(inertia.negative) if self.settings.check_stability
                  else float("nan"))
        if kind == "step" and inertia.negative > 0:
            kind = "unstable"
        return StepRecord(
            step=step, load=load, dload=dload, iterations=result.iterations,
            energy=self._energy(), negative_eigenvalues=inertia.negative,
            lowest_eigenvalue=lowest, kind=kind, energy_before=energy_before,
        )

    def _energy(self) -> float:
        """Π of the current state (MPa·mm³)."""
        return self.minimiser.assemble_energy() * self.solid.stress_scale

    def _inertia(self) -> Inertia:
        """Factorise the tangent at the current state when the tangent predictor or the
        stability check needs it, and count its negative eigenvalues (0 unchecked)."""
        s = self.settings
        if s.check_stability or s.predictor != "secant":
            self.analysis.update()
        return self.analysis.inertia() if s.check_stability else Inertia(0, 0, 0)

    # -- the path --------------------------------------------------------------------------
    def run(self, start_converged: bool = False, resume: Resume | None = None) -> PathResult:
        """Follow the path from the current state; the solid ends at the last converged
        state (the path's end, or where it stopped: see ``failure``). ``start_converged``:
        the current state already is the equilibrium at ``load_start`` (the previous run's
        end, after a :meth:`~hydrofold.loads.StretchBlend.retarget`), so it is not solved
        again (Newton from a converged state sits at the round-off floor of its residual,
        where a relative tolerance cannot be met). ``resume``: go on from a cursor that
        ``on_cursor`` gave an earlier run (``u`` set to its state), not from the start.
        ``on_cursor(cursor, path)`` is called before every step."""
        self.result = PathResult()
        self._forget_earlier()
        try:
            if resume is None:
                self._follow(*self._start(start_converged))
            else:
                self._follow(*self._restore(resume))
        except _StepFailed as failed:
            last = self.records[-1].load if self.records else None
            self.result.failure = PathFailure(str(failed), last, failed.step)
        except StopPath as stop:
            self.result.stopped = str(stop)
        return self.result

    @property
    def earlier_states(self) -> list[PETSc.Vec]:
        """The predictor's earlier states (at the cursor's ``earlier_loads``)."""
        return [x for _, x in self._earlier]

    def cursor(self, step: int, load: float, h: float, inertia: Inertia) -> PathCursor:
        """The :class:`PathCursor` of the current state, before step ``step``."""
        return PathCursor(step, load, h, inertia, len(self.records),
                          [earlier_load for earlier_load, _ in self._earlier],
                          self._jump_tried_at, self.minimiser.snes.getTolerances()[1])

    def _restore(self, resume: Resume) -> tuple[int, float, float, Inertia]:
        """Set the path back to ``resume``'s cursor (``u`` already at its state)."""
        c = resume.cursor
        self.result.records = list(resume.records[:c.records])
        self.result.critical_points = list(resume.critical_points)
        self.result.iterations, self.result.newton_iterations, self.result.chord_iterations = (
            resume.iterations)
        self.parameter.load = c.load
        self.minimiser.snes.setTolerances(atol=c.atol)
        self.minimiser.enforce_tolerance = self.settings.load_tolerance is not None
        self._earlier = list(zip(c.earlier_loads, resume.earlier))  # the path's own now
        self._jump_tried_at = c.jump_tried_at
        self._inertia()  # the factorisation the next predictor and eigenvalues start from
        if self.settings.check_stability:
            self._lowest_eigenvalue(c.inertia.negative)
        return c.step, c.load, c.h, c.inertia

    def _start(self, start_converged: bool) -> tuple[int, float, float, Inertia]:
        """The equilibrium at ``load_start``, recorded; the loop's first cursor."""
        s = self.settings
        load = s.load_start
        self.parameter.load = load
        if s.load_tolerance is not None:
            reference = self.analysis.load_vector()
            self.minimiser.snes.setTolerances(atol=s.load_tolerance * reference.norm())
            self.minimiser.enforce_tolerance = True
            reference.destroy()
        with TIMINGS.phase("start"):
            if start_converged:
                result = SolveResult(True, "start converged", 0)
            else:
                result = self._solve_at(load, self.u.copy(), None, load)
            if not result.converged:
                raise _StepFailed(f"step 0: no equilibrium at {s.load_name} = {load:.6g} "
                                  f"({result.reason} after {result.iterations} Newton "
                                  "iterations)", 0)
            inertia = self._inertia()
        self._accept(self._record(0, load, 0.0, result, inertia, "step"))
        return 1, load, s.step, inertia

    def _follow(self, step: int, load: float, h: float, inertia: Inertia) -> None:
        """The steps from the current state (at ``load``, ``inertia``), the next one numbered
        ``step``, of size ``h``, to the path's end."""
        s = self.settings
        sign = 1.0 if s.load_end > s.load_start else -1.0
        step -= 1
        while sign * (s.load_end - load) > 1e-14 * max(1.0, abs(load)):
            step += 1
            self.on_cursor(self.cursor(step, load, h, inertia), self)
            x_old = self.u.copy()
            direction = self._direction(load)
            load_try = load + sign * min(h, abs(s.load_end - load))
            with TIMINGS.phase("steps") as phase:
                result = self._solve_at(load_try, x_old, direction, load, bend=True)
                if not result.converged:
                    phase.name = "failed steps"
                    self._set_state(load, x_old)
                    self._inertia()
            if not result.converged:
                h *= 0.5
                if direction is not None:
                    direction.destroy()
                near_fold = self._near_fold(load)
                branch_end = self._branch_end_ahead(load, load_try)
                if h < s.min_step or near_fold or branch_end is not None:
                    if h < s.min_step:
                        why = f"and the step fell below min_step = {s.min_step:g}"
                    elif branch_end is not None:
                        why = (f"within twice its step of {s.load_name} = {branch_end:.8g}, "
                               "where the lowest eigenvalue, falling linearly, reaches zero")
                    else:
                        why = "next to a fold (lowest eigenvalue below 5 % of the branch's largest)"
                    failure = (f"step {step}: Newton failed at {s.load_name} = {load_try:.8g} "
                               f"({result.reason}, {result.iterations} iterations) {why}")
                    with TIMINGS.phase("jumps"):
                        jumped = self._jump_past_fold(step, load, x_old, sign, failure,
                                                      may_wait=h >= s.min_step,
                                                      load_c=branch_end)
                    if jumped is not None:
                        x_old.destroy()
                        load, inertia = jumped
                        h = s.step
                        self._forget_earlier()
                        continue
                    if h < s.min_step:
                        x_old.destroy()
                        raise _StepFailed(f"{failure}; last converged state at "
                                          f"{s.load_name} = {load:.8g}", step)
                x_old.destroy()
                step -= 1
                continue
            with TIMINGS.phase("steps"):
                new_inertia = self._inertia()
            if s.check_stability and new_inertia.negative != inertia.negative:
                with TIMINGS.phase("critical points"):
                    load, inertia = self._critical_point(step, load, x_old, direction,
                                                         load_try, inertia, new_inertia)
                self._forget_earlier()  # no secant across a critical point
            else:
                self._remember_from(load, x_old)
                self._accept(self._record(step, load_try, load_try - load, result,
                                          new_inertia, "step"))
                load, inertia = load_try, new_inertia
            h = s.next_step(h, result.iterations, result.chord_iterations,
                            result.reason.startswith("chord CONVERGED"))
            x_old.destroy()
            if direction is not None:
                direction.destroy()

    def _remember_from(self, load: float, x: PETSc.Vec) -> None:
        """(load, x), the state a step started from, becomes the predictor's newest earlier
        state; the oldest beyond what it uses is dropped."""
        self._earlier.insert(0, (load, x.copy()))
        for _, old in self._earlier[EARLIER_STATES[self.settings.predictor]:]:
            old.destroy()
        del self._earlier[EARLIER_STATES[self.settings.predictor]:]

    def _forget_earlier(self) -> None:
        """Drop the predictor's earlier states (a new branch starts)."""
        for _, x in self._earlier:
            x.destroy()
        self._earlier.clear()

    def _accept(self, record: StepRecord) -> None:
        self.records.append(record)
        self.on_state(record, self.solid)

    def _critical_point(self, step: int, load_lo: float, x_lo: PETSc.Vec,
                        direction: PETSc.Vec, load_hi: float, inertia_lo: Inertia,
                        inertia_hi: Inertia) -> tuple[float, Inertia]:
        """Shrink [load_lo, load_hi] on the inertia to ``bisection_tol`` (trial points from
        the eigenvalue nearest zero, see :meth:`_trial_point`) and classify the critical
        point; then switch branch a little past it (see ``switch_offset``), where the branches
        have separated but not by much. Returns the state the path continues from."""
        s = self.settings
        # The step's start and its tangent stay for predicting the switching state: near
        # load_c the tangent is ill-conditioned (K is nearly singular along the mode).
        load_start, x_start, direction_start = load_lo, x_lo, direction
        x_lo = x_lo.copy()
        x_hi = self.u.copy()
        load_end, x_end, inertia_end = load_hi, self.u.copy(), inertia_hi
        direction = direction.copy() if direction is not None else None
        # The crossing eigenvalue: the one nearest zero, positive on the side with fewer
        # negative eigenvalues, negative on the other.
        sign_lo = 1.0 if inertia_hi.negative > inertia_lo.negative else -1.0
        f_lo = nearest_of_sign(self._last_eigenvalues, sign_lo)
        f_hi = self._nearest_eigenvalue(-sign_lo)
        kept = 0  # +1/−1: how often in a row the lo/hi end was kept (Illinois rule)
        while abs(load_hi - load_lo) > s.bisection_tol:
            load_mid = self._trial_point(load_lo, f_lo, load_hi, f_hi)
            result = self._solve_at(load_mid, x_lo, direction, load_lo)
            for _ in range(s.bisection_retries):
                if result.converged:
                    break
                # Past the critical point, where the tangent is nearly singular along the
                # mode, Newton can stagnate (the plate of corner-holes-2-adjacent-ci 2.7e-5
                # past it, while 2.5e-7 past it converged): a trial nearer the known side.
                load_mid = 0.5 * (load_lo + load_mid)
                result = self._solve_at(load_mid, x_lo, direction, load_lo)
            if not result.converged:
                break  # keep the bracket we have
            mid = self._inertia()
            on_lo_side = mid.negative == inertia_lo.negative
            f_mid = self._nearest_eigenvalue(sign_lo if on_lo_side else -sign_lo)
            if on_lo_side:
                load_lo, f_lo = load_mid, f_mid
                self.u.copy(x_lo)
                if direction is not None:
                    direction.destroy()
                direction = self._direction(load_lo)
                kept = min(kept, 0) - 1
                if kept <= -2:
                    f_hi *= 0.5
            else:
                load_hi, inertia_hi, f_hi = load_mid, mid, f_mid
                self.u.copy(x_hi)
                kept = max(kept, 0) + 1
                if kept >= 2:
                    f_lo *= 0.5
        # Modes at the unstable end of the bracket.
        self._set_state(load_hi, x_hi)
        self.analysis.update()
        change = abs(inertia_hi.negative - inertia_lo.negative)
        modes = self.analysis.modes_nearest_zero(max(change, self.eigenvalue_count))
        critical = modes.vectors[:change]
        alignment = [self.analysis.load_alignment(v) for v in critical]
        kind = "bifurcation" if max(alignment, default=1.0) < 1e-3 else "limit point"
        point = CriticalPoint(
            load_c=0.5 * (load_lo + load_hi), bracket=(load_lo, load_hi),
            found_by="inertia change", kind=kind, multiplicity=change,
            eigenvalues=[float(v) * self.solid.stress_scale for v in modes.eigenvalues[:change]],
            load_alignment=alignment,
        )
        self.critical_points.append(point)
        self.on_critical(point, critical)
        self._set_state(load_lo, x_lo)  # the bracket's end on the path's side
        self._inertia()
        self._accept(self._record(step, load_lo, load_lo - load_start,
                                  SolveResult(True, "bisection", 0), inertia_lo, "bisection"))
        inertia, load_next = inertia_end, load_end
        kind, iterations, before = "step", 0, float("nan")
        try:
            if s.switch_branch and inertia_end.negative > inertia_lo.negative:
                with TIMINGS.phase("switches"):
                    load_s, x_s, _ = self._switching_state(point.load_c, load_start, x_start,
                                                           direction_start, load_end, x_end,
                                                           inertia_end)
                    self._set_state(load_s, x_s)
                    before = self._energy()
                    outcome = self._switch(load_s, x_s, critical, inertia_lo,
                                           continue_iterations=s.jump_iterations if s.jump
                                           else 0)
                    kind_s = "jump" if outcome.continued else "switch"
                    if not outcome.switched and s.jump and not outcome.continued:
                        # No stable branch next to the unstable one (a subcritical bifurcation):
                        # descend further, from the largest push, to where the plate snaps to.
                        largest = s.perturbation * 2.0 ** (s.max_switch_attempts - 1)
                        tried = outcome.note
                        outcome = self._switch(load_s, x_s, critical, inertia_lo, largest, 1,
                                               s.jump_iterations)
                        outcome.note = f"{tried}; then a jump: {outcome.note}"
                        kind_s = "jump"
                    point.switched = outcome.switched
                    point.switch_note = f"at {s.load_name} = {load_s:.8g}: {outcome.note}"
                    if x_s is not x_end:
                        x_s.destroy()
                    if not outcome.switched:
                        raise _StepFailed(
                            f"step {step}: no stable state found past the {point.kind} at "
                            f"{s.load_name} = {point.load_c:.8g} ({point.switch_note}); last "
                            f"stable state at {s.load_name} = {load_lo:.8g}", step)
                    if kind_s == "switch" and self._snapped(point.load_c, load_s, x_lo):
                        kind_s = "jump"
                        point.switch_note += ("; the new branch exists before the critical "
                                              "point: a jump")
                    inertia, kind, iterations = outcome.inertia, kind_s, outcome.iterations
                    load_next = load_s
            if kind == "step":  # stay on the path through the critical point
                self._set_state(load_end, x_end)
                self.analysis.update()
            self._accept(self._record(step, load_next, load_next - load_lo,
                                      SolveResult(True, kind, iterations), inertia, kind,
                                      before))
        finally:
            for v in modes.vectors:
                v.destroy()
            for v in (x_lo, x_hi, x_end, direction):
                if v is not None:
                    v.destroy()
        return load_next, inertia

    def _snapped(self, load_c: float, load_s: float, x_path: PETSc.Vec) -> bool:
        """Whether the stable state the switch found at ``load_s`` lies on a branch that also
        exists as far before the critical point ``load_c`` (a subcritical bifurcation: the
        plate snaps, with hysteresis) rather than one born there (supercritical): Newton at
        load_c − (load_s − load_c) from it converges within :data:`SNAP_CHECK_ITERATIONS`
        and stays at least half as far from ``x_path`` (the path's state at the critical
        point). A branch that goes on converges in a few iterations from a state that close;
        a supercritical one's state has no neighbour there and Newton walks back to the path
        (25 iterations on the square, 2026-12-17), which the cap cuts short. The state is
        restored afterwards."""
        converged, back, away = self._solve_back(load_c - (load_s - load_c), x_path)
        return converged and back > 0.5 * away

    def _same_branch(self, load: float, x: PETSc.Vec) -> bool:
        """Whether the state a jump's descent found (the current one) lies on the branch of
        ``x`` (the state at ``load`` it started from) rather than a distant one: Newton at
        ``load`` from it, within :data:`SNAP_CHECK_ITERATIONS`, comes back to within a tenth
        of its distance from ``x``. (A descent started just before a fold, where the branch
        still goes on, ends on it a little further along: that is a step, not a snap.) The
        state is restored afterwards."""
        converged, back, away = self._solve_back(load, x)
        return converged and back <= 0.1 * away

    def _solve_back(self, load: float, reference: PETSc.Vec) -> tuple[bool, float, float]:
        """Newton at ``load`` from the current state (within :data:`SNAP_CHECK_ITERATIONS`):
        whether it converged, how far (max norm) its result and the current state lie from
        ``reference``. The current state and its factorisation are restored afterwards."""
        found = self.u.copy()
        load_found = self.parameter.load
        self._set_state(load, found)
        result = self.minimiser.solve(max_iterations=SNAP_CHECK_ITERATIONS)
        self._count(result)
        back, away = self.u.copy(), found.copy()
        back.axpy(-1.0, reference)
        away.axpy(-1.0, reference)
        distances = (back.norm(PETSc.NormType.INFINITY), away.norm(PETSc.NormType.INFINITY))
        self._set_state(load_found, found)
        self.analysis.update()
        for v in (found, back, away):
            v.destroy()
        return bool(result.converged), float(distances[0]), float(distances[1])

    def _near_fold(self, load: float) -> bool:
        """Whether the last state (at ``load``) looks like the approach to a fold: its lowest
        eigenvalue (positive) below 5 % of the largest lowest eigenvalue on its branch (the
        rows since the last critical point), and no jump tried from this state yet."""
        if not (self.settings.jump and self.settings.check_stability):
            return False
        if self._jump_tried_at == load:
            return False
        return self._close_to_end()

    def _close_to_end(self) -> bool:
        """Whether the last state's lowest eigenvalue (positive) is below 5 % of the largest
        lowest eigenvalue on its branch."""
        lowest = self.records[-1].lowest_eigenvalue
        largest = _largest_lowest_eigenvalue(self._branch_rows())
        return bool(lowest > 0 and np.isfinite(largest) and lowest < 0.05 * largest)

    def _eigenvalue_shape(self) -> str | None:
        """How the lowest eigenvalue λ of the branch's last three states falls towards zero,
        whichever fits better: "limit point" when λ² is linear in the load (next to a fold
        λ goes as the square root of the distance), "bifurcation" when λ is (the end of a
        subcritical pitchfork's side branch, see :meth:`_branch_end_ahead`). The fit is the
        ratio of the slopes over the two intervals. None unless the three λ are positive,
        falling and below half the branch's largest lowest eigenvalue (a larger one may
        belong to another mode than the one that vanishes)."""
        rows = self._branch_rows()
        largest = _largest_lowest_eigenvalue(rows)
        branch = [r for r in rows if r.kind == "step"][:3]
        loads = np.array([r.load for r in branch])
        values = np.array([r.lowest_eigenvalue for r in branch])
        if not (len(branch) == 3 and np.all(values > 0) and np.all(values < 0.5 * largest)
                and values[0] < values[1] < values[2]):
            return None
        misfit = {}
        for kind, y in (("bifurcation", values), ("limit point", values**2)):
            slopes = np.diff(y) / np.diff(loads)  # the newest interval first
            misfit[kind] = abs(np.log(slopes[0] / slopes[1]))
        return min(misfit, key=misfit.get)

    def _fold_ahead(self) -> float | None:
        """Where the branch folds, from its last two states: next to a limit point the
        lowest eigenvalue goes as the square root of the distance, so λ² is extrapolated
        linearly to zero; None unless λ is positive and falling."""
        branch = [r for r in self._branch_rows() if r.kind == "step"]
        if len(branch) < 2:
            return None
        last, before = branch[0], branch[1]
        if not 0 < last.lowest_eigenvalue < before.lowest_eigenvalue:
            return None
        square, square_before = last.lowest_eigenvalue**2, before.lowest_eigenvalue**2
        return float(last.load + square * (last.load - before.load) / (square_before - square))

    def _branch_rows(self) -> list[StepRecord]:
        """The rows of the current branch, last first: back to and including the row that
        started it (a switch, jump or bisection row, or the first row)."""
        rows = []
        for record in reversed(self.records):
            rows.append(record)
            if record.kind != "step":
                break
        return rows

    def _branch_end_ahead(self, load: float, load_failed: float) -> float | None:
        """Where the branch the last state (at ``load``) lies on ends, if a step to
        ``load_failed`` just failed close to it: the lowest eigenvalue of the branch's last two
        states, extrapolated linearly to zero, once it is falling and, at the last state,
        below 5 % of the branch's largest (:meth:`_close_to_end`, as at a fold; further away
        the step is halved first: on the square a chord Newton failed 60 % of the way to an
        end 9e-5 away that shorter steps then passed). Such a branch ends where it meets
        another, as a subcritical pitchfork's side branch does: its lowest eigenvalue vanishes
        linearly there while its states move as the square root of the distance, which is
        why Newton fails ever closer to it. The end is
        returned when the failed step reached at least half-way there but not past it, else
        None (a shorter step is tried first: the extrapolation can mislead, as when the
        lowest eigenvalue of the states before was another mode's, and a step short of the
        end may converge and find the critical point by its inertia)."""
        s = self.settings
        if not (s.jump and s.check_stability) or self._jump_tried_at == load:
            return None
        branch = [r for r in self._branch_rows() if r.kind == "step"]
        if len(branch) < 2:
            return None
        last, before = branch[0], branch[1]
        falling = 0 < last.lowest_eigenvalue < before.lowest_eigenvalue
        if not (falling and self._close_to_end()):
            return None
        slope = (last.lowest_eigenvalue - before.lowest_eigenvalue) / (last.load - before.load)
        end = last.load - last.lowest_eigenvalue / slope
        if not 0.5 * abs(end - load) <= abs(load_failed - load) <= abs(end - load):
            return None
        return float(end)

    def _jump_past_fold(self, step: int, load: float, x: PETSc.Vec, sign: float,
                        failure: str, may_wait: bool = False, load_c: float | None = None
                        ) -> tuple[float, Inertia] | None:
        """Newton found no state past ``load`` (state ``x``): a limit point, the end of a
        branch, or a path too steep for the smallest step. Descend at a load past it to the
        stable state the plate snaps to, record it as a ``jump`` row and the critical point.
        Its type: a limit point where the lowest eigenvalue goes as the square root of the
        distance (:meth:`_eigenvalue_shape`) or the lowest mode at ``x`` is aligned with the
        load, its load then extrapolated from the branch's last two states
        (:meth:`_fold_ahead`);
        otherwise a bifurcation at ``load_c`` (where the branch ends, if known:
        :meth:`_branch_end_ahead`), else at ``load``. The descent's load lies ``jump_offset``
        past ``load``, and past the fold at least twice as far as the fold lies from
        ``load``. A descent that did not start past the branch's known end and found a state
        of the same branch (:meth:`_same_branch`) gives a ``step`` row and no critical
        point. Returns the new (load, inertia), or None (the state left at (load, x))
        when stepping may not jump or the descent does not reach a state as stable as
        ``x``. With ``may_wait`` (the step may still be halved) it also returns None while
        stepping can still come closer: at a limit point until the lowest eigenvalue is
        below 5 % of its branch's largest, elsewhere unless ``load_c`` is known."""
        s = self.settings
        if not (s.jump and s.check_stability):
            return None
        self._jump_tried_at = load
        target = self.records[-1].negative_eigenvalues
        self.analysis.update()
        modes = self.analysis.modes_nearest_zero(1)
        try:
            alignment = [self.analysis.load_alignment(v) for v in modes.vectors]
            fold = (max(alignment, default=0.0) >= 1e-3
                    or self._eigenvalue_shape() == "limit point")
            if fold:
                ahead = self._fold_ahead()
                load_c = ahead if ahead is not None and sign * (ahead - load) > 0 else None
            if may_wait and (not self._close_to_end() if fold else load_c is None):
                return self._stay_at(load, x)
            offset = s.jump_offset if s.jump_offset is not None else s.step
            if fold and load_c is not None:
                offset = max(offset, 2.0 * abs(load_c - load))
            load_to = load + sign * min(offset, abs(s.load_end - load))
            try:
                self._set_state(load_to, x)
            except LoadFailure:  # no state of the model at load_to (e.g. the plate's stacks)
                return self._stay_at(load, x)
            before = self._energy()
            result = descend(self.minimiser, self.analysis,
                             settings=DescentSettings(max_iterations=s.jump_iterations))
            self.result.iterations += result.iterations
            inertia = self._inertia() if result.converged else None
            short = load_c is None or sign * (load_to - load_c) <= 0  # not past the known end
            if (inertia is not None and inertia.negative == target and short
                    and self._same_branch(load, x)):  # no snap: the branch goes on this far
                self._accept(self._record(step, load_to, load_to - load,
                                          SolveResult(True, "descent", result.iterations),
                                          inertia, "step"))
                return load_to, inertia
            point = CriticalPoint(
                load_c=load if load_c is None else load_c, bracket=(load, load_to),
                found_by="step failure", kind="limit point" if fold else "bifurcation",
                multiplicity=1,
                eigenvalues=[float(v) * self.solid.stress_scale for v in modes.eigenvalues],
                load_alignment=alignment,
                switched=inertia is not None and inertia.negative == target,
                switch_note=(f"{failure}"
                             + (f"; the lowest eigenvalue falls as the square root of the "
                                f"distance: a limit point at {s.load_name} ≈ {load_c:.8g}"
                                if fold and load_c is not None else "")
                             + f"; jump at {s.load_name} = {load_to:.8g}: descent "
                             f"{result.reason} after {result.iterations} iterations"
                             + (f", {inertia.negative} negative" if inertia is not None
                                else "")))
            self.critical_points.append(point)
            self.on_critical(point, modes.vectors)
            if not point.switched:
                return self._stay_at(load, x)
            self._accept(self._record(step, load_to, load_to - load,
                                      SolveResult(True, "jump", result.iterations), inertia,
                                      "jump", before))
            return load_to, inertia
        finally:
            for v in modes.vectors:
                v.destroy()

    def _stay_at(self, load: float, x: PETSc.Vec) -> None:
        """Back at the state (load, x) with its tangent factorised (where a jump did not
        happen); None, the jump's answer then."""
        self._set_state(load, x)
        self._inertia()
        return None

    def _trial_point(self, load_lo: float, f_lo: float, load_hi: float, f_hi: float) -> float:
        """Next trial load inside the bracket: where the eigenvalue nearest zero, linear
        between the ends (values f_lo, f_hi), changes sign, kept ``bisection_tol``/2 inside
        the bracket so that a good guess closes it at the next trial; the midpoint when the
        end values do not change sign. The inertia at the trial, not this guess, decides which
        end moves, so a poor guess costs a trial and never the bracket."""
        if not (np.isfinite(f_lo) and np.isfinite(f_hi)) or f_lo * f_hi >= 0:
            return 0.5 * (load_lo + load_hi)
        guess = load_lo + f_lo / (f_lo - f_hi) * (load_hi - load_lo)
        lo, hi = sorted((load_lo, load_hi))
        margin = 0.5 * self.settings.bisection_tol
        return min(max(guess, lo + margin), hi - margin)

    def _nearest_eigenvalue(self, sign: float) -> float:
        """Estimate of the tangent's (as last updated) eigenvalue of that sign nearest zero."""
        if not self.settings.check_stability:
            return float("nan")
        return self.analysis.nearest_zero_estimate(sign)

    def _switching_state(self, load_c: float, load_from: float, x_from: PETSc.Vec,
                         direction: PETSc.Vec, load_end: float, x_end: PETSc.Vec,
                         inertia_end: Inertia) -> tuple[float, PETSc.Vec, Inertia]:
        """The state on the unstable path at load_c + switch_offset·(load_c − load_start)
        (not past the path's end), predicted along ``direction`` from (load_from, x_from),
        or from the step's end (load_end, x_end) when it lies beyond that; the step's end if
        it is there already, or the solve fails or ends with another inertia. So where the
        switch starts does not depend on how long the step that crossed load_c was (on the
        square, switching at the end of a short crossing step, 1.5e-5 past the second
        bifurcation, left a branch that Newton followed in steps of 6e-6: 2026-12-17)."""
        s = self.settings
        load_s = load_c + s.switch_offset * (load_c - s.load_start)
        if (load_s - s.load_end) * (s.load_end - load_c) > 0:
            load_s = s.load_end
        if load_s == load_end:
            return load_end, x_end, inertia_end
        beyond = (load_s - load_end) * (load_end - load_c) > 0
        if beyond:
            result = self._solve_at(load_s, x_end, direction, load_end)
        else:
            result = self._solve_at(load_s, x_from, direction, load_from)
        if result.converged:
            inertia = self._inertia()
            if inertia == inertia_end:
                return load_s, self.u.copy(), inertia
        self._set_state(load_end, x_end)
        return load_end, x_end, inertia_end

    def _switch(self, load: float, x_unstable: PETSc.Vec, modes: list[PETSc.Vec],
                target: Inertia, perturbation: float | None = None,
                attempts: int | None = None, iterations: int | None = None,
                continue_iterations: int = 0):
        """Switch from the unstable state at ``load`` onto a branch with ``target``'s
        inertia (:func:`~hydrofold.solver.switching.switch_branch`): pushes from
        ``switch_directions`` (called with the unstable state set), the descent's first
        shift twice the most negative eigenvalue there. The push size (a fraction of
        ``length_scale``), the attempts and the descent iterations default to the
        settings'; a descent still going down after them goes on for up to
        ``continue_iterations`` more."""
        s = self.settings
        self._set_state(load, x_unstable)
        directions = self.switch_directions(modes)
        self.analysis.update()
        lowest = self._eigenvalues_nearest_zero(target.negative + 1)
        shift = 2.0 * abs(min(float(lowest.min()), 0.0))
        outcome = switch_branch(
            self.minimiser, self.analysis, x_unstable, directions,
            (perturbation or s.perturbation) * self.length_scale,
            attempts or s.max_switch_attempts, target, shift,
            iterations or s.switch_iterations, continue_iterations)
        self.result.iterations += outcome.total_iterations
        for d in directions:
            d.destroy()
        return outcome

    def destroy(self) -> None:
        self._forget_earlier()
        self.analysis.destroy()


def _largest_lowest_eigenvalue(rows: list[StepRecord]) -> float:
    """The largest finite lowest eigenvalue of ``rows`` (NaN if none)."""
    return max((r.lowest_eigenvalue for r in rows if np.isfinite(r.lowest_eigenvalue)),
               default=float("nan"))
