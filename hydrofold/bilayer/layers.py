"""The PEGDA/PPGDMA layers of the second paper's finite-element models, defined once.

The material names the geometry files give the two layers (:data:`ACTIVE`, the PEGDA that
takes up water and swells; :data:`PASSIVE`, the PPGDMA that does not), the Poisson's ratio of
both rubbers (:data:`PAPER_NU`) and their elastic parameters from a
:class:`~hydrofold.bilayer.analytic.BilayerMaterial` (its E1, E2). Used by the FE strip, the
finite-strain arc, the plates, the water uptake and the sequential actuation. Units: MPa.
"""

from __future__ import annotations

from dataclasses import dataclass

from hydrofold.bilayer.analytic import TABLE1, BilayerMaterial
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
