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
from collections.abc import Sequence
from dataclasses import dataclass

import dolfinx
import numpy as np

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerMaterial,
    mean_relative_concentration,
    relative_concentration,
    swelling_stretch,
)
from hydrofold.bilayer.layers import ACTIVE
from hydrofold.bilayer.sequential import ActuationRecord
from hydrofold.plate import MidSurface, PlateSolid, Slice
from hydrofold.problem import Problem
from hydrofold.solver.continuation import Continuation, ContinuationError
from hydrofold.solver.settings import BlendControl

#: The faces of a plate through which water can enter on the plate model.
PLATE_WET_FACES = ("top", "bottom")


@dataclass(frozen=True)
class WetLayer:
    """A PEGDA slice of a stack and where its water comes from: its points' indices among
    the stack's, their ξ (0 at the dry side or the middle, 1 at a wet face) and the
    diffusion length h (mm: the slice's thickness, or half of it when both faces are wet)."""

    points: np.ndarray
    xi: np.ndarray
    length: float
    thickness: float


def wet_layers(stack: Sequence[Slice], thickness: float, z_points: int,
               wet_faces: Sequence[str]) -> list[WetLayer]:
    """The PEGDA slices of ``stack`` (z_points Gauss–Legendre points each, as the plate's)
    with their wet faces; ValueError for a PEGDA slice that touches no wet face."""
    gauss, _ = np.polynomial.legendre.leggauss(z_points)
    layers = []
    for i, piece in enumerate(stack):
        if piece.material != ACTIVE:
            continue
        h = piece.z1 - piece.z0
        z = piece.z0 + 0.5 * h * (1 + gauss)
        bottom = "bottom" in wet_faces and abs(piece.z0) < 1e-12
        top = "top" in wet_faces and abs(piece.z1 - thickness) < 1e-12
        if bottom and top:
            xi, length = np.abs(z - 0.5 * (piece.z0 + piece.z1)) / (0.5 * h), 0.5 * h
        elif bottom:
            xi, length = (piece.z1 - z) / h, h
        elif top:
            xi, length = (z - piece.z0) / h, h
        else:
            raise ValueError(f"plate: the {ACTIVE} layer at z = {piece.z0:g}-{piece.z1:g} mm "
                             f"touches no wet face ({', '.join(wet_faces)}); on the plate "
                             "water enters through the bottom and top faces only")
        layers.append(WetLayer(np.arange(i * z_points, (i + 1) * z_points), xi, length, h))
    return layers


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
        #: The PEGDA volume of each kind of stack (mm³): its area times its PEGDA thickness.
        self.volumes = {}
        for i, group in enumerate(solid.groups):
            form = dolfinx.fem.form(dolfinx.fem.Constant(solid.mesh, 1.0) * solid.dx(i + 1))
            area = comm.allreduce(dolfinx.fem.assemble_scalar(form))
            self.volumes[group] = area * sum(layer.thickness for layer in self.layers[group])
        if not sum(self.volumes.values()) > 0:
            raise ValueError(f"plate: no {ACTIVE} layer takes up water")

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
        total = sum(self.volumes.values())
        taken = sum(self.volumes[group] / sum(l.thickness for l in layers)
                    * sum(layer.thickness * mean_relative_concentration(
                        self.material.D * self.time / layer.length**2) for layer in layers)
                    for group, layers in self.layers.items() if layers)
        return self.material.C0 * taken / total


class PlateActuation:
    """Water uptake and the quasi-static shape of a plate-model ``problem`` through time:
    the interface of :class:`~hydrofold.bilayer.sequential.SequentialActuation` that
    :mod:`hydrofold.run` steps (``solid``, ``newton``, ``water``, :meth:`advance_to`)."""

    def __init__(self, problem: Problem, wet_faces: Sequence[str],
                 control: BlendControl = BlendControl(),  # noqa: B008 (frozen)
                 material: BilayerMaterial = TABLE1) -> None:
        self.problem = problem
        self.solid, self.newton = problem.solid, problem.minimiser
        self.water = PlateWater(self.solid, problem.plate, wet_faces, material)
        self.path = Continuation(self.solid, self.newton, control.continuation(),
                                 length_scale=self.solid.thickness,
                                 rigid_motions=problem.rigid_motions)
        self.records: list[ActuationRecord] = []

    def advance_to(self, time: float) -> ActuationRecord:
        """Move every stack's λs from its last value to that at ``time`` (s) along the blend
        s ∈ (0, 1]; raises :class:`~hydrofold.solver.continuation.ContinuationError` (the
        last equilibrium kept) when the step falls below its minimum."""
        self.water.time = time
        self.solid.retarget(self.water.stretches(time))
        result = self.path.run(start_converged=True)
        if not result.converged:
            raise ContinuationError(dataclasses.replace(
                result.failure, reason=f"t = {time} s: {result.failure.reason}"))
        record = ActuationRecord(time, result.iterations, self.water.mean_concentration())
        self.records.append(record)
        return record

    def destroy(self) -> None:
        self.path.destroy()
        self.problem.destroy()
