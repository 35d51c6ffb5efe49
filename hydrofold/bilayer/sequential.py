"""Sequential actuation: a plate whose PEGDA varies in thickness, put into water at t = 0.

Water uptake (:class:`hydrofold.bilayer.diffusion.WaterUptake`) gives λs(x, t) in the PEGDA,
one way: at each output time the eigenstrain field is updated and the equilibrium of the
elastic plate (PEGDA: eigenstrain neo-Hookean, PPGDMA: neo-Hookean, both ν from the scene;
geometrically nonlinear) is found by Newton from the previous time's state (the bilayer has
no inertia: it is quasi-static in t). Parts of the plate (bands,
:class:`hydrofold.bilayer.measure.Part`) report their curvature: the change of the section
rotation along the part per unit reference length. Units: mm, MPa, s.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import dolfinx
import numpy as np
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
from hydrofold.bilayer.diffusion import WaterUptake
from hydrofold.bilayer.layers import ACTIVE, PAPER_NU, LayerMaterials
from hydrofold.bilayer.measure import Part
from hydrofold.io.plots import figure, save_figure
from hydrofold.io.tables import write_csv
from hydrofold.loads import StretchBlend
from hydrofold.mesh import PlateMesh
from hydrofold.model import Material
from hydrofold.problem import build_problem
from hydrofold.scene import Support
from hydrofold.solver.continuation import Continuation, ContinuationError
from hydrofold.solver.settings import BlendControl


@dataclass
class ActuationRecord:
    time: float  # s
    newton_iterations: int
    mean_concentration: float  # mol/L over the PEGDA
    curvatures: dict[str, float] = field(default_factory=dict)  # 1/mm, per part


#: Newton's relative tolerance for the sequential solves, tighter than the solver's default
#: (1e-10): a leaf at t = 0.5 s has a soft mode, and solves ending anywhere between 1e-11 and
#: 1e-10 of their first residual (by round-off, on another partition) moved its base
#: curvature by 1.4e-4 relative; at 1e-12 serial and 2-rank runs agree to 8 digits
#: (demos/leaf.py at 1.5 mm, 2026-12-17).
SEQUENTIAL_RTOL = 1e-12


class Actuation:
    """What a water-driven plate does through time, on either model: :meth:`advance_to` a
    time (an :class:`ActuationRecord`, also kept in ``records``), the ``parts``' curvature
    measured on :attr:`displacement` (the 3D solid's, or the plate's thin-solid view)."""

    parts: dict[str, Part]
    records: list[ActuationRecord]

    @property
    def displacement(self) -> dolfinx.fem.Function:
        """The displacement (mm) of the plate's 3D body, for measures and pictures."""
        raise NotImplementedError

    def _move_water_to(self, time: float) -> None:
        """Bring the water to ``time`` (s) and make its λs the load's target."""
        raise NotImplementedError

    def _at_equilibrium(self) -> None:
        """After each converged time, before the parts are measured."""

    #: The water's own state beyond its time (the solid's concentration field), which a
    #: checkpoint keeps; None where the time alone gives it (the plate's exact water).
    water_field: dolfinx.fem.Function | None = None

    def restore(self, time: float) -> None:
        """The water and λs at ``time`` (s), as a converged :meth:`advance_to` left them
        (for a resumed run: its displacement and :attr:`water_field` set before)."""
        raise NotImplementedError

    def advance_to(self, time: float) -> ActuationRecord:
        """Bring the water to ``time`` (s), then move λs there from its last value along the
        blend s ∈ (0, 1] with :class:`~hydrofold.solver.continuation.Continuation` (``path``;
        step control: the ``control`` given, by default first 1/8, doubled after an easy
        Newton solve, halved after a failed one, a secant predictor); raises
        :class:`~hydrofold.solver.continuation.ContinuationError` (the last equilibrium
        kept) when the step falls below its minimum."""
        self._move_water_to(time)
        result = self.path.run(start_converged=True)
        if not result.converged:
            raise ContinuationError(dataclasses.replace(
                result.failure, reason=f"t = {time} s: {result.failure.reason}"))
        self._at_equilibrium()
        record = ActuationRecord(time, result.iterations, self.water.mean_concentration(),
                                 {name: self.curvature(name) for name in self.parts})
        self.records.append(record)
        return record

    def curvature(self, part: str) -> float:
        return self.parts[part].curvature(self.displacement)

    def run(self, times, on_record: Callable[[ActuationRecord], None] | None = None
            ) -> list[ActuationRecord]:
        for t in times:
            record = self.advance_to(float(t))
            if on_record is not None:
                on_record(record)
        return self.records

    def run_with_snapshots(self, times, out: Path, label: str, snapshot_times=()
                           ) -> list[ActuationRecord]:
        """:meth:`run` through ``times`` (s), printing each record (rank 0) and writing
        ``out/snapshot_t<time>s.png`` of the deformed plate at the ``snapshot_times``."""
        from hydrofold.io.render import gather_deformed_grid, render_snapshot

        rank0 = self.displacement.function_space.mesh.comm.rank == 0
        clock = [time.perf_counter()]

        def report(record: ActuationRecord) -> None:
            if rank0:
                values = ", ".join(f"{k} {v:+.4f}/mm" for k, v in record.curvatures.items())
                print(f"t = {record.time:6.1f} s: {values}, mean C "
                      f"{record.mean_concentration:.3f} mol/L ({record.newton_iterations} "
                      f"Newton its, {time.perf_counter() - clock[0]:.1f} s)", flush=True)
            if record.time in snapshot_times:
                grid = gather_deformed_grid(self.displacement)
                if rank0:
                    render_snapshot(out / f"snapshot_t{record.time:05.0f}s.png", grid,
                                    f"{label}, t = {record.time:g} s")
            clock[0] = time.perf_counter()

        return self.run(times, report)


