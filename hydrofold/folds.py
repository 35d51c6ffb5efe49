"""The designed folds of a plate measured on its deformed state: fold angle and hinge line.

A geometry's ``folds`` (:class:`~hydrofold.geometry.Fold`) name a hinge line and a point on
each side of it. On every recorded state (collective; the same numbers on every rank):

* **Fold angle** (degrees): the rotation between the thickness fibres of the two sides, each
  fitted over a patch of nodes around its side point (:func:`~hydrofold.bilayer.measure.
  section_frame`): 0 flat, ±180° folded flat (the dihedral angle between the panels is 180°
  minus its magnitude). **Sign: positive is a valley seen from the top face** (z = thickness
  of the reference, the film side of a film-on-top stack): the two sides rise towards the
  top face's side, the crease lies below them. Measured as the angle from side L's fibre to
  side R's about the deformed line direction, L being the side on the left of the line
  (looking from its first point to its last), with the sign turned so that a valley counts
  positive.
* **Hinge line** (reference coordinates): along transects across the designed line, the
  point where the fibres' rotation about the line has gone half-way from one side's value to
  the other's. Their signed distances from the designed line (positive to its left) against
  the arc length along it are fitted by a straight line: ``hinge_offset_mm`` is the fit at
  the designed line's middle, ``hinge_angle_deg`` the fit's angle to the designed line
  (positive: turned counter-clockwise). NaN where fewer than two transects turn by
  :data:`MIN_ROTATION` or more.
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx
import numpy as np

from hydrofold.bilayer.measure import section_frame
from hydrofold.geometry import Fold, signed_side

#: Transects across the designed line at which the hinge point is sought.
TRANSECTS = 9
#: Smallest rotation (rad) across a transect for its hinge point to count (below it the
#: half-way point is round-off: a flat plate has no hinge).
MIN_ROTATION = np.radians(1.0)
#: Columns of folds.csv per fold and state, after step, kind, load and fold.
FOLD_COLUMNS = ("angle_deg", "hinge_angle_deg", "hinge_offset_mm")


@dataclass(frozen=True)
class FoldState:
    """One fold on one state (see the module docstring for the conventions)."""

    angle_deg: float
    hinge_angle_deg: float
    hinge_offset_mm: float

    def values(self) -> tuple[float, float, float]:
        return (self.angle_deg, self.hinge_angle_deg, self.hinge_offset_mm)


def measure_fold(u: dolfinx.fem.Function, fold: Fold, patch: float) -> FoldState:
    """Fold angle and hinge line of ``fold`` for the displacement ``u`` (mm); ``patch``
    (mm, about the mesh size): the side points' fibres are fitted over the nodes within
    ``patch`` of them in each direction, the transects' within ``patch``/2. Collective."""
    line = np.asarray(fold.line, dtype=float)
    sides = np.asarray(fold.sides, dtype=float)
    if signed_side(line, sides[:1])[0] < 0:
        sides = sides[::-1]  # sides[0] is the left one
    chord = line[-1] - line[0]
    frames = [section_frame(u, side, chord, patch, 2 * patch) for side in sides]
    left, right = (_unit(f[:, 2]) for f in frames)
    along = _unit(frames[0][:, 0] + frames[1][:, 0])
    rotation = np.arctan2(np.cross(left, right) @ along, left @ right)
    reach = float(np.min(np.abs(signed_side(line, sides))))
    hinge_angle, hinge_offset = _hinge_line(u, line, reach, patch)
    return FoldState(float(-np.degrees(rotation)), hinge_angle, hinge_offset)


def _hinge_line(u: dolfinx.fem.Function, line: np.ndarray, reach: float, patch: float
                ) -> tuple[float, float]:
    """(angle in degrees, offset in mm) of the fitted hinge line against ``line``, from
    :data:`TRANSECTS` transects reaching ``reach`` (mm) to either side."""
    lengths = np.linalg.norm(np.diff(line, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    stations = (np.arange(TRANSECTS) + 0.5) / TRANSECTS * arc[-1]
    offsets = np.array([_hinge_offset(u, line, arc, t, reach, patch) for t in stations])
    ok = np.isfinite(offsets)
    if np.count_nonzero(ok) < 2:
        return float("nan"), float("nan")
    slope, intercept = np.polyfit(stations[ok] - 0.5 * arc[-1], offsets[ok], 1)
    return float(np.degrees(np.arctan(slope))), float(intercept)


def _hinge_offset(u: dolfinx.fem.Function, line: np.ndarray, arc: np.ndarray, t: float,
                  reach: float, patch: float) -> float:
    """Signed distance (mm, positive left) from ``line`` of the hinge point on the transect
    at arc length ``t``: where the fibres' rotation about the line direction is half-way
    between its values at ±``reach``; NaN if the transect's ends carry no fibre or the
    rotation across it is below :data:`MIN_ROTATION`."""
    k = min(int(np.searchsorted(arc, t, side="right")) - 1, len(line) - 2)
    direction = _unit(np.append(line[k + 1] - line[k], 0.0))
    origin = line[k] + (t - arc[k]) * direction[:2]
    normal = np.array([-direction[1], direction[0]])  # to the left
    offsets = np.linspace(-reach, reach, max(int(2 * reach / (0.5 * patch)), 4) + 1)
    angles = np.array([_fibre_angle(u, origin + s * normal, normal, patch) for s in offsets])
    ok = np.isfinite(angles)
    if not (ok[0] and ok[-1]):
        return float("nan")
    s, angle = offsets[ok], np.unwrap(angles[ok])
    if abs(angle[-1] - angle[0]) < MIN_ROTATION:
        return float("nan")
    half = 0.5 * (angle[0] + angle[-1])
    crossing = np.nonzero(np.diff(np.sign(angle - half)))[0]
    if len(crossing) == 0:
        return float("nan")
    i = crossing[len(crossing) // 2]
    return float(s[i] + (half - angle[i]) / (angle[i + 1] - angle[i]) * (s[i + 1] - s[i]))


def _fibre_angle(u: dolfinx.fem.Function, point: np.ndarray, normal: np.ndarray,
                 patch: float) -> float:
    """Tilt (rad) of the thickness fibre at ``point`` in the plane of ``normal`` and z (a
    rotation about the line direction), fitted over the nodes within ``patch``/2 in each
    direction; NaN where they are too few (a hole)."""
    try:
        frame = section_frame(u, point, normal, 0.5 * patch, patch)
    except ValueError:
        return float("nan")
    fibre = frame[:, 2]
    return float(np.arctan2(fibre[:2] @ normal, fibre[2]))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)
