"""Settings and records of a load path (no FEniCSx imports: scene files are checked with these).

The load is a solid's continuation parameter (see :mod:`hydrofold.loads`): the gels' chemical
potential mu (by kT), a uniform swelling eigenstretch λs, or a blend s ∈ [0, 1] from one
eigenstretch field to another (water uptake between two times, a strip swelling from dry).
Every path, whatever its load, is stepped by :class:`~hydrofold.solver.continuation.
Continuation` with these settings and ends with a :class:`PathResult`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

PREDICTORS = ("tangent", "quadratic", "cubic", "secant", "none")
CORRECTORS = ("chord", "newton")


@dataclass(frozen=True, kw_only=True)
class StepControl:
    """Step control of a load path, in units of the load. Either direction works."""

    step: float = 1e-4  # first |Δload|
    min_step: float = 1e-7  # a failed step halves |Δload|; below this the path stops
    max_step: float = 1e-3
    grow: float = 1.5  # step factor after an easy step
    easy_iterations: int = 4  # Newton iterations counted as easy
    #: After a converged step that took more Newton iterations N than this, the next step
    #: is shortened by √(easy_iterations / N) (Ramm's rule), at most halved: next to a fold
    #: the steps shrink before they fail. None: only failures shorten the step.
    hard_iterations: int | None = 6
    #: ``tangent``: du/dload = −K⁻¹ ∂R/∂load at the last state (K is factorised there anyway
    #: when the inertia is checked); ``quadratic``: that tangent bent through the state
    #: before it on the same branch (the quadratic in the load with the last state's value and
    #: slope and the previous state's value), where that prediction's residual is the
    #: smaller (the tangent alone on a branch's first step; on the square to −0.03: 420
    #: factorisations against the tangent's 490, 2026-12-18); ``cubic``: bent through the
    #: two states before it (the cubic), or the quadratic or the tangent, whichever
    #: prediction's residual is the smallest (on the square to −0.03: 3.9 Newton iterations
    #: per converged step against the quadratic's 4.6, 2026-12-25); ``secant``: the last
    #: two states' difference, no factorisation (paths without stability checks, e.g. the
    #: water-driven plates); ``none``: each step starts from the last state (the naive
    #: baseline of benchmarks/bench.py; no chord corrector without a tangent).
    predictor: str = "cubic"
    #: ``chord``: first Newton-chord iterations on the tangent factorised at the last state
    #: (with the tangent predictors; a residual and two triangular solves each), full Newton
    #: if they do not contract; ``newton``: full Newton only.
    corrector: str = "chord"
    chord_iterations: int = 12
    check_stability: bool = True
    bisection_tol: float = 1e-6  # width of the final load bracket of a critical point
    bisection_retries: int = 3  # trials halved towards the stable end when Newton fails
    switch_branch: bool = True
    perturbation: float = 0.1  # switching amplitude: max |δu| = perturbation · length_scale
    max_switch_attempts: int = 4
    switch_iterations: int = 80  # descent iterations allowed per switching start
    #: Switch at load_c + switch_offset·(load_c − load_start): far enough past the critical
    #: point for the new branch to be distinct, close enough for the mode to point along it.
    switch_offset: float = 0.1
    #: Where the path cannot go on by steps (Newton fails below ``min_step``: a limit point,
    #: the path folds back) or a switch finds no stable branch, jump: descend at a fixed load
    #: ``jump_offset`` (default: ``step``) past the last stable state, up to
    #: ``jump_iterations`` iterations, to the stable state the plate snaps to (a ``jump``
    #: row). Needs ``check_stability``.
    jump: bool = True
    jump_offset: float | None = None
    jump_iterations: int = 400
    #: Newton's absolute tolerance, as a change of the load: converged when |R| is below the
    #: residual a load change of this size causes (|∂R/∂load| · load_tolerance), or on rtol.
    #: An absolute number would sit below the round-off floor of the gel's large, cancelling
    #: mixing and network stresses. None: keep the minimiser's own snes_atol.
    load_tolerance: float | None = 1e-12

    def __post_init__(self) -> None:
        for name in ("step", "min_step", "max_step", "bisection_tol", "grow", "perturbation",
                     *(("jump_offset",) if self.jump_offset is not None else ())):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not self.bisection_retries >= 0:
            raise ValueError(f"bisection_retries must be >= 0, got {self.bisection_retries}")
        if self.hard_iterations is not None and self.hard_iterations < self.easy_iterations:
            raise ValueError(f"hard_iterations must be >= easy_iterations "
                             f"({self.easy_iterations}), got {self.hard_iterations}")
        if self.load_tolerance is not None and not self.load_tolerance > 0:
            raise ValueError(f"load_tolerance must be > 0, got {self.load_tolerance}")
        if self.min_step > self.step or self.step > self.max_step:
            raise ValueError(f"need min_step <= step <= max_step, got {self.min_step}, "
                             f"{self.step}, {self.max_step}")
        if self.predictor not in PREDICTORS:
            raise ValueError(f"predictor must be one of {', '.join(PREDICTORS)}, got "
                             f"{self.predictor!r}")
        if self.corrector not in CORRECTORS:
            raise ValueError(f"corrector must be one of {', '.join(CORRECTORS)}, got "
                             f"{self.corrector!r}")
        if self.predictor == "secant" and self.check_stability:
            raise ValueError("predictor = 'secant' needs check_stability = false (critical "
                             "points are bracketed along the tangent)")

    def next_step(self, h: float, iterations: int, chord_iterations: int,
                  chord_converged: bool) -> float:
        """The |Δload| after a step of |Δload| ``h`` whose solve converged in
        ``iterations`` (of them ``chord_iterations`` chord ones, before or after Newton's;
        all of them chord iterations if ``chord_converged``): grown by ``grow`` after
        an easy solve (≤ ``easy_iterations`` Newton iterations, or three times as many chord
        iterations), shortened after a hard one (``hard_iterations``), within
        [``min_step``, ``max_step``]."""
        newton = 0 if chord_converged else iterations - chord_iterations  # chord: no factors
        if (iterations <= 3 * self.easy_iterations if chord_converged
                else newton <= self.easy_iterations):
            return min(h * self.grow, self.max_step)
        if self.hard_iterations is not None and newton > self.hard_iterations:
            return max(h * max(math.sqrt(self.easy_iterations / newton), 0.5), self.min_step)
        return h

    def control(self) -> dict:
        """The step-control fields and their values (to build settings of another kind)."""
        return {name: getattr(self, name) for name in StepControl.__dataclass_fields__}


@dataclass(frozen=True, kw_only=True)
class ContinuationSettings(StepControl):
    """A path from ``load_start`` to ``load_end`` with its step control."""

    load_start: float
    load_end: float
    load_name: str = "load"  # what the load is, in messages (mu, stretch, blend)

    def __post_init__(self) -> None:
        if self.load_start == self.load_end:
            raise ValueError(f"the {self.load_name} path does not move: start = end = "
                             f"{self.load_start}")
        super().__post_init__()


@dataclass(frozen=True, kw_only=True)
class BlendControl(StepControl):
    """Step control of a blend s: 0 → 1 from one eigenstretch field to the next (the water
    uptake between two times): first step 1/8, doubled after ≤ 6 Newton iterations, halved
    on failure (only) down to 2⁻⁸, a secant predictor, no stability checks, SNES's own atol."""

    step: float = 0.125
    min_step: float = 0.5**8
    max_step: float = 1.0
    grow: float = 2.0
    easy_iterations: int = 6
    hard_iterations: int | None = None
    predictor: str = "secant"
    check_stability: bool = False
    switch_branch: bool = False
    load_tolerance: float | None = None

    def __post_init__(self) -> None:
        if self.max_step > 1.0:
            raise ValueError(f"max_step is a step of the blend s ∈ [0, 1]: at most 1, got "
                             f"{self.max_step}")
        super().__post_init__()

    def continuation(self) -> ContinuationSettings:
        """The blend's path 0 → 1."""
        return ContinuationSettings(load_start=0.0, load_end=1.0, load_name="blend",
                                    **self.control())