class SequentialActuation(Actuation):
    """Water uptake and the quasi-static shape of ``plate`` through time (the 3D solid).

    ``parts`` maps a name to a reference band (:class:`~hydrofold.bilayer.measure.Part`)
    along which the curvature is reported. The problem comes from
    :func:`hydrofold.problem.build_problem`: ``materials`` (default: PEGDA and PPGDMA of
    ``material``'s E1, E2 with ``nu``), ``support`` (default: the 3-2-1 support at
    ``centre`` (mm) on the middle layer interface). Water enters through ``wet_faces``; the
    λs field moves between two times along a blend stepped by ``control``; ``options``:
    PETSc options of the Newton solver (default: the solver's, with ``snes_rtol``
    :data:`SEQUENTIAL_RTOL`)."""

    def __init__(self, plate: PlateMesh, parts: Mapping[str, Part],
                 material: BilayerMaterial = TABLE1, nu: float = PAPER_NU,
                 centre: tuple[float, float] = (0.0, 0.0), prefix: str = "hydrofold_seq_",
                 *, materials: Mapping[str, Material] | None = None,
                 support: Support | None = None, wet_faces: Sequence[str] = ("top", "bottom"),
                 control: BlendControl = BlendControl(),  # noqa: B008 (frozen)
                 diffusion_steps: int = 40, options: Mapping[str, object] | None = None
                 ) -> None:
        self.plate = plate
        self.parts = dict(parts)
        self.diffusion_steps = diffusion_steps
        self.water = WaterUptake(plate, material, wet_faces=tuple(wet_faces),
                                 prefix=prefix + "water_")
        self.stretch = self.water.swelling_stretch()
        self._target = dolfinx.fem.Function(self.water.V)
        if support is None:
            z = plate.geometry.interfaces()
            support = Support(kind="rigid", centre=centre, z=z[len(z) // 2])
        self.problem = build_problem(
            plate, materials or LayerMaterials.of(material, nu).by_name(), support, prefix,
            options={"snes_rtol": SEQUENTIAL_RTOL, **(options or {})},
            stretch_fields={ACTIVE: self.stretch})
        self.solid, self.newton = self.problem.solid, self.problem.minimiser
        #: The load between two times: the PEGDA's λs blended from the last time's field to
        #: the current one.
        self.blend = StretchBlend(self.solid, [ACTIVE])
        self.path = Continuation(self.solid, self.newton, control.continuation(),
                                 length_scale=plate.geometry.thickness, load=self.blend,
                                 rigid_motions=self.problem.rigid_motions)
        self.records: list[ActuationRecord] = []

    @property
    def displacement(self) -> dolfinx.fem.Function:
        return self.solid.u

    def _move_water_to(self, time: float) -> None:
        """Diffuse to ``time`` (s); the blend (:class:`~hydrofold.loads.StretchBlend`) aims at
        its λs field."""
        self.water.advance_to(time, steps=self.diffusion_steps)
        self.blend.retarget({ACTIVE: self.water.swelling_stretch(self._target).x.array})

    @property
    def water_field(self) -> dolfinx.fem.Function:
        return self.water.C

    def restore(self, time: float) -> None:
        self.water.time = time
        self.blend.retarget({ACTIVE: self.water.swelling_stretch(self._target).x.array})
        self.blend.load = 1.0

    def destroy(self) -> None:
        self.path.destroy()
        self.problem.destroy()
        self.water.destroy()


def write_actuation(out: Path, records: list[ActuationRecord],
                    models: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None,
                    title: str = "") -> None:
    """``actuation.csv`` (time, each part's curvature, PEGDA mean concentration) and
    ``curvature.png`` (each part's |κ| over its last value against time; dashed, the given
    1D models κ(t) of a part's stack, e.g. Eq. 9); rank 0 writes (call on every rank)."""
    if MPI.COMM_WORLD.rank != 0 or not records:
        return
    names = list(records[0].curvatures)
    header = ["time_s", *(f"{n.replace(' ', '_')}_curvature_per_mm" for n in names),
              "mean_concentration_mol_per_L"]
    rows = [[r.time, *r.curvatures.values(), r.mean_concentration] for r in records]
    write_csv(out / "actuation.csv", header, rows)

    fig, ax = figure()
    data = np.array(rows)
    t_fine = np.linspace(0.0, data[-1, 0], 300)
    for k, name in enumerate(names):
        fem = np.abs(data[:, 1 + k])
        ax.plot(data[:, 0], fem / fem[-1], "o-", ms=3, color=f"C{k}", label=f"{name}: FEM")
        if models and name in models:
            model = models[name](t_fine)
            ax.plot(t_fine, model / model[-1], "--", color=f"C{k}", label=f"{name}: 1D model")
    ax.axhline(0.85, color="k", lw=0.5, ls=":")
    ax.set_xlabel("time in water (s)")
    ax.set_ylabel("|κ| / |κ(last time)|")
    ax.set_title(title)
    ax.legend(fontsize=7)
    save_figure(out / "curvature.png", fig)
