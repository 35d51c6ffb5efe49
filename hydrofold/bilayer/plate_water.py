"""Water uptake on the plate model: the PEGDA layers of each stack swell through the thickness.

On the plate (:mod:`hydrofold.plate`) a PEGDA layer is a slice of each cell's stack, with
the stack's through-thickness points in it. The water enters through the layer's wet face
(the plate's bottom or top face) and diffuses across it: the 1D solution of the second
paper's Eq. (3) (:func:`hydrofold.bilayer.analytic.relative_concentration`, exact in time),
no flux where the layer meets the PPGDMA, both faces wet for a layer through the whole
thickness. Its λs = (1 + ΩC)^(1/3) at the points is each kind of stack's eigenstretch
(:meth:`~hydrofold.plate.PlateSolid.retarget`). Diffusion along the plate is left out: a
region's PEGDA swells as an infinite layer of its thickness (the 3D model's water crosses
a step in PEGDA thickness, here it does not). Units: mm, s, mol/L.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import dolfinx
import numpy as np

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerMaterial,
    mean_relative_concentration,
    relative_concentration,
    swelling_stretch,
)
from hydrofold.bilayer.layers import (
    ACTIVE,
    PAPER_NU,
    PLATE_WET_FACES,
    LayerMaterials,
    WetLayer,
    wet_layers,
)
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import (
    SEQUENTIAL_RTOL,
    Actuation,
    ActuationRecord,
    SequentialActuation,
)
from hydrofold.geometry import PlateGeometry
from hydrofold.mesh import mesh_plate
from hydrofold.plate import MidSurface, PlateSolid
from hydrofold.problem import Problem
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.settings import BlendControl, PlateSettings


class PlateWater:
    """The PEGDA's water and eigenstretch in every kind of stack of ``solid`` at a time."""

    def __init__(self, solid: PlateSolid, surface: MidSurface, wet_faces: Sequence[str],
                 material: BilayerMaterial = TABLE1) -> None:
        bad = sorted(set(wet_faces) - set(PLATE_WET_FACES))
        if bad:
            raise ValueError(f"plate: wet faces {bad}: on the plate water enters through "
                             f"{' and '.join(PLATE_WET_FACES)} only")
        self.solid = solid
        self.material = material
        self.time = 0.0
        z_points = solid.settings.z_points
        self.layers = {group: wet_layers(surface.stacks[group[0]], solid.thickness, z_points,
                                         wet_faces)
                       for group in solid.groups}
        comm = solid.mesh.comm
        #: The area of each kind of stack (mm²).
        self.areas = {}
        for i, group in enumerate(solid.groups):
            form = dolfinx.fem.form(dolfinx.fem.Constant(solid.mesh, 1.0) * solid.dx(i + 1))
            self.areas[group] = comm.allreduce(dolfinx.fem.assemble_scalar(form))
        if not self._integral(lambda layer: 1.0) > 0:
            raise ValueError(f"plate: no {ACTIVE} layer takes up water")

    def _integral(self, density) -> float:
        """Σ over the PEGDA layers of their area × thickness × ``density(layer)`` (mm³)."""
        return sum(area * layer.thickness * density(layer)
                   for group, area in self.areas.items() for layer in self.layers[group])

    def _relative(self, layer: WetLayer, time: float) -> np.ndarray:
        return relative_concentration(layer.xi, self.material.D * time / layer.length**2)

    def stretches(self, time: float) -> dict[tuple[int, ...], np.ndarray]:
        """λs at each through-thickness point of every kind of stack at ``time`` (s)."""
        targets = {}
        for group, layers in self.layers.items():
            stretch = np.ones(self.solid.points)
            for layer in layers:
                stretch[layer.points] = swelling_stretch(
                    self.material.C0 * self._relative(layer, time), self.material)
            targets[group] = stretch
        return targets

    def mean_concentration(self) -> float:
        """The PEGDA's mean water concentration (mol/L) at :attr:`time`."""
        D, t = self.material.D, self.time
        taken = self._integral(lambda layer: mean_relative_concentration(D * t / layer.length**2))
        return self.material.C0 * taken / self._integral(lambda layer: 1.0)