@dataclass
class StepRecord:
    """One converged state on the path (a row of path.csv)."""

    step: int
    load: float
    dload: float
    iterations: int
    energy: float  # MPa·mm³
    negative_eigenvalues: int
    lowest_eigenvalue: float = float("nan")  # MPa/mm², nearest zero of K φ = λ M φ
    #: step (stable), unstable (a path followed without switching), bisection (the stable
    #: end of a critical point's bracket), switch (onto the stable branch past a
    #: bifurcation), jump (a snap at a fixed load to a distant stable state)
    kind: str = "step"
    energy_before: float = float("nan")  # MPa·mm³, a jump's start state at the jump's load


@dataclass
class CriticalPoint:
    load_c: float
    bracket: tuple[float, float]
    found_by: str
    kind: str  # "bifurcation" or "limit point"
    multiplicity: int
    eigenvalues: list[float]  # MPa/mm² at the unstable end of the bracket
    load_alignment: list[float]
    switched: bool = False
    switch_note: str = ""
    mode_files: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class PathFailure:
    """Why a path stopped short of its end; the solid holds the last converged state."""

    reason: str
    last_load: float | None  # load of the last converged state (None: not even the first)
    step: int  # the step that failed


@dataclass
class PathResult:
    """What one path did: its accepted states, critical points and, if it stopped short,
    why: ``failure`` (it could not go on) or ``stopped`` (its ``on_state`` callback ended it,
    :class:`~hydrofold.solver.continuation.StopPath`). ``iterations`` counts every Newton,
    chord and descent iteration, failed attempts included."""

    records: list[StepRecord] = field(default_factory=list)
    critical_points: list[CriticalPoint] = field(default_factory=list)
    failure: PathFailure | None = None
    stopped: str | None = None
    iterations: int = 0
    newton_iterations: int = 0  # of these, full Newton (an assembly and factorisation each)
    chord_iterations: int = 0  # and chord (a residual and triangular solves each)

    @property
    def converged(self) -> bool:
        """True when the path reached its end."""
        return self.failure is None and self.stopped is None


