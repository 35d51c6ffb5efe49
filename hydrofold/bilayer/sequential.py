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
from collections.abc import Callable, Mapping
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
from hydrofold.model import SwellingSolid, rigid_support
from hydrofold.solver.continuation import Continuation, ContinuationError
from hydrofold.solver.settings import ContinuationSettings
from hydrofold.solver.snes import EnergyMinimiser


@dataclass
class ActuationRecord:
    time: float  # s
    newton_iterations: int
    mean_concentration: float  # mol/L over the PEGDA
    curvatures: dict[str, float] = field(default_factory=dict)  # 1/mm, per part


class SequentialActuation:
    """Water uptake and the quasi-static shape of ``plate`` through time.

    ``parts`` maps a name to a reference segment (start, end, half width; points in mm)
    along which the curvature is reported; the rigid motions are removed by the 3-2-1
    support at ``centre`` (mm)."""

    def __init__(self, plate: PlateMesh, parts: Mapping[str, Part],
                 material: BilayerMaterial = TABLE1, nu: float = PAPER_NU,
                 centre: tuple[float, float] = (0.0, 0.0), prefix: str = "hydrofold_seq_"
                 ) -> None:
        self.plate = plate
        self.parts = dict(parts)
        self.water = WaterUptake(plate, material, wet_faces=("top", "bottom"),
                                 prefix=prefix + "water_")
        self.stretch = self.water.swelling_stretch()
        self._target = dolfinx.fem.Function(self.water.V)
        materials = LayerMaterials.of(material, nu).by_name()
        self.solid = SwellingSolid(plate.mesh, plate.cell_tags, plate.materials,
                                   {k: materials[k] for k in plate.materials},
                                   stretch_fields={ACTIVE: self.stretch})
        z = plate.geometry.interfaces()
        bcs = rigid_support(self.solid.V, (*centre, z[len(z) // 2]), 1.0)
        self.newton = EnergyMinimiser(self.solid.energy, self.solid.u, bcs, prefix=prefix)
        #: The load between two times: the PEGDA's λs blended from the last time's field to
        #: the current one.
        self.blend = StretchBlend(self.solid, [ACTIVE])
        self.path = Continuation(self.solid, self.newton, _blend_path(0.125, 8),
                                 length_scale=plate.geometry.thickness, load=self.blend)
        self.records: list[ActuationRecord] = []

    def curvature(self, part: str) -> float:
        return self.parts[part].curvature(self.solid.u)

    def advance_to(self, time: float, first_increment: float = 0.125,
                   max_halvings: int = 8) -> ActuationRecord:
        """Diffuse to ``time`` (s), then move λs there from its last value along the blend
        s ∈ (0, 1] (:class:`~hydrofold.loads.StretchBlend`) with
        :class:`~hydrofold.solver.continuation.Continuation`: steps from
        ``first_increment``, doubled after an easy Newton solve, halved after a failed one,
        a secant predictor from the last two states; raises
        :class:`~hydrofold.solver.continuation.ContinuationError` (the last equilibrium
        kept) when a step below 2^-max_halvings fails."""
        self.water.advance_to(time)
        self.blend.retarget({ACTIVE: self.water.swelling_stretch(self._target).x.array})
        self.path.settings = _blend_path(first_increment, max_halvings)
        result = self.path.run(start_converged=True)
        if not result.converged:
            raise ContinuationError(dataclasses.replace(
                result.failure, reason=f"t = {time} s: {result.failure.reason}"))
        record = ActuationRecord(time, result.iterations, self.water.mean_concentration(),
                                 {name: self.curvature(name) for name in self.parts})
        self.records.append(record)
        return record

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

        rank0 = self.plate.mesh.comm.rank == 0
        clock = [time.perf_counter()]

        def report(record: ActuationRecord) -> None:
            if rank0:
                values = ", ".join(f"{k} {v:+.4f}/mm" for k, v in record.curvatures.items())
                print(f"t = {record.time:6.1f} s: {values}, mean C "
                      f"{record.mean_concentration:.3f} mol/L ({record.newton_iterations} "
                      f"Newton its, {time.perf_counter() - clock[0]:.1f} s)", flush=True)
            if record.time in snapshot_times:
                grid = gather_deformed_grid(self.solid.u)
                if rank0:
                    render_snapshot(out / f"snapshot_t{record.time:05.0f}s.png", grid,
                                    f"{label}, t = {record.time:g} s")
            clock[0] = time.perf_counter()

        return self.run(times, report)

    def destroy(self) -> None:
        self.path.destroy()
        self.newton.destroy()
        self.water.destroy()


def _blend_path(first: float, max_halvings: int) -> ContinuationSettings:
    """The blend's path 0 → 1 between two times for :meth:`SequentialActuation.advance_to`."""
    return ContinuationSettings(
        load_start=0.0, load_end=1.0, load_name="blend", step=first, max_step=1.0,
        min_step=0.5**max_halvings, grow=2.0, easy_iterations=6, predictor="secant",
        check_stability=False, switch_branch=False, load_tolerance=None)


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
