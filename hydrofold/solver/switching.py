"""Branch switching at a bifurcation: push the unstable state off its branch, then descend.

Plain Newton from a pushed state mostly returns to the saddle it started next to; the
inertia-controlled descent of :mod:`hydrofold.solver.descent` lowers Π at every step instead,
so it ends at a minimum unless the push left the unstable direction exactly unexcited. The
pushes are directions in u (by default the sum of the critical modes and its negative),
tried at growing amplitudes; the first start that ends converged with the inertia of the
stable side wins. A start whose descent runs out of iterations while still going downhill
is on its way to a distant state (a subcritical bifurcation: the plate snaps); it may be
continued instead of starting again from a larger push, which would only retrace that way.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from petsc4py import PETSc

from hydrofold.solver.descent import DescentSettings, descend
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.solver.stability import Inertia, TangentAnalysis


@dataclass
class SwitchOutcome:
    """What :func:`switch_branch` did: the first start that reached ``target``'s inertia
    (``switched``), every attempt in words (``note``), the inertia it ended with and the
    descent iterations of the successful start (all starts' in ``total_iterations``).
    ``continued``: the last start's descent ran out of its first iterations and went on (a
    long way down: a snap rather than a branch next to the unstable one)."""

    switched: bool
    note: str
    inertia: Inertia
    iterations: int
    total_iterations: int
    continued: bool = False


def mode_sum_both_signs(modes: Sequence[PETSc.Vec]) -> list[PETSc.Vec]:
    """The default switching pushes: the sum of the critical modes and its negative."""
    combined = modes[0].copy()
    for v in modes[1:]:
        combined.axpy(1.0, v)
    negative = combined.copy()
    negative.scale(-1.0)
    return [combined, negative]


def mode_sum_oriented(modes: Sequence[PETSc.Vec], orientation: PETSc.Vec) -> list[PETSc.Vec]:
    """:func:`mode_sum_both_signs`, the first push the one whose dot product with
    ``orientation`` (:func:`generic_orientation`) is positive: the same side of a pitchfork
    however the eigen-solver signed its modes, which differs with the partition (on 2 ranks
    the symmetric squares took the mirror-image branch of the 1-rank run's)."""
    pushes = mode_sum_both_signs(modes)
    if pushes[0].dot(orientation) < 0:
        pushes.reverse()
    return pushes


def generic_orientation(u, V) -> PETSc.Vec:
    """A fixed vector of the state ``u``'s layout: in its displacement (``V``: its space, or
    the plate's displacement part of it) a smooth function of the position (mm) and the
    component with none of a plate's mirrors or turns, so that a mode and its image under a
    symmetry have different dot products with it; zero in any other part of the state."""
    import dolfinx

    f = dolfinx.fem.Function(u.function_space)
    displacement = f if V is u.function_space else f.sub(0)
    displacement.interpolate(lambda x: np.cos(
        1.234 * x[0] + 2.345 * x[1] + 3.456 * x[2] + 0.789 * np.arange(3)[:, None] + 0.5))
    f.x.scatter_forward()
    return f.x.petsc_vec.copy()


def mode_sum_signed(modes: Sequence[PETSc.Vec], dof: int | None, sign: float,
                    comm) -> list[PETSc.Vec]:
    """:func:`mode_sum_both_signs`, ordered so that the first push moves the degree of
    freedom ``dof`` (a local index of the owned part, None on the ranks that do not own it)
    in the direction of ``sign``: a chosen side of a pitchfork. Where the push moves that
    dof by less than 1e-3 of its largest entry (the mode leaves it still), the order stays."""
    pushes = mode_sum_both_signs(modes)
    value = comm.allreduce(float(pushes[0].array_r[dof]) if dof is not None else 0.0)
    peak = pushes[0].norm(PETSc.NormType.INFINITY)
    if abs(value) >= 1e-3 * peak and value * sign < 0:
        pushes.reverse()
    return pushes


def switch_branch(minimiser: EnergyMinimiser, analysis: TangentAnalysis,
                  unstable: PETSc.Vec, directions: Sequence[PETSc.Vec], base_amplitude: float,
                  attempts: int, target: Inertia, shift: float,
                  descent_iterations: int, continue_iterations: int = 0) -> SwitchOutcome:
    """Descend from ``unstable`` + a·d/max|d| for every push d of ``directions`` and the
    amplitudes a = ``base_amplitude``·2^k (mm), k < ``attempts``, in that order (skipping
    starts where Π is not finite, e.g. J ≤ 1 in a gel), with the load held where it is.
    ``shift``: the descent's first σ (e.g. twice the most negative eigenvalue). A descent
    that reaches ``descent_iterations`` factorisations goes on from where it is for up to
    ``continue_iterations`` more, and is then the last start tried. Leaves ``u`` at the
    winning state, or at the last start's end if none reached ``target``."""
    peaks = [d.norm(PETSc.NormType.INFINITY) for d in directions]
    starts = [(i, base_amplitude * 2.0**k) for k in range(attempts)
              for i in range(len(directions))]
    u = minimiser.u
    notes: list[str] = []
    total = 0
    inertia = target
    for i, amplitude in starts:
        minimiser.set_u(unstable)
        u.x.petsc_vec.axpy(amplitude / peaks[i], directions[i])
        u.x.scatter_forward()
        label = f"push {i + 1} × {amplitude:.3g} mm"
        if not np.isfinite(minimiser.assemble_energy()):
            notes.append(f"{label}: energy not finite")
            continue
        result = descend(minimiser, analysis, shift,
                         DescentSettings(max_iterations=descent_iterations))
        iterations, continued = result.iterations, False
        if result.reason == "DIVERGED_MAX_IT" and continue_iterations:
            notes.append(f"{label}: still descending after {result.iterations}, continued")
            result = descend(minimiser, analysis, shift,
                             DescentSettings(max_iterations=continue_iterations))
            iterations += result.iterations
            continued = True
        total += iterations
        if not result.converged:
            notes.append(f"{label}: {result.reason} after {iterations}")
        else:
            analysis.update()
            inertia = analysis.inertia()
            notes.append(f"{label}: {inertia.negative} negative after {iterations}")
            if inertia.negative == target.negative:
                return SwitchOutcome(True, "; ".join(notes), inertia, iterations, total,
                                     continued)
        if continued:
            break
    return SwitchOutcome(False, "; ".join(notes), inertia, 0, total, continued)
