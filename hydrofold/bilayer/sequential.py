"""Sequential actuation: a plate whose PEGDA varies in thickness, put into water at t = 0.

Water uptake (:class:`hydrofold.bilayer.diffusion.WaterUptake`) gives λs(x, t) in the PEGDA,
one way: at each output time the eigenstrain field is updated and the equilibrium of the
elastic plate (PEGDA: eigenstrain neo-Hookean, PPGDMA: neo-Hookean, both ν from the scene;
geometrically nonlinear) is found by Newton from the previous time's state (the bilayer has
no inertia: it is quasi-static in t). Parts of the plate (x ranges) report their curvature:
the change of cross-section rotation about y over the part per unit reference length.
Units: mm, MPa, s.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import dolfinx
import numpy as np
from mpi4py import MPI
from scipy.spatial.transform import Rotation

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
from hydrofold.bilayer.diffusion import WaterUptake
from hydrofold.geometry import PlateMesh
from hydrofold.io import atomic
from hydrofold.materials import EigenstrainParameters, ElasticParameters
from hydrofold.model import SwellingSolid, rigid_support
from hydrofold.solver.snes import EnergyMinimiser

#: Poisson's ratio of both rubbers in the paper's FEM ("to approximate incompressibility").
PAPER_NU = 0.49


#: Order in s of the section fits behind :meth:`Part.rates` (cubic: exact to O((κ slab)⁴)).
FRAME_FIT_ORDER = 3
#: Largest condition number of a higher-order section fit's normal matrix (in σ = 2s/slab)
#: before :func:`section_frame` falls back to a lower order in s.
MAX_FIT_CONDITION = 1e6


def section_frame(u: dolfinx.fem.Function, origin, direction, half_width: float,
                  slab: float, order: int = 1) -> np.ndarray:
    """Deformed directors (3, 3) of the section through ``origin`` normal to the in-plane
    unit vector e = ``direction``: columns ∂x/∂s, ∂x/∂Y, ∂x/∂Z at s = Y = Z = 0 (s = (X −
    origin)·e, Y = (X − origin)·n, n = z × e, Z from the bottom face; global components,
    dimensionless). The deformed nodes of
    the slab |s| ≤ slab/2, |Y| ≤ half_width (mm) are fitted (least squares) by an affine map
    of (s, Y, Z) (``order`` 1), or by one affine in (Y, Z) and a polynomial of degree
    ``order`` in s, so that bending and twist along the slab neither tilt nor shorten the
    directors (falling back to lower orders where the slab's nodes cannot carry it).
    Collective; the same value on every rank."""
    V = u.function_space
    n_owned = V.dofmap.index_map.size_local
    X = V.tabulate_dof_coordinates()[:n_owned]
    e, n = _in_plane_basis(direction)
    rel = X - np.array([origin[0], origin[1], 0.0])
    chosen = (np.abs(rel @ e) <= 0.5 * slab + 1e-9) & (np.abs(rel @ n) <= half_width + 1e-9)
    sigma, Y, Z = rel[chosen] @ e / (0.5 * slab), rel[chosen] @ n, X[chosen, 2]
    deformed = X[chosen] + u.x.array.reshape(-1, 3)[:n_owned][chosen]
    across = np.column_stack([np.ones_like(sigma), Y, Z])
    for k in range(order, 0, -1):
        basis = (np.column_stack([across, sigma]) if k == 1 else  # rows 1, Y, Z, σ, ...
                 np.hstack([(sigma**j)[:, None] * across for j in range(k + 1)]))
        normal = V.mesh.comm.allreduce(basis.T @ basis)
        if np.linalg.matrix_rank(normal) == basis.shape[1] and (
                k == 1 or np.linalg.cond(normal) < MAX_FIT_CONDITION):
            rhs = V.mesh.comm.allreduce(basis.T @ deformed)
            frame = np.linalg.solve(normal, rhs)[[3, 1, 2]].T
            frame[:, 0] /= 0.5 * slab  # ∂x/∂σ → ∂x/∂s
            return frame
    raise ValueError(f"too few nodes for a section at {origin} (slab {slab} mm)")


def _in_plane_basis(direction) -> tuple[np.ndarray, np.ndarray]:
    """The unit vector e along ``direction`` and n = z × e (3D, in the plane z = 0)."""
    e = np.array([direction[0], direction[1], 0.0]) / np.hypot(direction[0], direction[1])
    return e, np.array([-e[1], e[0], 0.0])


def section_rotation(u: dolfinx.fem.Function, origin, direction, half_width: float,
                     slab: float) -> float:
    """Rotation (rad) about the in-plane axis n ⟂ e of the material's thickness fibres at
    the section of :func:`section_frame` (positive from +z towards +e): the rotation of
    the fitted map's Z column in the (e, z) plane."""
    fibre = section_frame(u, origin, direction, half_width, slab)[:, 2]
    e, _ = _in_plane_basis(direction)
    return float(np.arctan2(fibre @ e, fibre[2]))


@dataclass(frozen=True)
class HelixShape:
    """A band bent at the rate κ (about its width direction n) and twisted at the rate τ
    (about its axis e), both per unit reference length (1/mm), with no in-plane curvature: a
    line along it stretched by λ is a helix (a circle for τ = 0, a straight line for κ = 0;
    τ < 0: left-handed)."""

    bending: float  # κ, 1/mm
    twist: float  # τ, 1/mm
    stretch: float = 1.0  # λ, deformed over reference length of the line

    @property
    def radius(self) -> float:
        """Helix radius λ|κ|/(κ² + τ²) (mm)."""
        return self.stretch * abs(self.bending) / (self.bending**2 + self.twist**2)

    @property
    def pitch(self) -> float:
        """Rise per turn along the helix axis, 2πλ|τ|/(κ² + τ²) (mm)."""
        return 2 * np.pi * self.stretch * abs(self.twist) / (self.bending**2 + self.twist**2)

    @property
    def angle(self) -> float:
        """Angle (degrees) between the centre line and the helix axis, atan(|κ|/|τ|)."""
        return float(np.degrees(np.arctan2(abs(self.bending), abs(self.twist))))


@dataclass(frozen=True)
class Part:
    """A straight band of the plate (mm): from ``start`` to ``end``, ``half_width`` wide on
    each side; its curvature is the bending about the band's in-plane normal."""

    start: tuple[float, float]
    end: tuple[float, float]
    half_width: float
    spacing: float = 0.5  # mm between the sections; each fits the nodes within ±spacing

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.subtract(self.end, self.start)))

    def _sections(self, u: dolfinx.fem.Function, measure: Callable, **options) -> list:
        """``measure(u, origin, direction, half_width, slab, **options)`` at evenly spaced
        stations from start to end, at most ``spacing`` apart."""
        p0, p1 = np.asarray(self.start, float), np.asarray(self.end, float)
        count = max(2, int(np.ceil(self.length / self.spacing)) + 1)
        return [measure(u, p0 + s * (p1 - p0), p1 - p0, self.half_width, 2 * self.spacing,
                        **options) for s in np.linspace(0.0, 1.0, count)]

    def curvature(self, u: dolfinx.fem.Function) -> float:
        """Total fibre rotation from start to end per unit reference length (1/mm),
        unwrapped section by section (a part may curl past half a turn)."""
        rotations = np.unwrap(self._sections(u, section_rotation))
        return float(rotations[-1] - rotations[0]) / self.length

    def rates(self, u: dolfinx.fem.Function) -> np.ndarray:
        """Mean rotation rates of the band's frame per unit reference length (1/mm), in the
        band's own axes: (twist about e, bending about n, in-plane curvature about the
        normal). Each section's frame is that of its fitted cross-section directors ∂x/∂Y,
        ∂x/∂Z (:func:`_director_frame`); the rates sum the rotation vectors between
        neighbouring sections, so they hold for any large rotation (a helix: :meth:`helix`).
        """
        return _rates([_director_frame(F) for F in self._directors(u)], self.length)

    def _directors(self, u: dolfinx.fem.Function) -> list[np.ndarray]:
        return self._sections(u, section_frame, order=FRAME_FIT_ORDER)

    def helix(self, u: dolfinx.fem.Function) -> HelixShape:
        """The helix of the band's mean bending and twist rates and of its centre line on the
        bottom face (Y = Z = 0), whose mean stretch λ sets the radius and pitch."""
        directors = self._directors(u)
        twist, bending, _ = _rates([_director_frame(F) for F in directors], self.length)
        stretch = np.mean([np.linalg.norm(F[:, 0]) for F in directors])
        return HelixShape(float(bending), float(twist), float(stretch))


