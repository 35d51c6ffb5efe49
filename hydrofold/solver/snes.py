"""Newton's method on a total energy Π(u): PETSc SNES with residual dΠ/du and tangent d²Π/du².

The tangent is the second derivative of one energy, so it is symmetric; Dirichlet rows and
columns are removed symmetrically (dolfinx lifting), which keeps Cholesky factorisations and
inertia counts available. PETSc options are set under an options prefix, so several solvers
can live side by side and users can override any of them (``-<prefix>snes_monitor``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from petsc4py import PETSc

from hydrofold import compat
from hydrofold.timing import TIMINGS

#: JIT options of :class:`EnergyMinimiser`'s energy, residual and tangent unless given: -O3
#: assembles the square's tangent (Q2 hexahedra, 27 quadrature points) in 0.86–0.88 s
#: against 0.96–1.37 s at dolfinx's default -O2, and compiles as fast (benchmarks/
#: assembly_cost.py, 2026-12-17; -march=native was no faster and would break a JIT cache
#: shared by machines of different CPUs).
OPTIMISED_JIT: dict[str, object] = {"cffi_extra_compile_args": ["-O3", "-g0"]}
#: JIT options of :class:`EnergyMinimiser`'s ``extra_energy`` forms.
UNOPTIMISED_JIT: dict[str, object] = {"cffi_extra_compile_args": ["-O1", "-g0"]}

#: Newton with a critical-point line search (a secant on the directional derivative of Π,
#: i.e. a line search on the energy; backtracking on |R| stalls next to bifurcations: measured
#: on the Euler strip, where it never converged off the unstable branch) that keeps every
#: point it tries in Π's domain (:meth:`EnergyMinimiser._line_search`, run as the pre-check of
#: PETSc's ``basic`` line search, which then takes the step it leaves), direct solves by MUMPS
#: Cholesky (LDLᵀ, symmetric indefinite), convergence on the residual norm.
DEFAULT_OPTIONS: dict[str, object] = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "basic",
    "snes_rtol": 1e-10,
    "snes_atol": 1e-12,
    "snes_stol": 0.0,
    "snes_max_it": 25,
    "ksp_type": "preonly",
    "pc_type": "cholesky",
    "pc_factor_mat_solver_type": "mumps",
    # Inertia from MUMPS in parallel needs the root node factorised without ScaLAPACK.
    "mat_mumps_icntl_13": 1,
    "mat_mumps_icntl_24": 1,  # detect null pivots (zero eigenvalues)
    # Grow the workspace instead of failing on fill-in estimates that are too small.
    "mat_mumps_icntl_14": 80,
}


#: The largest Newton correction, against the largest displacement, of a state whose
#: residual has stopped shrinking that counts as converged: its |R| is the round-off floor of
#: the assembly (cancelling membrane and rim stresses; it grows as a plate folds and with the
#: dofs), not an error of the state. The butterfly on the plate (14k dofs), folded 4.2 mm at
#: μ ≈ −0.0178: at the floor (|R| 1.6–3.2e-9 against atol 1.48e-9) the corrections were
#: 0.3–1.6e-13 of it, every solve above the floor 3.4e-9 of it or more; the propeller on
#: 0.25 mm triangles (94k dofs, 1 mm at μ ≈ −0.0106): 0.4–5.1e-11 at the floor, 2.9e-7 or
#: more above it (2026-12-24).
ROUNDOFF_CORRECTION = 1e-10


def _at_roundoff(correction: PETSc.Vec, x: PETSc.Vec) -> bool:
    """Whether Newton's correction K⁻¹R at ``x`` is below ROUNDOFF_CORRECTION of the largest
    displacement (infinity norms): ``x`` is then converged as far as double precision
    goes. Collective."""
    largest = x.norm(PETSc.NormType.INFINITY)
    return bool(largest > 0 and correction.norm(PETSc.NormType.INFINITY)
                <= ROUNDOFF_CORRECTION * largest)


#: Newton stops as stagnated (``DIVERGED_STAGNATION``) when the residual norms of the last
#: ``STAGNATION_WINDOW`` iterations all stay above ``STAGNATION_DECREASE`` times the
#: smallest one before them. Next to a fold the critical-point line search takes ever
#: smaller steps: failed solves of the square crept by 0.003 % per iteration up to
#: snes_max_it (25), while the slowest solve that converged there (15 iterations, its
#: residual rising for four of them) keeps going under this rule (2026-12-17).
STAGNATION_WINDOW = 6
STAGNATION_DECREASE = 0.9

#: Halvings of a Newton step that leaves Π's domain before the line search gives up on it
#: (2⁻⁴⁰ ≈ 1e-12 of the step).
DOMAIN_HALVINGS = 40
#: The secant line search's bounds, PETSc's line-search defaults: no step below MIN_LAMBDA
#: or above MAX_LAMBDA times Newton's, the full step kept where the directional derivative
#: fell below SECANT_RTOL of its start, and Newton's stop where it starts below SECANT_ATOL
#: times the last step's length (:meth:`EnergyMinimiser._line_search`).
MIN_LAMBDA, MAX_LAMBDA, SECANT_RTOL, SECANT_ATOL = 1e-12, 1e8, 1e-8, 1e-15
#: The reason of a solve stopped at an iterate outside Π's domain.
OUTSIDE_DOMAIN = "DIVERGED_OUTSIDE_DOMAIN"


class LoadFailure(ArithmeticError):
    """A model that cannot take a load: e.g. the plate's natural state of a stack at that μ
    did not converge. The continuation takes it as a failed step (and shortens the step)."""


@dataclass
class SolveResult:
    """What one Newton solve did. ``converged`` is PETSc's verdict, never assumed."""

    converged: bool
    reason: str
    iterations: int
    residual_norms: list[float] = field(default_factory=list)
    #: Of ``iterations``, the chord ones (a residual and two triangular solves each, no
    #: factorisation): a chord attempt that gave up before Newton took over, or the chord
    #: finish of a flat stop (:meth:`EnergyMinimiser._finish_flat_stop`).
    chord_iterations: int = 0

    @property
    def newton_iterations(self) -> int:
        """Of ``iterations``, Newton's own (a tangent assembly and factorisation each)."""
        return self.iterations - self.chord_iterations


