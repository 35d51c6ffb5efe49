"""PEGDA/PPGDMA (hydrophilic/hydrophobic) bilayers of the second paper: the analytic
diffusion–bending model (:mod:`.analytic`), inverse design (:mod:`.design`) and figures."""

from hydrofold.bilayer.analytic import (
    TABLE1,
    BilayerInputError,
    BilayerMaterial,
    actuation_time,
    blocked_force,
    blocked_moment,
    concentration,
    curvature,
    final_curvature,
    mean_swelling_stretch,
    swelling_stretch,
    swelling_stretch_profile,
)

__all__ = [
    "TABLE1",
    "BilayerInputError",
    "BilayerMaterial",
    "actuation_time",
    "blocked_force",
    "blocked_moment",
    "concentration",
    "curvature",
    "final_curvature",
    "mean_swelling_stretch",
    "swelling_stretch",
    "swelling_stretch_profile",
]