def _rates(frames: list[np.ndarray], length: float) -> np.ndarray:
    """Sum of the rotation vectors between neighbouring frames, each in the earlier one's axes,
    over ``length`` (mm): rotation per unit length (1/mm)."""
    steps = [Rotation.from_matrix(a.T @ b).as_rotvec() for a, b in zip(frames, frames[1:])]
    return np.sum(steps, axis=0) / length


def _director_frame(F: np.ndarray) -> np.ndarray:
    """Rotation (3, 3) of a section from its directors F = [∂x/∂s, ∂x/∂Y, ∂x/∂Z]: the
    rotation factor (polar decomposition) of [a × b, a, b], a, b = ∂x/∂Y, ∂x/∂Z, so the
    frame does not depend on which line along the band is taken as its axis."""
    a, b = F[:, 1], F[:, 2]
    w, _, vt = np.linalg.svd(np.column_stack([np.cross(a, b), a, b]))
    return w @ vt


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
        self._target = self.stretch.x.array.copy()
        materials = {"pegda": EigenstrainParameters(material.E1, nu),
                     "ppgdma": ElasticParameters(material.E2, nu)}
        self.solid = SwellingSolid(plate.mesh, plate.cell_tags, plate.materials,
                                   {k: materials[k] for k in plate.materials},
                                   stretch_fields={"pegda": self.stretch})
        z = plate.geometry.interfaces()
        bcs = rigid_support(self.solid.V, (*centre, z[len(z) // 2]), 1.0)
        self.newton = EnergyMinimiser(self.solid.energy, self.solid.u, bcs, prefix=prefix)
        self.records: list[ActuationRecord] = []

    def curvature(self, part: str) -> float:
        return self.parts[part].curvature(self.solid.u)

    def advance_to(self, time: float, first_increment: float = 0.125,
                   max_halvings: int = 8) -> ActuationRecord:
        """Diffuse to ``time`` (s), then move λs there from its last value in increments
        of the blend (starting at ``first_increment``, doubled after an easy Newton solve,
        halved after a failed one; a secant predictor from the last two states); raises
        RuntimeError when an increment below 2^-max_halvings fails."""
        self.water.advance_to(time)
        start = self.stretch.x.array.copy()
        target = self.water.swelling_stretch(dolfinx.fem.Function(self.water.V)).x.array
        done, increment, iterations = 0.0, first_increment, 0
        u = self.solid.u.x.array
        u_saved, velocity = u.copy(), None  # last converged state, du per unit increment
        while done < 1.0:
            step = min(increment, 1.0 - done)
            self.stretch.x.array[:] = start + (done + step) * (target - start)
            if velocity is not None:  # secant predictor along the path in the blend
                u[:] = u_saved + step * velocity
            result = self.newton.solve()
            iterations += result.iterations
            if result.converged:
                velocity = (u - u_saved) / step
                done += step
                u_saved[:] = u
                increment = min(2 * step, 1.0) if result.iterations <= 6 else step
                continue
            u[:] = u_saved
            increment = step / 2
            if increment < 0.5**max_halvings:
                raise RuntimeError(f"t = {time} s: Newton failed ({result.reason}) with the "
                                   f"eigenstretch increment down to {step:.3g}")
        record = ActuationRecord(time, iterations, self.water.mean_concentration(),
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
        self.newton.destroy()
        self.water.destroy()


def write_actuation(out: Path, records: list[ActuationRecord],
                    models: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None,
                    title: str = "") -> None:
    """``actuation.csv`` (time, each part's curvature, PEGDA mean concentration) and
    ``curvature.png`` (each part's |κ| over its last value against time; dashed, the given
    1D models κ(t) of a part's stack, e.g. Eq. 9); rank 0 writes."""
    if MPI.COMM_WORLD.rank != 0 or not records:
        return
    names = list(records[0].curvatures)
    header = ",".join(["time_s", *(f"{n.replace(' ', '_')}_curvature_per_mm" for n in names),
                       "mean_concentration_mol_per_L"])
    rows = [[r.time, *r.curvatures.values(), r.mean_concentration] for r in records]
    atomic.write_text(out / "actuation.csv", "\n".join(
        [header, *(",".join(f"{v:.8g}" for v in row) for row in rows)]) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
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
    atomic.write_with(out / "curvature.png", lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)
