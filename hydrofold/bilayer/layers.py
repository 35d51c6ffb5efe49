"""The PEGDA/PPGDMA layers of the second paper's finite-element models, defined once.

The material names the geometry files give the two layers (:data:`ACTIVE`, the PEGDA that
takes up water and swells; :data:`PASSIVE`, the PPGDMA that does not), the Poisson's ratio of
both rubbers (:data:`PAPER_NU`) and their elastic parameters from a
:class:`~hydrofold.bilayer.analytic.BilayerMaterial` (its E1, E2). Used by the FE strip, the
finite-strain arc, the plates, the water uptake and the sequential actuation. Units: MPa.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
from hydrofold.geometry import Slice
from hydrofold.materials import EigenstrainParameters, ElasticParameters

#: Poisson's ratio of both rubbers in the paper's ABAQUS model ("to approximate the
#: incompressible behaviour of rubbers").
PAPER_NU = 0.49
#: Material names of the swelling PEGDA and the passive PPGDMA in the geometry files.
ACTIVE, PASSIVE = "pegda", "ppgdma"


@dataclass(frozen=True)
class LayerMaterials:
    """PEGDA (active, swells) and PPGDMA (passive) as neo-Hookean solids, E in MPa."""

    active: ElasticParameters
    passive: ElasticParameters

    @classmethod
    def of(cls, material: BilayerMaterial = TABLE1, nu: float = PAPER_NU) -> LayerMaterials:
        """E1 (PEGDA), E2 (PPGDMA) of the analytic model's material (Table 1) with Poisson's
        ratio ``nu``."""
        return cls(ElasticParameters(material.E1, nu), ElasticParameters(material.E2, nu))

    def by_name(self) -> dict[str, EigenstrainParameters | ElasticParameters]:
        """The parameters by layer material name, the PEGDA with its eigenstretch (λs = 1 to
        start): the ``materials`` of :class:`hydrofold.model.SwellingSolid`."""
        return {ACTIVE: EigenstrainParameters(self.active.E, self.active.nu),
                PASSIVE: self.passive}


#: The faces of a plate through which water enters on the plate model.
PLATE_WET_FACES = ("top", "bottom")


@dataclass(frozen=True)
class WetLayer:
    """A PEGDA layer of a plate-model stack (adjacent PEGDA slices are one layer) and where
    its water comes from: its through-thickness points (indices among the stack's), their
    ξ (0 at the dry side, or the middle when both faces are wet; 1 at a wet face), the
    diffusion length (mm: the layer's thickness, or half of it when both faces are wet) and
    its thickness (mm)."""

    points: np.ndarray
    xi: np.ndarray
    length: float
    thickness: float


def wet_layers(stack: Sequence[Slice], thickness: float, z_points: int,
               wet_faces: Sequence[str]) -> list[WetLayer]:
    """The PEGDA layers of ``stack`` (z_points Gauss–Legendre points per slice, as the plate
    model's) with their wet faces, the plate's bottom (z = 0) and top (z = ``thickness``);
    ValueError for a PEGDA layer that touches no wet face."""
    gauss, _ = np.polynomial.legendre.leggauss(z_points)
    runs: list[list[int]] = []
    for i, piece in enumerate(stack):
        if piece.material == ACTIVE:
            if runs and runs[-1][-1] == i - 1:
                runs[-1].append(i)
            else:
                runs.append([i])
    layers = []
    for run in runs:
        z0, z1 = stack[run[0]].z0, stack[run[-1]].z1
        h = z1 - z0
        z = np.concatenate([stack[i].z0 + 0.5 * (stack[i].z1 - stack[i].z0) * (1 + gauss)
                            for i in run])
        bottom = "bottom" in wet_faces and abs(z0) < 1e-12
        top = "top" in wet_faces and abs(z1 - thickness) < 1e-12
        if bottom and top:
            xi, length = np.abs(z - 0.5 * (z0 + z1)) / (0.5 * h), 0.5 * h
        elif bottom:
            xi, length = (z1 - z) / h, h
        elif top:
            xi, length = (z - z0) / h, h
        else:
            raise ValueError(f"the {ACTIVE} layer at z = {z0:g}-{z1:g} mm touches no wet "
                             f"face ({', '.join(wet_faces)}); on the plate model water "
                             f"enters through the {' and '.join(PLATE_WET_FACES)} faces")
        points = np.concatenate([np.arange(i * z_points, (i + 1) * z_points) for i in run])
        layers.append(WetLayer(points, xi, length, h))
    return layers