#: The plate's discretisation for water-driven plates: 4 points through each layer (2 missed
#: the 51 µm PEGDA's curvature at 2 s by 9 %, 4 within 0.1 % of Eq. 9 at small strain) and
#: the metric to second order in ζ (the 0.635 mm strips curl to κh ≈ 0.2).
WATER_PLATE_SETTINGS = PlateSettings(z_points=4, metric_order=2)


class PlateActuation(Actuation):
    """Water uptake and the quasi-static shape of a plate-model ``problem`` through time:
    what :class:`~hydrofold.bilayer.sequential.SequentialActuation` does on the 3D solid
    (the ``parts``' curvatures measured on the thin-solid view,
    :class:`~hydrofold.io.plate_view.ThinSolid`). ``control``: the blend's step control."""

    def __init__(self, problem: Problem, wet_faces: Sequence[str] = PLATE_WET_FACES,
                 control: BlendControl = BlendControl(),  # noqa: B008 (frozen)
                 material: BilayerMaterial = TABLE1, parts: Mapping[str, Part] | None = None
                 ) -> None:
        from hydrofold.io.plate_view import ThinSolid

        self.problem = problem
        self.parts = dict(parts or {})
        self.solid, self.newton = problem.solid, problem.minimiser
        self.water = PlateWater(self.solid, problem.plate, wet_faces, material)
        self.view = ThinSolid(self.solid, problem.plate.geometry.interfaces())
        self.path = Continuation(self.solid, self.newton, control.continuation(),
                                 length_scale=self.solid.thickness,
                                 rigid_motions=problem.rigid_motions)
        self.records: list[ActuationRecord] = []

    @classmethod
    def of(cls, geometry: PlateGeometry, parts: Mapping[str, Part] | None = None,
           material: BilayerMaterial = TABLE1, nu: float = PAPER_NU,
           settings: PlateSettings = WATER_PLATE_SETTINGS, prefix: str = "hydrofold_seq_",
           centre: tuple[float, float] = (0.0, 0.0)) -> PlateActuation:
        """The plate of ``geometry`` (meshed with triangles, whatever its ``structured``)
        put into water through both faces: PEGDA and PPGDMA of ``material``'s E1, E2 with
        ``nu``, held by the 3-2-1 support at ``centre``, Newton to :data:`SEQUENTIAL_RTOL`."""
        from hydrofold.plate import mesh_midsurface
        from hydrofold.problem import build_plate_problem
        from hydrofold.scene import Support

        triangles = dataclasses.replace(geometry, mesh=dataclasses.replace(
            geometry.mesh, structured=False))
        problem = build_plate_problem(
            mesh_midsurface(triangles), LayerMaterials.of(material, nu).by_name(),
            Support(kind="rigid", centre=centre), prefix, settings=settings,
            options={"snes_rtol": SEQUENTIAL_RTOL})
        return cls(problem, material=material, parts=parts)

    @property
    def displacement(self) -> dolfinx.fem.Function:
        """The thin-solid view's displacement (renewed at each converged time)."""
        return self.view.u

    def _at_equilibrium(self) -> None:
        self.view.update()

    def _move_water_to(self, time: float) -> None:
        """Every stack's λs at ``time`` (s) becomes the blend's target."""
        self.water.time = time
        self.solid.retarget(self.water.stretches(time))

    def restore(self, time: float) -> None:
        self._move_water_to(time)
        self.solid.load = 1.0

    def destroy(self) -> None:
        self.path.destroy()
        self.problem.destroy()


#: The models a water-driven plate runs on (:func:`water_actuation`).
WATER_MODELS = ("plate", "solid")


def water_actuation(geometry: PlateGeometry, parts: Mapping[str, Part], model: str = "plate"
                    ) -> Actuation:
    """The plate of ``geometry`` put into water through both faces, its ``parts`` measured:
    on the plate model (:meth:`PlateActuation.of`) or the 3D solid
    (:class:`~hydrofold.bilayer.sequential.SequentialActuation` on :func:`mesh_plate`)."""
    if model == "plate":
        return PlateActuation.of(geometry, parts)
    if model == "solid":
        return SequentialActuation(mesh_plate(geometry), parts)
    raise ValueError(f"model {model!r}: one of {', '.join(WATER_MODELS)}")
