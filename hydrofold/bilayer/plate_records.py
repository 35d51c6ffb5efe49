"""The plate runs' load path and what they record (no FEniCSx imports).

:class:`PlateLoading` is the path in the PEGDA eigenstretch λs of
:func:`hydrofold.bilayer.plates.run_bending`; :class:`PlateState` and :class:`BendingResult`
are what a run returns and what the study and its report
(:mod:`hydrofold.bilayer.plate_study`) read, so the report and its tests need no FE stack.
Units: mm, MPa, mJ.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hydrofold.bilayer.analytic import TABLE1, swelling_stretch
from hydrofold.solver.settings import ContinuationSettings, CriticalPoint


@dataclass(frozen=True)
class PlateLoading:
    """The path in λs and its step control (λs − 1 is ~0.2 at the paper's swelling)."""

    stretch_end: float = float(swelling_stretch(TABLE1.C0, TABLE1))
    step: float = 0.004
    max_step: float = 0.02
    min_step: float = 1e-6
    bisection_tol: float = 1e-5
    perturbation: float = 0.1  # switching amplitude, in plate thicknesses
    max_switch_attempts: int = 2  # amplitudes ×1, ×2, each sign

    def settings(self) -> ContinuationSettings:
        return ContinuationSettings(
            mu_start=1.0, mu_end=self.stretch_end, step=self.step, max_step=self.max_step,
            min_step=self.min_step, bisection_tol=self.bisection_tol,
            perturbation=self.perturbation, max_switch_attempts=self.max_switch_attempts)


@dataclass
class PlateState:
    """One converged state: λs, curvature tensor at the centre (1/mm), energy (mJ)."""

    stretch: float
    kind: str
    negative_eigenvalues: int
    curvatures: tuple[float, float]  # principal, |κ1| ≥ |κ2|
    axis_deg: float  # direction of the bending axis (the κ2 direction), degrees in [0, 180)
    energy: float


@dataclass
class BendingResult:
    """A run to the final swelling: its path, critical points and final state."""

    states: list[PlateState]
    critical: list[CriticalPoint] = field(default_factory=list)
    #: The axis bending was imposed about (degrees from +x), None for the free run.
    constrained_axis_deg: float | None = None
    failure: str | None = None  # why the path stopped short of the final swelling
    #: An imposed run's final state with the held points let go (see
    #: :func:`hydrofold.bilayer.plates.release`); None if that did not converge or the run
    #: is free.
    released: PlateState | None = None

    @property
    def final(self) -> PlateState:
        return self.states[-1]
