"""Settings and records of a load path (no FEniCSx imports: scene files are checked with these).

The load is the solid's continuation parameter: the gels' chemical potential mu (by kT), or a
swelling eigenstretch λs, or a blend s ∈ [0, 1] between two eigenstretch fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ContinuationSettings:
    """Path in mu (by kT) and step control. Either direction works."""

    mu_start: float
    mu_end: float
    step: float = 1e-4  # first |Δmu|
    min_step: float = 1e-7
    max_step: float = 1e-3
    grow: float = 1.5  # step factor after an easy step
    easy_iterations: int = 4  # Newton iterations counted as easy
    check_stability: bool = True
    bisection_tol: float = 1e-6  # width of the final mu bracket of a critical point
    switch_branch: bool = True
    perturbation: float = 0.1  # switching amplitude: max |δu| = perturbation · length_scale
    max_switch_attempts: int = 4
    switch_iterations: int = 80  # descent iterations allowed per switching start
    #: Switch at mu_c + switch_offset·(mu_c − mu_start): far enough past the critical point
    #: for the new branch to be distinct, close enough for the mode to point along it.
    switch_offset: float = 0.1
    #: Newton's absolute tolerance, as a change of mu: converged when |R| is below the
    #: residual a mu change of this size causes (|∂R/∂mu| · mu_tolerance), or on rtol. An
    #: absolute number would sit below the round-off floor of the gel's large, cancelling
    #: mixing and network stresses.
    mu_tolerance: float = 1e-12

    def __post_init__(self) -> None:
        if self.mu_start == self.mu_end:
            raise ValueError(f"the mu path does not move: mu_start = mu_end = {self.mu_start}")
        for name in ("step", "min_step", "max_step", "bisection_tol", "grow", "perturbation",
                     "mu_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.min_step > self.step or self.step > self.max_step:
            raise ValueError(f"need min_step <= step <= max_step, got {self.min_step}, "
                             f"{self.step}, {self.max_step}")


@dataclass
class StepRecord:
    """One converged state on the path (a row of path.csv)."""

    step: int
    mu: float
    dmu: float
    iterations: int
    energy: float  # MPa·mm³
    negative_eigenvalues: int
    lowest_eigenvalue: float = float("nan")  # MPa/mm², nearest zero of K φ = λ M φ
    kind: str = "step"  # step | bisection | switch


@dataclass
class CriticalPoint:
    mu_c: float
    bracket: tuple[float, float]
    found_by: str
    kind: str  # "bifurcation" or "limit point"
    multiplicity: int
    eigenvalues: list[float]  # MPa/mm² at the unstable end of the bracket
    load_alignment: list[float]
    switched: bool = False
    switch_note: str = ""
    mode_files: list[str] = field(default_factory=list)
