"""A scene's ``[[measure]]`` tables evaluated on the current state: named columns of numbers.

Each :class:`~hydrofold.scene.Measure` becomes columns of measures.csv, evaluated on every
state a run records (collective: every rank calls, every rank gets the same numbers):

* ``curvature``: ``<name>_curvature_per_mm``, the band's fibre-rotation curvature;
* ``helix``: ``<name>_bending_per_mm``, ``_twist_per_mm``, ``_radius_mm``, ``_pitch_mm``,
  ``_angle_deg`` of the helix the band makes;
* ``centre_curvature``: ``<name>_kappa1_per_mm``, ``_kappa2_per_mm`` (principal, |κ1| ≥ |κ2|)
  and ``_axis_deg`` (the bending axis) of the bottom face at the centre (of the
  mid-surface where the plate's thickness varies).
"""

from __future__ import annotations

from collections.abc import Sequence

from hydrofold.bilayer.measure import Part, curvature_at_centre, principal
from hydrofold.io.plate_view import curvature_field
from hydrofold.scene import Measure


def measure_columns(measures: Sequence[Measure]) -> list[str]:
    """The measures.csv columns of ``measures``, in order."""
    suffixes = {"curvature": ("curvature_per_mm",),
                "helix": ("bending_per_mm", "twist_per_mm", "radius_mm", "pitch_mm",
                          "angle_deg"),
                "centre_curvature": ("kappa1_per_mm", "kappa2_per_mm", "axis_deg")}
    return [f"{m.name}_{suffix}" for m in measures for suffix in suffixes[m.kind]]


def evaluate_measures(measures: Sequence[Measure], body) -> list[float]:
    """The values of :func:`measure_columns` for the displacement ``body.u`` of a solid or a
    plate's thin-solid view (collective)."""
    u = body.u
    values: list[float] = []
    for m in measures:
        if m.kind == "centre_curvature":
            (k1, k2), axis = principal(curvature_at_centre(curvature_field(body),
                                                           m.fit_radius))
            values += [k1, k2, axis]
            continue
        part = Part(m.start, m.end, m.half_width, m.spacing)
        if m.kind == "curvature":
            values.append(part.curvature(u))
        else:
            helix = part.helix(u)
            values += [helix.bending, helix.twist, helix.radius, helix.pitch, helix.angle]
    return values
