"""Symmetry of a plate: the group its mirror lines (or its n-fold rotation) generate, and
whether the plate has it.

A geometry's ``mesh.symmetry`` lists mirror lines through the origin, as ``"x=0"``, ``"y=0"``,
``"y=x"``, ``"y=-x"`` or the line's direction in degrees from +x. They generate a finite
dihedral group D_n (n mirrors 180/n degrees apart and the rotations by multiples of 360/n).
A chiral plate (a propeller) has rotations only: ``["C3"]`` is the cyclic group C_n of the
turns by multiples of 360/n about the origin. :mod:`hydrofold.mesh` meshes one fundamental
wedge (between two adjacent mirrors; for C_n the wedge of 360/n degrees centred on +y) and
copies its mesh onto the images of the wedge, so the mesh has the group's symmetry exactly and
a symmetric equilibrium path stays symmetric to round-off (its bifurcations are clean). NumPy
only: the geometry files are checked with it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Names of the usual mirror lines and their directions (degrees from +x).
MIRROR_NAMES = {"y=0": 0.0, "x=0": 90.0, "y=x": 45.0, "y=-x": 135.0}


@dataclass(frozen=True)
class GroupElement:
    """A rotation about the origin by ``angle`` degrees, or the reflection about the line
    through the origin at ``angle`` degrees from +x; ``matrix`` (2 × 2) acts on (x, y)."""

    kind: str
    angle: float
    matrix: np.ndarray

    def __str__(self) -> str:
        return (f"rotation by {self.angle:g}°" if self.kind == "rotation"
                else f"reflection about the line at {self.angle:g}°")


@dataclass(frozen=True)
class SymmetryGroup:
    """A dihedral or cyclic group: its elements (the identity first) and the fundamental
    wedge between the directions ``start`` and ``start + opening`` (deg). For a dihedral
    group the wedge's sides lie on mirrors; for a cyclic one its second side is the first
    turned by ``opening``."""

    elements: list[GroupElement]
    start: float
    opening: float


#: ``"C<n>"``: the cyclic group of the turns by multiples of 360/n degrees.
CYCLIC = re.compile(r"^[Cc](\d+)$")


def symmetry_group(spec: Sequence[str | float]) -> SymmetryGroup:
    """The group of a ``mesh.symmetry`` list: mirror lines (:func:`mirror_group`) or one
    ``"C<n>"`` (:func:`rotation_group`). Raises ValueError for anything else."""
    cyclic = [CYCLIC.match(s.replace(" ", "")) for s in spec if isinstance(s, str)]
    cyclic = [m for m in cyclic if m]
    if not cyclic:
        return mirror_group(spec)
    if len(spec) != 1:
        raise ValueError(f"mesh.symmetry: {list(spec)}: a rotation group \"C<n>\" stands "
                         "alone (mirror lines generate their rotations themselves)")
    return rotation_group(int(cyclic[0].group(1)))


def rotation_group(n: int) -> SymmetryGroup:
    """C_n: the turns by multiples of 360/n degrees about the origin; the fundamental wedge
    of 360/n degrees is centred on +y."""
    if not 2 <= n <= 360:
        raise ValueError(f"mesh.symmetry: \"C{n}\": the rotation order must be 2 ... 360")
    elements = [GroupElement("rotation", k * 360.0 / n, rotation(k * 360.0 / n))
                for k in range(n)]
    return SymmetryGroup(elements, 90.0 - 180.0 / n, 360.0 / n)


def mirror_angle(spec: str | float) -> float:
    """Direction (degrees, in [0, 180)) of a mirror line through the origin."""
    if isinstance(spec, str):
        key = spec.replace(" ", "")
        if key in MIRROR_NAMES:
            return MIRROR_NAMES[key]
        try:
            spec = float(key)
        except ValueError:
            raise ValueError(f"mesh.symmetry: {spec!r} is not a mirror line (one of "
                             f"{', '.join(MIRROR_NAMES)} or an angle in degrees)") from None
    if not math.isfinite(spec):
        raise ValueError(f"mesh.symmetry: {spec!r} is not a mirror line angle")
    return float(spec) % 180.0


def cos_sin(degrees: float) -> tuple[float, float]:
    """cos and sin of ``degrees``, exact at multiples of 45° (cos 90° is 0, not 6e-17), so
    that images of mesh nodes on the mirror lines land exactly on them."""
    q = degrees / 45.0
    if abs(q - round(q)) < 1e-12:
        h = math.sqrt(0.5)
        return [(1.0, 0.0), (h, h), (0.0, 1.0), (-h, h), (-1.0, 0.0), (-h, -h), (0.0, -1.0),
                (h, -h)][round(q) % 8]
    return math.cos(math.radians(degrees)), math.sin(math.radians(degrees))


def rotation(degrees: float) -> np.ndarray:
    c, s = cos_sin(degrees)
    return np.array([[c, -s], [s, c]])


def reflection(degrees: float) -> np.ndarray:
    """The reflection about the line through the origin at ``degrees`` from +x."""
    c, s = cos_sin(2.0 * degrees)
    return np.array([[c, s], [s, -c]])


def mirror_group(mirrors: Sequence[str | float]) -> SymmetryGroup:
    """The dihedral group the ``mirrors`` generate (["x=0", "y=x"] gives all of D4: four
    mirrors, four rotations). Raises ValueError when they generate no finite group."""
    angles = {round(mirror_angle(m), 9) % 180.0 for m in mirrors}
    if not angles:
        raise ValueError("mesh.symmetry: no mirror line given")
    while True:  # reflecting mirror b in mirror a gives the mirror 2a − b
        closed = angles | {round((2 * a - b) % 180.0, 9) % 180.0 for a in angles for b in angles}
        if len(closed) > 360:
            raise ValueError(f"mesh.symmetry: the mirror lines {list(mirrors)} generate no "
                             "finite group (their angles must differ by multiples of 180/n "
                             "degrees)")
        if closed == angles:
            break
        angles = closed
    ordered = sorted(angles)
    n = len(ordered)
    opening = 180.0 / n
    if any(abs(a - ordered[0] - k * opening) > 1e-6 for k, a in enumerate(ordered)):
        raise ValueError(f"mesh.symmetry: the mirror lines {list(mirrors)} generate no "
                         "finite group")
    elements = [GroupElement("rotation", k * 360.0 / n, rotation(k * 360.0 / n))
                for k in range(n)]
    elements += [GroupElement("reflection", a, reflection(a)) for a in ordered]
    return SymmetryGroup(elements, ordered[0], opening)


def image_misfit(curve: np.ndarray, candidates: Sequence, element: GroupElement) -> float:
    """Smallest distance (mm), over ``candidates`` (objects with ``distance(xy)``), of the
    farthest point of the closed ``curve`` (k × 2) mapped by ``element``."""
    mapped = curve @ element.matrix.T
    return min(float(np.max(c.distance(mapped))) for c in candidates)


def wedge_polygon(group: SymmetryGroup, radius: float) -> list[tuple[float, float]]:
    """Corners of a polygon that holds the disk sector of ``radius`` between the group's
    fundamental directions, its two straight sides exactly on the mirror lines (for C_n the
    second is the first turned by 360/n; a half plane's straight side for D1 and C2)."""
    m = max(1, math.ceil(group.opening / 45.0))
    outer = radius / math.cos(math.radians(group.opening / (2 * m)))
    arc = []
    for k in range(m + 1):
        c, s = cos_sin(group.start + k * group.opening / m)
        r = radius if k in (0, m) else outer
        arc.append((r * c, r * s))
    if abs(group.opening - 180.0) < 1e-9:
        return arc
    return [(0.0, 0.0), *arc]


def in_wedge(group: SymmetryGroup, points: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether all ``points`` (k × 2, mm) lie in the group's closed fundamental wedge (to
    ``tol`` mm)."""
    points = np.asarray(points, dtype=float)
    first = np.array(cos_sin(group.start))
    last = np.array(cos_sin(group.start + group.opening))
    inside = first[0] * points[:, 1] - first[1] * points[:, 0] > -tol
    if group.opening < 180.0 - 1e-9:
        inside &= points[:, 0] * last[1] - points[:, 1] * last[0] > -tol
    return bool(np.all(inside))