@dataclass(frozen=True)
class EnergyPart:
    """A part of Π with its first and second variations (UFL forms: a scalar, a linear form
    in ``u``'s test function, a bilinear form in its test and trial functions)."""

    energy: ufl.Form
    residual: ufl.Form
    tangent: ufl.Form


class EnergyMinimiser:
    """Find stationary points of Π(u) with SNES, starting from the current value of ``u``.

    Parameters
    ----------
    energy
        UFL form of the total energy Π (a scalar), with explicit quadrature degree in its
        measures. Material parameters should be ``fem.Constant`` so no value recompiles it.
    u
        The unknown field; holds the initial guess and, after :meth:`solve`, the result.
    bcs
        Dirichlet conditions on ``u``'s space.
    prefix
        PETSc options prefix, e.g. ``"hydrofold_"``.
    options
        PETSc options (without prefix) that override :data:`DEFAULT_OPTIONS`.
    jit_options
        dolfinx JIT options of the energy's forms (default :data:`OPTIMISED_JIT`).
    external_force
        Optional constant nodal force vector f (same units as Π per length): the energy
        becomes Π − f·u (a dead load, e.g. a small imperfection force).
    extra_energy
        Optional further energy terms, added to Π, whose forms are compiled with less C
        optimisation (:data:`UNOPTIMISED_JIT`): integrals over a few facets with large
        kernels (the beams of :class:`hydrofold.model.BeamRim`, whose tangent takes 2.5
        minutes to compile at -O2 and 45 s at -O1; at -O0, 5 s, but a Newton iteration of
        tests/test_beams.py then took 4 times longer).
    parts
        Optional: Π in parts with their variations as the caller arranged them (the plate's
        chain rule, :func:`hydrofold.plate.strain_energy`; test and trial functions of
        ``u``'s space), each compiled on its own, so the JIT cache keeps each part and a
        new geometry compiles only the parts it has new. They replace UFL's derivatives of
        ``energy``, which must be their sum.
    """

    def __init__(
        self,
        energy: ufl.Form,
        u: dolfinx.fem.Function,
        bcs: Sequence[dolfinx.fem.DirichletBC] = (),
        prefix: str = "hydrofold_",
        options: Mapping[str, object] | None = None,
        jit_options: Mapping[str, object] | None = None,
        external_force: PETSc.Vec | None = None,
        extra_energy: ufl.Form | None = None,
        parts: Sequence[EnergyPart] | None = None,
    ) -> None:
        self.external_force = external_force
        #: Whether a solve that PETSc calls converged must also meet the residual tolerance
        #: (:meth:`_finish_flat_stop`). Set where the tolerance lies well above round-off: a
        #: path's load tolerance (:class:`~hydrofold.solver.continuation.Continuation`);
        #: PETSc's own absolute 1e-12 (the water scenes) is at the round-off floor, where the
        #: line search's stop is the best there is (stops at 1.2e-11 seen there).
        self.enforce_tolerance = False
        #: Optional Hessian shift: the tangent becomes K + shift·shift_matrix (a positive
        #: definite modification that makes Newton a descent method away from saddles).
        self.shift = 0.0
        self.shift_matrix: PETSc.Mat | None = None

        V = u.function_space
        self.u = u
        self.bcs = list(bcs)
        jit_options = OPTIMISED_JIT if jit_options is None else jit_options
        if parts is None:
            residual = ufl.derivative(energy, u, ufl.TestFunction(V))
            parts = [EnergyPart(energy, residual,
                                ufl.derivative(residual, u, ufl.TrialFunction(V)))]
        parts = [(part, jit_options) for part in parts]
        if extra_energy is not None:
            extra_residual = ufl.derivative(extra_energy, u, ufl.TestFunction(V))
            parts.append((EnergyPart(extra_energy, extra_residual, ufl.derivative(
                extra_residual, u, ufl.TrialFunction(V))), {**(jit_options or {}),
                                                            **UNOPTIMISED_JIT}))
        with TIMINGS.measure("jit"):
            #: The compiled (energy, residual, tangent) of each part of Π.
            self.parts = [tuple(dolfinx.fem.form(f, jit_options=options)
                                for f in (part.energy, part.residual, part.tangent))
                          for part, options in parts]
        self.b = compat.create_vector(self.parts[0][1])
        self.A = dolfinx.fem.petsc.create_matrix(
            self.parts[0][2] if len(parts) == 1
            else _pattern_form(u, [part.tangent for part, _ in parts], jit_options))
        self.A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        self.x = u.x.petsc_vec.copy()

        self.prefix = prefix
        set_options(prefix, {**DEFAULT_OPTIONS, **(options or {})})
        comm = V.mesh.comm
        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(prefix)
        self.snes.setFunction(self._assemble_residual, self.b)
        self.snes.setJacobian(self._assemble_tangent, self.A)
        self.snes.setConvergenceTest(self._converged)
        self.snes.setLineSearchPreCheck(self._line_search)
        self._norms: list[float] = []
        self._stagnated = False
        # The line search's trial point x − y and its residual.
        self._trial, self._trial_residual = self.x.duplicate(), self.x.duplicate()
        #: Whether the line search ended Newton at a flat step, and the length of the
        #: last step it took before the scaling by λ (:meth:`_line_search`).
        self._flat_stop, self._last_step_norm = False, 0.0
        #: Whether the current solve asked for a residual outside Π's domain.
        self._outside_domain = False
        self.snes.setFromOptions()
        self.snes.getKSP().setFromOptions()
        #: Whether the line search is this class's secant (:meth:`_line_search`; PETSc's
        #: ``basic`` with it as pre-check) rather than one of PETSc's a user chose.
        self._secant = self._line_search_type() == "basic"

    # -- callbacks -------------------------------------------------------------------------
    def _converged(self, snes: PETSc.SNES, it: int, norms: tuple[float, float, float]
                   ) -> int:
        """PETSc's default test (|R| ≤ atol, |R| ≤ rtol |R₀|, step ≤ stol |x|, max_it, NaN),
        the line search's flat stop (:meth:`_line_search`) and the stagnation stop
        (:data:`STAGNATION_WINDOW`); ``DIVERGED_DTOL`` stands for stagnation, :meth:`solve`
        names it."""
        xnorm, step_norm, fnorm = norms
        rtol, atol, stol, max_it = snes.getTolerances()
        Reason = PETSc.SNES.ConvergedReason
        if it == 0:
            self._norms, self._stagnated, self._flat_stop = [], False, False
        self._norms.append(fnorm)
        if not np.isfinite(fnorm):
            return Reason.DIVERGED_FNORM_NAN
        if fnorm <= atol or self._flat_stop:
            return Reason.CONVERGED_FNORM_ABS
        if it > 0 and fnorm <= rtol * self._norms[0]:
            return Reason.CONVERGED_FNORM_RELATIVE
        if it > 0 and stol > 0 and step_norm <= stol * xnorm:
            return Reason.CONVERGED_SNORM_RELATIVE
        if it >= max_it:
            return Reason.DIVERGED_MAX_IT
        if it >= STAGNATION_WINDOW and (min(self._norms[-STAGNATION_WINDOW:])
                                        > STAGNATION_DECREASE
                                        * min(self._norms[:-STAGNATION_WINDOW])):
            self._stagnated = True
            return Reason.DIVERGED_DTOL
        return Reason.ITERATING


    def in_domain(self, x: PETSc.Vec) -> bool:
        """Whether Π is finite at ``x`` (sets ``u`` to ``x``): every gel's J = det(λ0 F) > 1
        and every solid's det F > 0 at every quadrature point (the energies' logarithms are
        NaN or infinite otherwise; the plate's layers likewise through their metric and
        transverse stretch). Collective; one energy assembly (a fifth of a residual's on
        the solid square)."""
        self.set_u(x)
        return bool(np.isfinite(self.assemble_energy()))

    def _line_search(self, x: PETSc.Vec, y: PETSc.Vec) -> bool:
        """The line search along Newton's step ``y`` from ``x`` (the next iterate is x − λy),
        as the pre-check of PETSc's ``basic`` line search: it scales ``y`` by λ and
        ``basic`` takes x − y. First ``y`` is halved until x − y lies in Π's domain
        (:meth:`in_domain`: no gel at J ≤ 1, no inverted quadrature point); then, as
        PETSc's critical-point line search with one secant iteration, λ is the root of the
        line through the directional derivatives F·y at x and at x − y (F = dΠ/du, the
        derivative of Π(x − λy) is −F·y); an extrapolation (λ > 1) that leaves the domain
        is pulled back halfway to 1 until it lies in it. With another line search type (a
        user's option) only the halving to the domain is done. As PETSc's ``cp``, it ends
        Newton as converged at ``x`` when |F·y| < SECANT_ATOL times the length of the step
        before (``y`` set to 0, :meth:`_converged` says so): where the residual stops at
        its round-off floor (the water scenes' atol 1e-12 lies there) that is the best
        there is; above a path's load tolerance :meth:`_finish_flat_stop` goes on. Returns
        whether ``y`` changed."""
        if self._secant and abs(self.b.dot(y)) < SECANT_ATOL * self._last_step_norm:
            self._flat_stop = True
            y.set(0.0)
            return True
        trial = self._trial
        for halvings in range(DOMAIN_HALVINGS + 1):
            x.copy(trial)
            trial.axpy(-1.0, y)
            if self.in_domain(trial) or halvings == DOMAIN_HALVINGS:
                break
            y.scale(0.5)
        TIMINGS.count("domain_halvings", halvings)
        self._last_step_norm = y.norm()
        if halvings == DOMAIN_HALVINGS or not self._secant:
            return halvings > 0
        lam = self._secant_step(x, y, trial)
        if lam != 1.0:
            y.scale(lam)
        return halvings > 0 or lam != 1.0

    def _secant_step(self, x: PETSc.Vec, y: PETSc.Vec, trial: PETSc.Vec) -> float:
        """λ of :meth:`_line_search` for the step ``y`` whose trial point x − y (in
        ``trial``) is in the domain; ``self.b`` holds F(x) (SNES's residual vector)."""
        slope_start = self.b.dot(y)
        self.residual(trial, self._trial_residual)
        slope = self._trial_residual.dot(y)
        change = slope - slope_start
        if change > 0:  # the directional derivative grows: go downhill all the same
            change = -change
        if (not np.isfinite(slope) or change == 0.0
                or abs(slope) < SECANT_RTOL * abs(slope_start)):
            return 1.0
        lam = 1.0 - slope / change
        if lam < MIN_LAMBDA:
            lam = 1.0 + slope / change
        if not np.isfinite(lam) or lam > MAX_LAMBDA:
            return 1.0
        for _ in range(DOMAIN_HALVINGS):
            x.copy(trial)
            trial.axpy(-lam, y)
            if self.in_domain(trial):
                return lam
            lam = 1.0 + 0.5 * (lam - 1.0) if lam > 1.0 else 0.5 * lam
        return 1.0

    def set_u(self, x: PETSc.Vec) -> None:
        """Copy the solver vector ``x`` into ``u`` (ghosts updated)."""
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(self.u.x.petsc_vec)
        self.u.x.scatter_forward()

    def _assemble_residual(self, snes: PETSc.SNES, x: PETSc.Vec, b: PETSc.Vec) -> None:
        with TIMINGS.measure("newton_assembly"):
            if not self.in_domain(x):
                self._outside_domain = True
                b.set(np.inf)  # Newton stops (DIVERGED_FNORM_NAN); solve() says why
                return
            self.residual(x, b)

    def residual(self, x: PETSc.Vec, b: PETSc.Vec) -> None:
        """R = dΠ/du at ``x`` into ``b`` (sets ``u`` to ``x``); Dirichlet rows hold x − g."""
        self.set_u(x)
        with b.localForm() as b_local:
            b_local.set(0.0)
        for residual, tangent in self._residual_tangent_pairs():
            dolfinx.fem.petsc.assemble_vector(b, residual)
            dolfinx.fem.petsc.apply_lifting(b, [tangent], [self.bcs], x0=[x], alpha=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        if self.external_force is not None:
            b.axpy(-1.0, self.external_force)
        dolfinx.fem.petsc.set_bc(b, self.bcs, x, -1.0)

    def _assemble_tangent(self, snes: PETSc.SNES, x: PETSc.Vec, A: PETSc.Mat, P: PETSc.Mat) -> None:
        with TIMINGS.measure("newton_assembly"):
            self.assemble_tangent(A)
        TIMINGS.count("factorisations")  # the direct solve factorises every new tangent

    def assemble_tangent(self, A: PETSc.Mat) -> None:
        """K (+ shift·M) at the current ``u`` into ``A``, Dirichlet rows/columns removed."""
        A.zeroEntries()
        for _, tangent in self._residual_tangent_pairs():
            # Each adds its entries; Dirichlet rows/columns are zeroed and their diagonal set
            # (inserted, not added) to 1 by every call, so flush before the next adds.
            dolfinx.fem.petsc.assemble_matrix(A, tangent, bcs=self.bcs)
            A.assemblyBegin(PETSc.Mat.AssemblyType.FLUSH)
            A.assemblyEnd(PETSc.Mat.AssemblyType.FLUSH)
        A.assemble()
        if self.shift:
            A.axpy(self.shift, self.shift_matrix,
                   structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)

    def _residual_tangent_pairs(self) -> list[tuple[dolfinx.fem.Form, dolfinx.fem.Form]]:
        return [(residual, tangent) for _, residual, tangent in self.parts]

    # -- public ----------------------------------------------------------------------------
    def solve(self, max_iterations: int | None = None, rtol: float | None = None) -> SolveResult:
        """Run Newton from the current ``u``; ``u`` holds the last iterate afterwards.
        ``max_iterations`` and ``rtol`` override snes_max_it and snes_rtol for this solve."""
        self.u.x.petsc_vec.copy(self.x)
        self.snes.setConvergenceHistory(reset=True)
        defaults = self.snes.getTolerances()  # rtol, atol, stol, max_it
        self.snes.setTolerances(rtol=rtol if rtol is not None else defaults[0],
                                max_it=max_iterations or defaults[3])
        self._outside_domain = self._flat_stop = False
        with TIMINGS.measure("newton"):
            self.snes.solve(None, self.x)
        self.snes.setTolerances(rtol=defaults[0], max_it=defaults[3])
        self.set_u(self.x)
        reason = self.snes.getConvergedReason()
        norms = [float(r) for r in np.asarray(self.snes.getConvergenceHistory()[0])]
        # A flat stop's last iteration took no step (PETSc's cp stops before counting it).
        iterations = self.snes.getIterationNumber() - int(self._flat_stop)
        TIMINGS.count("newton_iterations", iterations)
        name = _reason_name(reason)
        if self._stagnated:
            name = "DIVERGED_STAGNATION"
        elif self._outside_domain:
            name = (f"{OUTSIDE_DOMAIN} (at " + ("its start" if len(norms) <= 1 else
                                                "the line search's step")
                    + ", the energy is not finite: a gel at J ≤ 1 or a solid inverted at a "
                    "quadrature point)")
        result = SolveResult(
            converged=reason > 0 and not self._outside_domain,
            reason=name,
            iterations=iterations,
            residual_norms=norms,
        )
        if result.converged and self.enforce_tolerance:
            target = max(defaults[1], (rtol if rtol is not None else defaults[0]) * norms[0])
            if norms[-1] > target:
                result = self._finish_flat_stop(result, target)
        return result

    def _finish_flat_stop(self, result: SolveResult, target: float) -> SolveResult:
        """The critical-point line search (the default :meth:`_line_search`, as PETSc's
        ``cp``) ends Newton as converged when the step's directional derivative F·Y falls
        below SECANT_ATOL times a step's length, which can happen above the
        residual tolerance ``target`` (snap-fold: 3 of 19 solves, up to 7 times it): chord
        iterations go on to the tolerance, or the solve is not converged."""
        last = result.residual_norms[-1]
        chord = self.solve_chord(max_iterations=6, target=target)
        return SolveResult(chord.converged, f"{result.reason} at |R| = {last:.3g} above the "
                           f"tolerance {target:.3g}, then {chord.reason}",
                           result.iterations + chord.iterations,
                           result.residual_norms + chord.residual_norms[1:],
                           result.chord_iterations + chord.iterations)

    def solve_chord(self, max_iterations: int = 12, contraction: float = 0.5,
                    target: float | None = None) -> SolveResult:
        """Newton-chord from the current ``u``: every iteration solves with the tangent
        factorised last (by a Newton solve, a stability check or a predictor; near the
        solution any nearby tangent will do), so an iteration costs one residual and one
        pair of triangular solves instead of an assembly and a factorisation. Converged on
        SNES's own tolerances (atol, or rtol relative to the first residual), so its states
        are as converged as Newton's, or on |R| ≤ ``target`` if given, or where |R| stops
        shrinking at the round-off floor of its assembly (:func:`_at_roundoff`); it gives up,
        ``u`` left at the start, when |R| shrinks by less than ``contraction`` in an
        iteration above that floor, or after ``max_iterations``."""
        rtol, atol, _, _ = self.snes.getTolerances()
        if target is not None:
            rtol, atol = 0.0, target
        ksp = self.snes.getKSP()
        start = self.u.x.petsc_vec.copy()
        x = start.copy()
        residual, step = x.duplicate(), x.duplicate()
        norms: list[float] = []
        reason = "DIVERGED_MAX_IT"
        with TIMINGS.measure("chord"):
            for _ in range(max_iterations + 1):
                if not self.in_domain(x):
                    reason = OUTSIDE_DOMAIN
                    break
                self.residual(x, residual)
                norms.append(residual.norm())
                if not np.isfinite(norms[-1]):
                    reason = "DIVERGED_FNORM_NAN"
                    break
                if norms[-1] <= max(atol, rtol * norms[0]):
                    reason = ("CONVERGED_FNORM_ABS" if norms[-1] <= atol
                              else "CONVERGED_FNORM_RELATIVE")
                    break
                if len(norms) > 1 and norms[-1] > contraction * norms[-2]:
                    ksp.solve(residual, step)
                    reason = ("CONVERGED_ROUNDOFF" if _at_roundoff(step, x)
                              else "DIVERGED_SLOW_CONTRACTION")
                    break
                if len(norms) > max_iterations:
                    break
                ksp.solve(residual, step)
                x.axpy(-1.0, step)
        converged = reason.startswith("CONVERGED")
        TIMINGS.count("chord_iterations", max(len(norms) - 1, 0))
        self.set_u(x if converged else start)
        for v in (start, x, residual, step):
            v.destroy()
        return SolveResult(converged, f"chord {reason}", max(len(norms) - 1, 0), norms)

    def describe(self) -> dict[str, str]:
        """The solver PETSc actually set up (to catch options that did not apply); petsc4py
        cannot query the line search, so that one is the requested option (``secant``:
        :meth:`_line_search`)."""
        pc = self.snes.getKSP().getPC()
        return {
            "prefix": self.prefix,
            "snes": self.snes.getType(),
            "linesearch": "secant" if self._secant else self._line_search_type(),
            "ksp": self.snes.getKSP().getType(),
            "pc": pc.getType(),
            "factor_solver": pc.getFactorSolverType() or "",
        }

    def _line_search_type(self) -> str:
        return PETSc.Options(self.prefix).getString("snes_linesearch_type", "")

    def assemble_energy(self) -> float:
        """Π (− f·u with an external force) at the current ``u``, summed over ranks."""
        local = sum(dolfinx.fem.assemble_scalar(energy) for energy, _, _ in self.parts)
        energy = self.u.function_space.mesh.comm.allreduce(local)
        if self.external_force is not None:
            energy -= self.external_force.dot(self.u.x.petsc_vec)
        return energy

    def destroy(self) -> None:
        self.snes.destroy()
        for v in (self.A, self.b, self.x, self._trial, self._trial_residual):
            v.destroy()


def _pattern_form(u: dolfinx.fem.Function, tangents: Sequence[ufl.Form],
                  jit_options: Mapping[str, object] | None) -> dolfinx.fem.Form:
    """A cheap bilinear form whose sparsity holds that of all ``tangents``: every cell, and
    the two cells of each facet of their interior-facet integrals."""
    V = u.function_space
    trial, test = ufl.TrialFunction(V), ufl.TestFunction(V)
    form = ufl.inner(trial, test) * ufl.dx(domain=V.mesh)
    for integral in (i for tangent in tangents for i in tangent.integrals()):
        if integral.integral_type() == "interior_facet":
            dS = ufl.Measure("dS", domain=V.mesh, subdomain_data=integral.subdomain_data(),
                             subdomain_id=integral.subdomain_id())
            form += ufl.inner(ufl.avg(trial), ufl.avg(test)) * dS
    return dolfinx.fem.form(form, jit_options={**(jit_options or {}), **UNOPTIMISED_JIT})


def set_options(prefix: str, options: Mapping[str, object]) -> None:
    """Put ``options`` into the PETSc database under ``prefix`` (None means a bare flag)."""
    db = PETSc.Options(prefix)
    for key, value in options.items():
        db[key] = "" if value is None else value


#: PETSc error codes of an option refused when it is read, in words (petscerror.h).
_OPTION_ERRORS = {56: "not supported there", 62: "a wrong value", 63: "a wrong value",
                  86: "an unknown type"}


def refused_options(options: Mapping[str, object]) -> list[str]:
    """Those of ``options`` (without prefix, as :class:`EnergyMinimiser` takes them) that a
    Newton solver refuses when it reads them (SNES with its line search, KSP and PC), each as
    ``key = value (why)``. Each is tried alone under a throwaway prefix on this rank, with
    PETSc's own error printing off. Options read only later (e.g. MUMPS's, at the first
    factorisation) are not checked."""
    prefix = "hydrofold_check_"
    refused = []
    PETSc.Sys.pushErrorHandler("ignore")
    try:
        for key, value in options.items():
            set_options(prefix, {key: value})
            snes = PETSc.SNES().create(PETSc.COMM_SELF)
            snes.setOptionsPrefix(prefix)
            try:
                snes.setFromOptions()
            except PETSc.Error as err:
                why = _OPTION_ERRORS.get(err.ierr, f"PETSc error code {err.ierr}")
                refused.append(f"{key} = {value!r} ({why})")
            finally:
                snes.destroy()
                PETSc.Options(prefix).delValue(key)
    finally:
        PETSc.Sys.popErrorHandler()
    return refused


def _reason_name(reason: int) -> str:
    names = {
        value: name
        for name, value in vars(PETSc.SNES.ConvergedReason).items()
        if isinstance(value, int) and not name.startswith("_")
    }
    return names.get(reason, str(reason))
