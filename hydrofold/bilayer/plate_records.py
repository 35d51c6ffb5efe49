"""The plate runs' load path and what they record (no FEniCSx imports).

:class:`PlateState` and :class:`BendingResult` are what
:func:`hydrofold.bilayer.plates.run_bending` returns (its path in the PEGDA eigenstretch is
a scene's :class:`hydrofold.scene.EigenstretchLoading`) and what the study and its report
(:mod:`hydrofold.bilayer.plate_study`) read, so the report and its tests need no FE stack.
Units: mm, MPa, mJ.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hydrofold.solver.settings import CriticalPoint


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