@dataclass(frozen=True)
class PlateSettings:
    """Discretisation of the plate model."""

    z_points: int = 2  # Gauss–Legendre points through each layer
    #: The in-plane metric at height ζ: 1, g = A − 2ζB; 2, g = A − 2ζB + ζ² B A⁻¹ B (exact
    #: for fibres normal to the mid-surface). The term is (ζκ)²/2 of strain: on the gel
    #: square (0.2 mm, folded to κ ≈ 0.6/mm) it moved μ_c by 4e-5 of μ_c − μ0 and the folded
    #: corners by 0.01 % at 20 % more compile time; on the 0.635 mm PEGDA/PPGDMA strip curled
    #: to 0.31/mm it raised the curvature by 2.6 %, to 1.0 % of the 3D solid's
    #: (2026-12-24, benchmarks/RESULTS.md, "Water on the plate").
    metric_order: int = 1
    #: β of the interior-penalty term β {D} / h θ² / 2, h the smaller of the facet's two
    #: cells' heights over it. With 16 the rimmed square's mu_c − mu0 on 1 mm triangles is
    #: 0.54 % from the 3D solid's converged value, and the butterfly's flat start (small
    #: triangles next to large ones) has no negative eigenvalue; 8 was stable there too
    #: (2026-12-24, benchmarks/RESULTS.md, "The interior penalty's length").
    penalty: float = 16.0
    #: In-plane quadrature of the cells and facets. On the rimmed square (1.0/0.5 mm
    #: triangles) degree 2 moved μ_c by 5e-9 and the folded corners at μ = −0.0112 by
    #: 0.4 µm against degree 4, with the same Newton iterations, 1.45× faster (2026-12-23,
    #: benchmarks/RESULTS.md).
    quadrature_degree: int = 2

    def __post_init__(self) -> None:
        for name in ("z_points", "quadrature_degree"):
            if not getattr(self, name) >= 1:
                raise ValueError(f"plate: {name} must be >= 1, got {getattr(self, name)}")
        if not self.penalty > 0:
            raise ValueError(f"plate: penalty must be > 0, got {self.penalty}")
        if self.metric_order not in (1, 2):
            raise ValueError(f"plate: metric_order must be 1 or 2, got {self.metric_order}")
