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

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import dolfinx
import numpy as np

from hydrofold.bilayer.diffusion import WaterUptake
from hydrofold.bilayer.model import TABLE1, BilayerMaterial
from hydrofold.geometry import PlateMesh
from hydrofold.materials import EigenstrainParameters, ElasticParameters
from hydrofold.model import SwellingSolid, rigid_support
from hydrofold.solver.snes import EnergyMinimiser

#: Poisson's ratio of both rubbers in the paper's FEM ("to approximate incompressibility").
PAPER_NU = 0.49


def section_rotation(u: dolfinx.fem.Function, x: float, tol: float = 1e-8) -> float:
    """Rotation (rad, about y, positive from +z towards +x) of the material cross-section at
    reference x: direction of the least-squares line through its deformed nodes, as a
    function of their reference height. Collective; the same value on every rank."""
    V = u.function_space
    n_owned = V.dofmap.index_map.size_local
    X = V.tabulate_dof_coordinates()[:n_owned]
    on = np.abs(X[:, 0] - x) < tol
    values = u.x.array.reshape(-1, 3)[:n_owned][on]
    z = X[on, 2]
    xd, zd = X[on, 0] + values[:, 0], z + values[:, 2]
    # Sums for the two fits x_def = a + b z, z_def = c + d z.
    local = np.array([len(z), z.sum(), (z * z).sum(), xd.sum(), (xd * z).sum(), zd.sum(),
                      (zd * z).sum()])
    n, sz, szz, sx, sxz, sd, sdz = V.mesh.comm.allreduce(local)
    if n < 2:
        raise ValueError(f"no cross-section of nodes at x = {x}")
    denominator = n * szz - sz * sz
    b = (n * sxz - sz * sx) / denominator
    d = (n * sdz - sz * sd) / denominator
    return float(np.arctan2(b, d))


@dataclass
class ActuationRecord:
    time: float  # s
    newton_iterations: int
    mean_concentration: float  # mol/L over the PEGDA
    curvatures: dict[str, float] = field(default_factory=dict)  # 1/mm, per part


class SequentialActuation:
    """Water uptake and the quasi-static shape of ``plate`` through time.

    ``parts`` maps a name to the reference x range (mm) whose curvature is reported; the
    rigid motions are removed by the 3-2-1 support at ``centre`` (mm)."""

    def __init__(self, plate: PlateMesh, parts: Mapping[str, tuple[float, float]],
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
        """Total rotation across the part per unit reference length (1/mm), the rotation
        unwrapped through every node section in it (a half may curl past half a turn)."""
        x0, x1 = self.parts[part]
        stations = self._stations(x0, x1)
        rotations = np.unwrap([section_rotation(self.solid.u, x) for x in stations])
        return float(rotations[-1] - rotations[0]) / (stations[-1] - stations[0])

    def _stations(self, x0: float, x1: float) -> np.ndarray:
        """x of the node sections in [x0, x1] (every rank the same)."""
        V = self.solid.V
        x = V.tabulate_dof_coordinates()[: V.dofmap.index_map.size_local, 0]
        local = np.unique(np.round(x[(x >= x0 - 1e-9) & (x <= x1 + 1e-9)], 9))
        return np.unique(np.concatenate(V.mesh.comm.allgather(local)))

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

    def destroy(self) -> None:
        self.newton.destroy()
        self.water.destroy()
