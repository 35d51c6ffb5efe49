"""Layered plates as data: shapes in the plane, holes, rims, regions, layers, mesh sizes.

NumPy and shapely (no gmsh, no dolfinx), so scene and geometry files are checked on any
Python; containment, overlaps and distances go through shapely. Outlines, holes, region
shapes and beam paths may come from drawings (:mod:`hydrofold.drawing`).
:mod:`hydrofold.mesh` turns a :class:`PlateGeometry` into a dolfinx mesh. Lengths in mm.

A plate is a 2D outline with holes, extruded into a stack of layers (bottom first).

Shapes are circles, rectangles, ellipses, polygons and regular polygons; a hole or a region
may carry a :class:`Pattern` (copies turned about a centre, or moved along a row). A
:class:`PlateGeometry` expands them once, when it is made: its ``outline``, ``holes`` and
``regions`` hold plain circles, rectangles, ellipses and polygons only (a regular polygon
becomes the polygon of its corners, a patterned entry its named copies), so everything that
reads a geometry sees plain shapes.

Named curves: ``outline``, each straight side of the outline (``x_min`` ... or ``edge0`` ...),
every hole by its name, and ``holes`` (all holes). A rim stands for the rolled edge ("tube")
of the first paper, in one of two models: a *beam* of a stated :class:`Section` along named
curves or an open ``path`` (:class:`Rim`; its energy is :func:`hydrofold.energy.
beam_energy_density`), or a *band*, the cells whose centre lies within ``width`` (in the
plane) of the curves, through the whole stack, made of the rim material. The mesh is refined
to ``rim_size`` along rims, beam paths, holes and region boundaries (unstructured meshes).

A region (``[[regions]]``: a shape in the plane and a layer → material map) gives the layers
of the cells whose centre lies inside it other materials: a different stack there, e.g. gel
and film swapped along a valley fold. Stacks keep their layer thicknesses, so the mesh stays
one extrusion; the region's boundary follows the cells (align the mesh with it, or set
``mesh.conform_regions``: the 2D mesh then has the regions' boundaries as lines, so oblique
stripes or curved regions are exact on an unstructured mesh).

Cell tags: layer i (0-based, bottom first) has tag ``i + 1``; in region r, ``REGION_TAG +
10 r + i``; rim j overrides both with ``RIM_TAG + j``. Facet tags: ``bottom``, ``top``,
and the side faces of each named curve (:meth:`PlateGeometry.facet_tags`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import shapely

from hydrofold.config import ConfigError, choice, from_table, load_toml, positive
from hydrofold.drawing import resolve_drawings
from hydrofold.symmetry import SymmetryGroup, image_misfit, in_wedge, symmetry_group

RIM_TAG = 100
REGION_TAG = 1000
FACET_BOTTOM, FACET_TOP, FACET_OUTLINE, FACET_HOLE, FACET_EDGE = 1, 2, 3, 10, 1000
FACET_PATH = 2000
#: Side names of a rectangle outline, in the order of Shape.polyline().
RECTANGLE_SIDES = ("y_min", "x_max", "y_max", "x_min")


# -- 2D shapes --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Pattern:
    """Copies of a hole or a region (``pattern = {...}`` in its table); copy i is named
    ``{name}{i}``, i = 0 ... count - 1, in this order.

    * ``rotate``: copy i is turned by ``i * angle / count`` degrees (counter-clockwise) about
      ``center`` (mm, default origin): ``angle = 360`` (the default) spreads the copies
      evenly round it.
    * ``row``: copy i is moved by ``i * step`` (mm), or with ``centered`` by
      ``(i - (count - 1) / 2) * step``: a row symmetric about the shape as written.

    Copy 0 of a ``rotate`` or uncentred ``row`` pattern is the shape as written.
    """

    kind: str = choice(("rotate", "row"))
    count: int = positive()
    center: tuple[float, float] | None = None
    angle: float | None = None
    step: tuple[float, float] | None = None
    centered: bool = False

    def __post_init__(self) -> None:
        if self.kind == "rotate" and (self.step is not None or self.centered):
            raise ValueError("pattern: step and centered are keys of row patterns, not rotate")
        if self.kind == "row" and (self.center is not None or self.angle is not None):
            raise ValueError("pattern: center and angle are keys of rotate patterns, not row")
        if self.kind == "row" and self.step is None:
            raise ValueError("pattern.step: a row needs step = [dx, dy] (mm), the move from "
                             "one copy to the next")
        if self.kind == "row" and self.count > 1 and self.step == (0.0, 0.0):
            raise ValueError("pattern.step: a row of several copies needs a step other than "
                             "[0, 0] (mm)")
        if self.kind == "rotate" and self._coinciding() is not None:
            raise ValueError(f"pattern.angle: {self.turn:g} degrees over {self.count} copies "
                             f"puts copy {self._coinciding()} on top of copy 0")

    def _coinciding(self) -> int | None:
        """The first copy of a ``rotate`` pattern turned by whole turns, if any."""
        for i in range(1, self.count):
            rest = (i * self.turn / self.count) % 360.0
            if min(rest, 360.0 - rest) < 1e-9:
                return i
        return None

    @property
    def turn(self) -> float:
        """Degrees the ``rotate`` copies divide evenly (``angle``, default 360)."""
        return 360.0 if self.angle is None else self.angle

    def place(self, shape: Shape) -> list[Shape]:
        """The ``count`` placed copies of ``shape``, as plain shapes (names unchanged)."""
        if self.kind == "rotate":
            center = self.center or (0.0, 0.0)
            return [shape.turned(i * self.turn / self.count, center) for i in range(self.count)]
        first = -(self.count - 1) / 2 if self.centered else 0.0
        dx, dy = self.step or (0.0, 0.0)
        return [shape.moved(((first + i) * dx, (first + i) * dy)) for i in range(self.count)]


@dataclass(frozen=True)
class Shape:
    """A closed curve in the plane (mm). ``kind`` picks the form; unused keys must be absent.

    * ``circle``: ``center``, ``radius``
    * ``rectangle``: ``center`` (default origin), ``width``, ``height``
    * ``polygon``: ``points`` (counter-clockwise or not, not self-intersecting); with
      ``repeat = n`` the points are followed by their copies turned by 360 k / n degrees
      (k = 1 ... n - 1) about ``center``: a polygon of n-fold symmetry given by one period
    * ``regular_polygon``: ``sides`` (>= 3), ``circumradius`` (centre to corner), ``center``
      (default origin), ``rotation`` (degrees from +x to the first corner, default 90: a
      corner on +y); corners counter-clockwise. It is the polygon of its corners everywhere
    * ``ellipse``: ``center``, ``width``, ``height`` (full axes along x, y)

    ``pattern`` (holes only): copies of the hole, see :class:`Pattern`.
    """

    kind: str = choice(("circle", "rectangle", "polygon", "regular_polygon", "ellipse"))
    name: str = ""
    center: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    width: float = 0.0
    height: float = 0.0
    points: list[tuple[float, float]] = field(default_factory=list)
    repeat: int | None = None
    sides: int = 0
    circumradius: float = 0.0
    rotation: float | None = None
    pattern: Pattern | None = None

    def __post_init__(self) -> None:
        label = f"{self.kind} {self.name!r}" if self.name else self.kind
        if self.kind == "circle" and not self.radius > 0:
            raise ValueError(f"{label}: radius must be > 0, got {self.radius}")
        if self.kind in ("rectangle", "ellipse") and not (self.width > 0 and self.height > 0):
            raise ValueError(f"{label}: width and height must be > 0, got "
                             f"{self.width}, {self.height}")
        if self.kind == "regular_polygon":
            _check_regular_polygon(self, label)
        elif self.sides or self.circumradius or self.rotation is not None:
            raise ValueError(f"{label}: sides, circumradius and rotation are keys of "
                             "regular_polygon shapes")
        if self.repeat is not None and (self.kind != "polygon" or self.repeat < 1):
            raise ValueError(f"{label}: repeat is a key of polygon shapes and must be >= 1, "
                             f"got {self.repeat}")
        if self.kind == "polygon":
            corners = self.polyline()
            if len(corners) < 3:
                raise ValueError(f"{label}: needs at least 3 points, got {len(corners)}")
            polygon = shapely.Polygon(corners)
            if not shapely.is_valid(polygon):
                raise ValueError(f"{label}: its sides cross or touch each other "
                                 f"({shapely.is_valid_reason(polygon)})")
            if abs(signed_area(corners)) <= 0:
                raise ValueError(f"{label}: points enclose no area")

    def polyline(self, segments: int = 256) -> np.ndarray:
        """Closed polyline (n, 2) tracing the curve; exact for polygons and rectangles."""
        cx, cy = self.center
        if self.kind == "circle":
            t = np.linspace(0, 2 * np.pi, segments, endpoint=False)
            return np.column_stack([cx + self.radius * np.cos(t), cy + self.radius * np.sin(t)])
        if self.kind == "ellipse":
            t = np.linspace(0, 2 * np.pi, segments, endpoint=False)
            return np.column_stack([cx + self.width / 2 * np.cos(t),
                                    cy + self.height / 2 * np.sin(t)])
        if self.kind == "rectangle":
            w, h = self.width / 2, self.height / 2
            return np.array([[cx - w, cy - h], [cx + w, cy - h],
                             [cx + w, cy + h], [cx - w, cy + h]])
        if self.kind == "regular_polygon":
            rotation = 90.0 if self.rotation is None else self.rotation
            return _turn(_mirrored_corners(self.sides, self.circumradius), rotation,
                         (0.0, 0.0)) + np.array([cx, cy])
        points = np.asarray(self.points, dtype=float).reshape(-1, 2)
        repeat = self.repeat or 1
        return np.concatenate([_turn(points, 360.0 * k / repeat, self.center)
                               for k in range(repeat)])

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """In-plane distance (mm) of points (n, 2) to the curve."""
        xy = np.atleast_2d(xy)[:, :2]
        if self.kind == "circle":
            return np.abs(np.linalg.norm(xy - np.asarray(self.center), axis=1) - self.radius)
        return polyline_distance(self.polyline(1024), xy)

    def area(self) -> float:
        """Enclosed area (mm²)."""
        if self.kind == "circle":
            return math.pi * self.radius**2
        if self.kind == "ellipse":
            return math.pi * self.width * self.height / 4
        return abs(signed_area(self.polyline()))

    def plain(self) -> Shape:
        """The same curve as a circle, rectangle, ellipse or polygon, without a pattern: a
        regular or repeated polygon becomes the polygon of its corners (same order)."""
        if self.kind == "regular_polygon" or (self.kind == "polygon" and self.repeat):
            return Shape(kind="polygon", name=self.name, points=_point_list(self.polyline()))
        return replace(self, pattern=None) if self.pattern else self

    def copies(self) -> list[Shape]:
        """The plain holes this hole stands for: itself, or its pattern's copies named
        ``{name}{i}``."""
        if self.pattern is None:
            return [self.plain()]
        if not self.name:
            raise ValueError("holes: a hole with a pattern needs a name (its copies are named "
                             "name0, name1, ...)")
        return [replace(copy, name=f"{self.name}{i}")
                for i, copy in enumerate(self.pattern.place(self.plain()))]

    def turned(self, degrees: float, center: tuple[float, float]) -> Shape:
        """The plain shape turned by ``degrees`` (counter-clockwise) about ``center`` (mm):
        circles and ellipses move their centre, polygons their points; a rectangle turned by
        other than whole turns becomes a polygon. Ellipses turn by multiples of 180° only."""
        shape = self.plain()
        if degrees % 360 == 0:
            return shape
        if shape.kind == "ellipse" and degrees % 180 != 0:
            raise ValueError(f"pattern: an ellipse turns by multiples of 180 degrees only (its "
                             f"axes stay along x and y), got {degrees:g}")
        if shape.kind in ("circle", "ellipse"):
            (center_turned,) = _point_list(_turn(np.array([shape.center]), degrees, center))
            return replace(shape, center=center_turned)
        return Shape(kind="polygon", name=shape.name,
                     points=_point_list(_turn(shape.polyline(), degrees, center)))

    def moved(self, offset: tuple[float, float]) -> Shape:
        """The plain shape moved by ``offset`` (mm)."""
        shape = self.plain()
        if offset == (0.0, 0.0):
            return shape
        if shape.kind == "polygon":
            return replace(shape, points=_point_list(shape.polyline() + np.asarray(offset)))
        return replace(shape, center=(shape.center[0] + offset[0], shape.center[1] + offset[1]))


def _check_regular_polygon(shape: Shape, label: str) -> None:
    if isinstance(shape.sides, bool) or not isinstance(shape.sides, int) or shape.sides < 3:
        raise ValueError(f"{label}: sides must be an integer >= 3, got {shape.sides!r}")
    if not shape.circumradius > 0:
        raise ValueError(f"{label}: circumradius must be > 0 (mm), got {shape.circumradius}")
    if shape.points or shape.radius or shape.width or shape.height or shape.repeat:
        raise ValueError(f"{label}: keys are sides, circumradius, center and rotation "
                         "(points, radius, width, height and repeat are not used)")


def _mirrored_corners(sides: int, radius: float) -> np.ndarray:
    """Corners (sides × 2, mm) of a regular polygon about the origin, the first on +x, in
    counter-clockwise order, exactly mirror-symmetric about the x axis (corner k and corner
    sides − k are computed from the same angle, ±), so that a symmetric mesh stays exactly
    symmetric and a symmetric state is not seeded off its symmetry by round-off."""
    corners = []
    for k in range(sides):
        turns = (k if k <= sides / 2 else k - sides) / sides  # in (−1/2, 1/2]
        c, s = _cos_sin(360.0 * abs(turns))
        corners.append((radius * c, radius * math.copysign(s, turns) if s else 0.0))
    return np.array(corners)


def _cos_sin(degrees: float) -> tuple[float, float]:
    """cos and sin of an angle in degrees, exact for multiples of 90°."""
    quarter = degrees / 90.0
    if quarter == round(quarter):
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(round(quarter)) % 4]
    a = math.radians(degrees)
    return math.cos(a), math.sin(a)


def _turn(points: np.ndarray, degrees: float, center: tuple[float, float]) -> np.ndarray:
    """Points (n, 2) turned by ``degrees`` counter-clockwise about ``center`` (mm)."""
    if degrees % 360 == 0:
        return points
    c, s = _cos_sin(degrees)
    d = points - np.asarray(center)
    return np.asarray(center) + d @ np.array([[c, s], [-s, c]])


def _point_list(points: np.ndarray) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in points]


def signed_area(p: np.ndarray) -> float:
    """Signed area (mm²) of the polygon with corners ``p`` (k × 2), positive counter-clockwise."""
    ring = shapely.LinearRing(p)
    return shapely.area(shapely.Polygon(ring)) * (1.0 if shapely.is_ccw(ring) else -1.0)


def offset_shape(shape: Shape, distance: float, spacing: float) -> Shape:
    """The closed curve at ``distance`` (mm) outside ``shape`` (inside if negative): a
    circle's concentric circle, else the polygon of the mitred offset of its corners (an
    ellipse by its polyline at about ``spacing`` mm). Raises ValueError if nothing is left
    or the curve splits."""
    label = f"{shape.kind} {shape.name!r}" if shape.name else shape.kind
    if shape.kind == "circle":
        if not shape.radius + distance > 0:
            raise ValueError(f"{label}: nothing is left {-distance} mm inside it")
        return Shape(kind="circle", center=shape.center, radius=shape.radius + distance)
    plain = shape.plain()
    if plain.kind == "ellipse":
        perimeter = math.pi * (plain.width + plain.height) / 2
        points = plain.polyline(max(32, math.ceil(perimeter / spacing)))
    else:
        points = plain.polyline()
    offset = shapely.Polygon(points).buffer(distance, join_style="mitre")
    if not isinstance(offset, shapely.Polygon) or offset.is_empty:
        raise ValueError(f"{label}: the curve {abs(distance)} mm "
                         f"{'outside' if distance > 0 else 'inside'} it is not one closed curve")
    return polygon_shape(offset)


def polygon_shape(polygon: shapely.Polygon) -> Shape:
    """A shapely polygon's outer ring as a ``polygon`` Shape (mm)."""
    corners = np.asarray(polygon.exterior.coords)[:-1]
    return Shape(kind="polygon", points=[(float(x), float(y)) for x, y in corners])


def shapely_curve(poly: np.ndarray, closed: bool = True) -> shapely.Geometry:
    """A polyline (k, 2, mm) as a shapely ring (closed, k >= 3) or line string."""
    return shapely.LinearRing(poly) if closed and len(poly) > 2 else shapely.LineString(poly)


def polyline_distance(poly: np.ndarray, xy: np.ndarray, closed: bool = True) -> np.ndarray:
    """Distance of points (n, 2) to a closed (or open) polyline (k, 2), mm."""
    points = shapely.points(np.atleast_2d(xy)[:, :2])
    return shapely.distance(shapely_curve(poly, closed), points)


def _gaps_to_segments(a: np.ndarray, b: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Vectors (n, m, 2) from the closest point of each segment a[j]–b[j] to each point."""
    ab = b - a  # (m, 2)
    ap = xy[:, None, :] - a[None, :, :]  # (n, m, 2)
    t = np.clip(np.einsum("nmk,mk->nm", ap, ab) / np.einsum("mk,mk->m", ab, ab), 0.0, 1.0)
    return xy[:, None, :] - (a[None] + t[..., None] * ab[None])


@dataclass(frozen=True)
class HoleRow:
    """``count`` equal circular holes with centres evenly spaced from ``start`` to ``end``
    (a programmed fold line). Hole i is named ``{name}{i}``."""

    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    count: int = positive()
    radius: float = positive()

    def __post_init__(self) -> None:
        spacing = self.spacing()
        if self.count > 1 and spacing <= 2.0 * self.radius:
            raise ValueError(f"hole row {self.name!r} leaves no material between its holes: "
                             f"centres {spacing:.4g} mm apart, diameter {2 * self.radius:.4g}"
                             " mm (fewer holes, a smaller radius or a longer row)")

    def spacing(self) -> float:
        """Distance between neighbouring centres (mm; 0 for a single hole)."""
        length = float(np.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]))
        return length / (self.count - 1) if self.count > 1 else 0.0

    def holes(self) -> list[Shape]:
        t = np.linspace(0.0, 1.0, self.count) if self.count > 1 else np.array([0.5])
        p0, p1 = np.asarray(self.start), np.asarray(self.end)
        return [Shape(kind="circle", name=f"{self.name}{i}", center=tuple(p0 + s * (p1 - p0)),
                      radius=self.radius) for i, s in enumerate(t)]


@dataclass(frozen=True)
class Fold:
    """A designed fold: its hinge ``line`` (a polyline of two or more points, mm) and a point
    on each of its two ``sides`` (mm), in the panels whose fold angle
    :mod:`hydrofold.folds` measures (``folds.csv``)."""

    name: str
    line: list[tuple[float, float]]
    sides: tuple[tuple[float, float], tuple[float, float]]

    def __post_init__(self) -> None:
        line = np.asarray(self.line, dtype=float).reshape(-1, 2)
        if len(line) < 2 or np.any(np.linalg.norm(np.diff(line, axis=0), axis=1) == 0):
            raise ValueError(f"folds: fold {self.name!r}: line needs two or more distinct "
                             f"consecutive points, got {self.line}")
        left = signed_side(line, np.asarray(self.sides, dtype=float))
        if not left[0] * left[1] < 0:
            raise ValueError(f"folds: fold {self.name!r}: the two sides {list(self.sides)} "
                             "must lie on opposite sides of its line")


def signed_side(line: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Signed distance (mm) of points (n, 2) from the open polyline ``line`` (k, 2):
    positive on its left (looking from its first point to its last), from the nearest
    segment."""
    a, b = line[:-1], line[1:]
    gap = _gaps_to_segments(a, b, xy)
    nearest = np.argmin(np.linalg.norm(gap, axis=2), axis=1)
    ab, ap = (b - a)[nearest], xy - a[nearest]
    cross = ab[:, 0] * ap[:, 1] - ab[:, 1] * ap[:, 0]
    return np.sign(cross) * np.linalg.norm(gap[np.arange(len(xy)), nearest], axis=1)


@dataclass(frozen=True)
class ThicknessProfile:
    """``thickness_profile``: a stack whose thickness varies over the plate, every layer
    scaled alike (the plate model only). ``lenticular``: h(r) = h0 (1 − r²/R²), r the
    distance (mm) from ``center``, R = ``radius`` (mm), h0 the layers' thicknesses summed
    (Mansfield's lenticular disc); the outline must lie within R."""

    radius: float = positive()
    center: tuple[float, float] = (0.0, 0.0)
    kind: str = choice(("lenticular",), "lenticular")

    def scale(self, x, y):
        """h / h0 at (x, y) (NumPy arrays or UFL expressions alike)."""
        cx, cy = self.center
        return 1.0 - ((x - cx) ** 2 + (y - cy) ** 2) / self.radius**2


# -- the plate --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Layer:
    """One layer of the stack: a material name (resolved by the scene), thickness in mm and
    number of hexahedra through it."""

    name: str
    material: str
    thickness: float = positive()
    cells: int = positive(1)


@dataclass(frozen=True)
class Section:
    """Cross-section of a beam rim (mm): a ``circle`` of ``radius`` or a ``rectangle`` of
    ``width`` (in the plate's plane, across the curve) and ``height`` (vertical)."""

    kind: str = choice(("circle", "rectangle"))
    radius: float = 0.0
    width: float = 0.0
    height: float = 0.0

    def __post_init__(self) -> None:
        if self.kind == "circle" and (not self.radius > 0 or self.width or self.height):
            raise ValueError(f"section: a circle needs radius > 0 (mm) and no width or height, "
                             f"got radius = {self.radius}")
        if self.kind == "rectangle" and (not (self.width > 0 and self.height > 0)
                                         or self.radius):
            raise ValueError(f"section: a rectangle needs width > 0 and height > 0 (mm) and no "
                             f"radius, got width = {self.width}, height = {self.height}")

    @property
    def area(self) -> float:
        """A, mm²."""
        return math.pi * self.radius**2 if self.kind == "circle" else self.width * self.height

    @property
    def depth(self) -> float:
        """Vertical extent, mm."""
        return 2 * self.radius if self.kind == "circle" else self.height

    @property
    def inertia_out_of_plane(self) -> float:
        """Second moment (mm⁴) for bending out of the plate's plane (about the axis across
        the curve in the plane)."""
        if self.kind == "circle":
            return math.pi * self.radius**4 / 4
        return self.width * self.height**3 / 12

    @property
    def inertia_in_plane(self) -> float:
        """Second moment (mm⁴) for bending in the plate's plane (about the vertical)."""
        if self.kind == "circle":
            return math.pi * self.radius**4 / 4
        return self.height * self.width**3 / 12

    def shear_coefficient(self, nu: float) -> float:
        """Timoshenko's shear coefficient k (Cowper 1966): 6(1+ν)/(7+6ν) for a circle,
        10(1+ν)/(12+11ν) for a rectangle."""
        if self.kind == "circle":
            return 6 * (1 + nu) / (7 + 6 * nu)
        return 10 * (1 + nu) / (12 + 11 * nu)

    @property
    def torsion_constant(self) -> float:
        """Saint-Venant J (mm⁴): π r⁴/2 for a circle; for a rectangle of long side a and
        short side b, a b³ (1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴))) (Roark, within 4 %)."""
        if self.kind == "circle":
            return math.pi * self.radius**4 / 2
        a, b = max(self.width, self.height), min(self.width, self.height)
        return a * b**3 * (1 / 3 - 0.21 * (b / a) * (1 - b**4 / (12 * a**4)))


#: Where a beam rim's centroid sits across the stack (``Rim.placement``).
PLACEMENTS = ("middle", "top", "bottom")


@dataclass(frozen=True)
class Rim:
    """A stiff rim along named curves or an open path (see the module docstring).

    Either a *band* (``width``: the cells within ``width`` of the curves, through the whole
    stack, become ``material``) or a *beam* (``section``: a 1D beam of that cross-section,
    of the elastic ``material``, bonded to the plate along the curves or ``path``, with its
    centroid at mid-thickness, on the top surface or under the bottom one, ``placement``).
    ``path`` is an open polyline of points (mm) inside the plate.
    """

    curves: list[str] = field(default_factory=list)
    path: list[tuple[float, float]] | None = None
    width: float | None = None
    section: Section | None = None
    placement: str = choice(PLACEMENTS, "middle")
    material: str = "rim"

    def __post_init__(self) -> None:
        if bool(self.curves) == (self.path is not None):
            raise ValueError("give either curves (names) or path (points), not both or "
                             "neither")
        if (self.width is None) == (self.section is None):
            raise ValueError("give either width (a band of cells, mm) or section (a beam), "
                             "not both or neither")
        if self.width is not None and not self.width > 0:
            raise ValueError(f"width must be > 0 (mm), got {self.width}")
        if self.path is not None and len(self.path) < 2:
            raise ValueError(f"path: needs at least 2 points, got {len(self.path)}")
        if self.width is not None and self.placement != "middle":
            raise ValueError("placement is a key of beam rims (with a section); a band goes "
                             "through the whole stack")

    @property
    def is_beam(self) -> bool:
        return self.section is not None

    def half_width(self) -> float:
        """How far the rim reaches to each side of its curve (mm): a band's
        ``width`` (cells within it of the curve), a beam's half section width."""
        if self.section is None:
            return self.width
        return self.section.radius if self.section.kind == "circle" else self.section.width / 2

    def band_section(self, thickness: float) -> Section:
        """A band's cross-section: a rectangle of its width through the stack."""
        return Section(kind="rectangle", width=self.width, height=thickness)

    def distance(self, geometry: PlateGeometry, xy: np.ndarray) -> np.ndarray:
        """In-plane distance (mm) of points (n, 2) to the rim's curves or path."""
        if self.path is not None:
            return polyline_distance(np.asarray(self.path, dtype=float),
                                     np.atleast_2d(xy)[:, :2], closed=False)
        return np.min([geometry.curve_distance(name, xy) for name in self.curves], axis=0)

    def centroid_height(self, thickness: float) -> float:
        """z (mm) of a beam's centroid on a stack of ``thickness`` (mm), bottom at z = 0."""
        depth = self.section.depth
        return {"middle": thickness / 2, "top": thickness + depth / 2,
                "bottom": -depth / 2}[self.placement]

    def bond(self, planes: list[float]) -> tuple[float, float]:
        """The beam's bond line: the horizontal mesh plane (of ``planes``, z in mm, bottom
        first) nearest its centroid, and the next plane into the plate from it (the faces
        between the two carry the beam)."""
        z = self.centroid_height(planes[-1])
        k = int(np.argmin([abs(p - z) for p in planes]))
        return planes[k], planes[k + 1] if k + 1 < len(planes) else planes[k - 1]

    def stiffness(self, E: float, nu: float, thickness: float) -> dict[str, float]:
        """The section stiffnesses of its material (E in MPa, ν): EA and the shear stiffness
        k G A (N), EI out of and in the plate's plane, GJ (N mm²), and the centroid height
        z (mm) on the stack; a band's section is its width through the stack."""
        section = self.section or self.band_section(thickness)
        G = E / (2 * (1 + nu))
        return {"EA_N": E * section.area,
                "GAs_N": section.shear_coefficient(nu) * G * section.area,
                "EI_out_of_plane_N_mm2": E * section.inertia_out_of_plane,
                "EI_in_plane_N_mm2": E * section.inertia_in_plane,
                "GJ_N_mm2": G * section.torsion_constant,
                "centroid_z_mm": (self.centroid_height(thickness) if self.is_beam
                                  else thickness / 2)}

    def label(self) -> str:
        """The curves or the path, for messages."""
        if self.path is not None:
            return f"path of {len(self.path)} points"
        return ", ".join(self.curves)


@dataclass(frozen=True)
class Region:
    """A part of the plate with its own stack: in the cells whose centre lies inside
    ``shape``, layer ``name`` is made of ``materials[name]`` (layers not named keep theirs).

    With a ``pattern`` the entry stands for the pattern's copies of ``shape``, regions named
    ``{name}{i}``; ``materials`` may then be a list of tables, taken in turn (copy i has
    ``materials[i % len(materials)]``: alternating stacks)."""

    name: str
    shape: Shape
    materials: dict[str, str] | list[dict[str, str]]
    pattern: Pattern | None = None

    def __post_init__(self) -> None:
        if self.shape.pattern is not None:
            raise ValueError(f"region {self.name!r}: the pattern is a key of the region, not "
                             "of its shape")
        if isinstance(self.materials, list) and (self.pattern is None or not self.materials):
            raise ValueError(f"region {self.name!r}: materials as a list (one table per copy, "
                             "in turn) needs a pattern and at least one table")

    def copies(self) -> list[Region]:
        """The plain regions this entry stands for: itself with a plain shape, or its
        pattern's copies named ``{name}{i}``."""
        if self.pattern is None:
            return [replace(self, shape=self.shape.plain())]
        tables = self.materials if isinstance(self.materials, list) else [self.materials]
        return [Region(name=f"{self.name}{i}", shape=shape, materials=tables[i % len(tables)])
                for i, shape in enumerate(self.pattern.place(self.shape.plain()))]


@dataclass(frozen=True)
class MeshSize:
    """Target in-plane element sizes (mm)."""

    size: float = positive()
    rim_size: float | None = None  # inside rim bands and near holes; default size / 2
    degree: int = positive(2)  # Lagrange degree of the displacement
    #: Outlines without holes only, and a rectangle or a convex polygon: a structured mesh
    #: that keeps every symmetry of the plate (so symmetric bifurcations stay exact): for a
    #: rectangle a uniform grid of squares of ``size``, for a polygon the sector mesh of
    #: :func:`hydrofold.mesh._sector_surfaces`.
    structured: bool = False
    #: Unstructured meshes only: the regions' boundaries (inside the outline) become mesh
    #: lines, so every cell lies on one side of each region boundary.
    conform_regions: bool = False
    #: Unstructured meshes only: mirror lines through the origin ("x=0", "y=0", "y=x",
    #: "y=-x" or the line's angle in degrees), or one "C<n>" (the turns by 360/n degrees,
    #: for a chiral plate), whose group (:mod:`hydrofold.symmetry`) the mesh keeps exactly:
    #: one wedge (between two mirrors; for C_n the 360/n degrees centred on +y) is meshed
    #: and its mesh copied onto the other wedges. The plate (outline, holes, regions, rims
    #: and rim paths) must have that symmetry.
    symmetry: list[str | float] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.rim_size is not None and not self.rim_size > 0:
            raise ValueError(f"rim_size must be > 0, got {self.rim_size}")
        if self.structured and self.conform_regions:
            raise ValueError("mesh.conform_regions needs an unstructured mesh "
                             "(mesh.structured = false)")
        if self.structured and self.symmetry:
            raise ValueError("mesh.symmetry is for unstructured meshes (a structured mesh "
                             "keeps the plate's symmetry by itself): set mesh.structured = "
                             "false or drop mesh.symmetry")
        if self.symmetry:
            symmetry_group(self.symmetry)  # a finite group, or a clear error


@dataclass(frozen=True)
class PlateGeometry:
    """Everything that defines a layered plate; ``geometries/*.toml`` hold these as data."""

    name: str
    outline: Shape
    layers: list[Layer]
    mesh: MeshSize
    holes: list[Shape] = field(default_factory=list)
    hole_rows: list[HoleRow] = field(default_factory=list)
    rims: list[Rim] = field(default_factory=list)
    regions: list[Region] = field(default_factory=list)
    #: Named in-plane points (mm) whose displacement a scene can track.
    points: dict[str, tuple[float, float]] = field(default_factory=dict)
    #: The designed folds, measured on every state (``folds.csv``, ``folds.png``).
    folds: list[Fold] = field(default_factory=list)
    #: The stack's thickness varying over the plate (None: uniform).
    thickness_profile: ThicknessProfile | None = None
    description: str = ""

    def __post_init__(self) -> None:
        self._expand()
        self._check_thickness_profile()
        if not self.layers:
            raise ValueError("layers: at least one layer is needed")
        if self.mesh.structured and (self.outline.kind not in ("rectangle", "polygon")
                                     or self.all_holes()):
            raise ValueError("mesh.structured needs a rectangle or polygon outline without "
                             f"holes, got a {self.outline.kind} outline with "
                             f"{len(self.all_holes())} holes")
        if self.mesh.structured and self.outline.kind == "polygon":
            _check_convex(self.outline.polyline())
        names = [h.name for h in self.all_holes()]
        if any(not n for n in names):
            raise ValueError("holes: every hole needs a name (used for rims and faces)")
        duplicates = sorted({n for n in names if names.count(n) > 1}
                            | ({"outline", "holes", "bottom", "top", *self.outline_edges()}
                               & set(names)))
        if duplicates:
            raise ValueError(f"holes: duplicate or reserved names {duplicates}")
        layer_names = [layer.name for layer in self.layers]
        if len(self.layers) > 10:
            raise ValueError(f"layers: at most 10, got {len(self.layers)}")
        for region in self.regions:
            bad = sorted(set(region.materials) - set(layer_names))
            if bad:
                raise ValueError(f"regions: region {region.name!r} names layers {bad} that "
                                 f"do not exist; layers are {layer_names}")
        region_names = [region.name for region in self.regions]
        duplicates = sorted({n for n in region_names if region_names.count(n) > 1})
        if duplicates:
            raise ValueError(f"regions: duplicate names {duplicates}")
        known = self.curve_names()
        for j, rim in enumerate(self.rims):
            bad = [c for c in rim.curves if c not in known]
            if bad:
                raise ValueError(f"rims[{j}].curves: no curve named {bad}; curves are "
                                 f"{known}")
            if rim.path is not None:
                self._check_path(np.asarray(rim.path, dtype=float), f"rims[{j}].path")
                if self.mesh.structured or self.mesh.conform_regions:
                    raise ValueError(f"rims[{j}].path: a rim on a path is embedded in an "
                                     "unstructured mesh (mesh.structured and "
                                     "mesh.conform_regions must be false)")
        self._check_path_gaps()
        self._check_folds()
        self._check_symmetry()

    def _check_thickness_profile(self) -> None:
        """The profile's thickness is positive inside the outline (zero at most on it); no
        rims (their sections assume the full stack)."""
        profile = self.thickness_profile
        if profile is None:
            return
        outline = self.outline.polyline(1024)
        if np.min(profile.scale(outline[:, 0], outline[:, 1])) < -1e-9:
            raise ValueError(f"thickness_profile: the outline reaches beyond the radius "
                             f"{profile.radius} mm of the lenticular profile about "
                             f"{list(profile.center)}, where its thickness is negative")
        if self.rims:
            raise ValueError("thickness_profile: rims on a plate of varying thickness are "
                             "not supported (their sections assume the full stack)")

    def _check_symmetry(self) -> None:
        """Every element of the group of ``mesh.symmetry`` maps the outline onto itself,
        each hole onto a hole, each region onto a region of the same materials and each
        rim's curves onto themselves."""
        if not self.mesh.symmetry:
            return
        tol = self.symmetry_tolerance()
        holes = self.all_holes()
        group = symmetry_group(self.mesh.symmetry)
        self._check_symmetric_paths(group, tol)
        for g in group.elements[1:]:
            if image_misfit(self.outline.polyline(1024), [self.outline], g) > tol:
                raise ValueError(f"mesh.symmetry: the outline is not symmetric under the {g}")
            for hole in holes:
                if image_misfit(hole.polyline(256), holes, g) > tol:
                    raise ValueError(f"mesh.symmetry: hole {hole.name!r} has no image under "
                                     f"the {g}")
            for region in self.regions:
                alike = [r.shape for r in self.regions if r.materials == region.materials]
                if image_misfit(region.shape.polyline(256), alike, g) > tol:
                    raise ValueError(f"mesh.symmetry: region {region.name!r} has no image "
                                     f"of the same materials under the {g}")
            for j, rim in enumerate(self.rims):
                if rim.path is not None:
                    continue
                points = np.concatenate([self.curve_points(c) for c in rim.curves])
                if np.max(rim.distance(self, points @ g.matrix.T)) > tol:
                    raise ValueError(f"mesh.symmetry: rims[{j}] (curves {rim.curves}) is not "
                                     f"symmetric under the {g}")

    def symmetry_tolerance(self) -> float:
        """How close (mm) a point's image under ``mesh.symmetry`` must come to the plate."""
        return 1e-9 * math.sqrt(self.outline.area())

    def _check_symmetric_paths(self, group: SymmetryGroup, tol: float) -> None:
        """Every rim on a path has, under each element of ``group``, an image that is the
        path of a rim alike (the same width or section, placement and material), and some
        rim of its orbit lies in the fundamental wedge (it is embedded there and copied)."""
        rims = [(j, rim, np.asarray(rim.path, dtype=float)) for j, rim in enumerate(self.rims)
                if rim.path is not None]
        for j, rim, path in rims:
            alike = [p for _, r, p in rims if (r.width, r.section, r.placement, r.material)
                     == (rim.width, rim.section, rim.placement, rim.material)
                     and len(p) == len(path)]
            images = [path @ g.matrix.T for g in group.elements]
            for g, image in zip(group.elements[1:], images[1:]):
                if not any(np.max(np.abs(image - p)) < tol
                           or np.max(np.abs(image[::-1] - p)) < tol for p in alike):
                    raise ValueError(f"mesh.symmetry: rims[{j}].path has no image under the "
                                     f"{g} (a rim on a path of the same width or section "
                                     "and material, its points mapped in order or reversed)")
            if not any(in_wedge(group, image, tol) for image in images):
                raise ValueError(
                    f"mesh.symmetry: rims[{j}].path crosses the edge of the meshed wedge "
                    f"(between {group.start:g} and {group.start + group.opening:g} degrees "
                    "from +x) and so does every image of it; a path on a symmetric mesh must "
                    "have one image inside that wedge")

    def curve_points(self, name: str) -> np.ndarray:
        """Points (k, 2, mm) along the named curve (:meth:`curve_names`)."""
        if name == "outline":
            return self.outline.polyline(1024)
        edges = self.outline_edges()
        if name in edges:
            a, b = edges[name]
            return a + np.linspace(0.0, 1.0, 65)[:, None] * (b - a)
        holes = [h for h in self.all_holes() if name in ("holes", h.name)]
        return np.concatenate([h.polyline(256) for h in holes])

    def _check_folds(self) -> None:
        """Fold names are unique, each line crosses the plate and each side point lies in
        its material (inside the outline, outside every hole)."""
        names = [f.name for f in self.folds]
        if len(set(names)) < len(names) or not all(names):
            raise ValueError(f"folds: fold names must be unique and not empty, got {names}")
        for fold in self.folds:
            line = np.asarray(fold.line, dtype=float)
            samples = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a)
                                      for a, b in zip(line[:-1], line[1:])])
            if not np.any(self.in_material(samples)):
                raise ValueError(f"folds: fold {fold.name!r}: its line {fold.line} does not "
                                 "cross the plate")
            outside = [list(p) for p, inside
                       in zip(fold.sides, self.in_material(np.asarray(fold.sides, float)))
                       if not inside]
            if outside:
                raise ValueError(f"folds: fold {fold.name!r}: side points {outside} are not "
                                 "on the plate (outside the outline or in a hole)")

    def in_material(self, xy: np.ndarray) -> np.ndarray:
        """Whether points (n, 2) lie inside the outline and outside every hole."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        inside = points_inside(self.outline.polyline(), xy)
        for hole in self.all_holes():
            inside &= ~points_inside(hole.polyline(), xy)
        return inside

    def _expand(self) -> None:
        """Replace the outline, holes and regions by plain shapes (module docstring): the
        one place where regular polygons and patterns are expanded."""
        if self.outline.pattern is not None:
            raise ValueError("outline: a pattern makes copies; it is a key of holes and "
                             "regions")
        object.__setattr__(self, "outline", self.outline.plain())
        object.__setattr__(self, "holes", [copy for hole in self.holes
                                           for copy in hole.copies()])
        object.__setattr__(self, "regions", [copy for region in self.regions
                                             for copy in region.copies()])

    def all_holes(self) -> list[Shape]:
        return list(self.holes) + [h for row in self.hole_rows for h in row.holes()]

    def curve_names(self) -> list[str]:
        """Names a rim may follow: the outline, its straight sides, all holes, each hole."""
        return ["outline", *self.outline_edges(), "holes", *[h.name for h in self.all_holes()]]

    def curve_distance(self, name: str, xy: np.ndarray) -> np.ndarray:
        """In-plane distance (mm) of points (n, 2) to the named curve (:meth:`curve_names`)."""
        if name == "outline":
            return self.outline.distance(xy)
        sides = side_distances(self)
        if name == "holes":
            return np.min([sides[h.name](xy) for h in self.all_holes()], axis=0)
        return sides[name](np.atleast_2d(xy)[:, :2])

    def _check_path_gaps(self) -> None:
        """Two rims on paths (a hinge between a pair of beams) either overlap or leave a gap
        of plate between them at least the mesh size there (``mesh.rim_size``): a narrower
        gap is not resolved by the mesh, its stiffness would be the mesh's choice."""
        fine = self.mesh.rim_size or self.mesh.size / 2
        paths = [(j, np.asarray(rim.path, dtype=float), rim.half_width())
                 for j, rim in enumerate(self.rims) if rim.path is not None]
        for n, (i, a, wa) in enumerate(paths):
            for j, b, wb in paths[n + 1:]:
                centres = shapely.distance(shapely_curve(a, closed=False),
                                           shapely_curve(b, closed=False))
                gap = centres - wa - wb
                if 0 < gap < fine * (1 - 1e-9):
                    raise ValueError(
                        f"rims[{i}].path and rims[{j}].path leave a gap of {gap:.3g} mm of "
                        f"plate between them, narrower than the mesh there (mesh.rim_size = "
                        f"{fine:.3g} mm): move them apart or refine mesh.rim_size")

    def _check_path(self, path: np.ndarray, where: str) -> None:
        """An open beam path lies inside the plate: not outside the outline, not crossing or
        touching a hole (it may end on the outline)."""
        tol = 1e-9 * np.sqrt(self.outline.area())
        line = shapely_curve(path, closed=False)
        if not shapely.covers(shapely.buffer(shapely.Polygon(self.outline.polyline()), tol),
                              line):
            raise ValueError(f"{where}: the path leaves the plate (every point and segment "
                             "must lie inside the outline)")
        for hole in self.all_holes():
            if shapely.distance(line, shapely.Polygon(hole.polyline())) < tol:
                raise ValueError(f"{where}: the path crosses or touches hole {hole.name!r}")

    @property
    def thickness(self) -> float:
        return sum(layer.thickness for layer in self.layers)

    def cell_planes(self) -> list[float]:
        """z (mm) of the horizontal planes between cells, bottom (0) to top."""
        planes = [0.0]
        for layer in self.layers:
            planes += [planes[-1] + layer.thickness * (k + 1) / layer.cells
                       for k in range(layer.cells)]
        return planes

    def interfaces(self) -> list[float]:
        """z of the layer boundaries, bottom (0) to top."""
        return [0.0, *np.cumsum([layer.thickness for layer in self.layers]).tolist()]

    def outline_edges(self) -> dict[str, np.ndarray]:
        """Straight sides of a rectangle (x_min, x_max, y_min, y_max) or polygon (edge0,
        edge1, ...) outline, each as its two end points; empty for curved outlines."""
        if self.outline.kind not in ("rectangle", "polygon"):
            return {}
        p = self.outline.polyline()
        names = (RECTANGLE_SIDES if self.outline.kind == "rectangle"
                 else [f"edge{k}" for k in range(len(p))])
        return {name: np.array([p[k], p[(k + 1) % len(p)]]) for k, name in enumerate(names)}

    def facet_tags(self) -> dict[str, int]:
        """Face name → facet tag value: bottom, top, the outline's sides (each straight
        side separately, else one ``outline``) and each hole's side."""
        tags = {"bottom": FACET_BOTTOM, "top": FACET_TOP}
        edges = self.outline_edges()
        if edges:
            tags.update({name: FACET_EDGE + k for k, name in enumerate(edges)})
        else:
            tags["outline"] = FACET_OUTLINE
        for i, hole in enumerate(self.all_holes()):
            tags[hole.name] = FACET_HOLE + i
        return tags

    def face_names(self) -> list[str]:
        """Every face name a scene may use: the facet tags plus the unions outline, holes."""
        return [*self.facet_tags(), *(["outline"] if self.outline_edges() else []), "holes"]


def path_facet_tag(rim: int) -> int:
    """Facet tag of the interior faces along the path of rim number ``rim`` (0-based)."""
    return FACET_PATH + rim


def points_inside(poly: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Whether points (n, 2) lie strictly inside the polygon with corners ``poly`` (k, 2),
    mm; a boolean per point."""
    return shapely.contains_xy(shapely.Polygon(poly), xy[:, 0], xy[:, 1])


def check_holes(geometry: PlateGeometry) -> None:
    """Each hole lies strictly inside the outline, and holes neither overlap nor touch."""
    plate = shapely.Polygon(geometry.outline.polyline())
    holes = geometry.all_holes()
    shapes = [shapely.Polygon(hole.polyline()) for hole in holes]
    tol = 1e-6 * np.sqrt(geometry.outline.area())
    for hole, shape in zip(holes, shapes):
        if not shapely.contains(plate, shape) or shapely.distance(plate.exterior, shape) < tol:
            raise ValueError(f"hole {hole.name!r} is not inside the outline (it cuts or "
                             "touches it)")
    for i, (a, shape_a) in enumerate(zip(holes, shapes)):
        for b, shape_b in zip(holes[i + 1:], shapes[i + 1:]):
            if shapely.distance(shape_a, shape_b) < tol:
                raise ValueError(f"holes {a.name!r} and {b.name!r} overlap or touch")


def _check_convex(corners: np.ndarray) -> None:
    """A structured polygon mesh needs a convex polygon (every turn the same way)."""
    edges = np.roll(corners, -1, axis=0) - corners
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    if not (np.all(turns > 0) or np.all(turns < 0)):
        raise ValueError("mesh.structured needs a convex polygon outline (its sectors around "
                         "the centroid of its corners are meshed)")


def side_distances(geometry: PlateGeometry) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
    """Face name → in-plane distance (mm) of points (n, 2) to that side of the plate: each
    straight side of the outline (else ``outline``) and each hole; classifies side faces."""
    edges = geometry.outline_edges()
    # A closed polyline of two points is the segment itself.
    faces = {name: (lambda xy, seg=seg: polyline_distance(seg, xy))
             for name, seg in edges.items()}
    if not edges:
        faces["outline"] = geometry.outline.distance
    for hole in geometry.all_holes():
        faces[hole.name] = hole.distance
    return faces


#: The source tree's geometry files, where :func:`load_geometry` looks a name up.
GEOMETRIES = Path(__file__).resolve().parent.parent / "geometries"


def geometry_table(path: Path) -> dict:
    """A geometry file's table, its drawing references (:mod:`hydrofold.drawing`) replaced
    by the points they stand for."""
    return resolve_drawings(load_toml(path), path)


def load_geometry(name_or_path: str | Path, size: float | None = None) -> PlateGeometry:
    """Read a geometry file (keys: the fields of :class:`PlateGeometry`): a path, or a name
    such as ``"s-strip"`` (no ``.toml``, no folder), looked up in the source tree's
    ``geometries/`` (:data:`GEOMETRIES`). ``size`` (mm), if given, replaces the file's
    in-plane element size ``mesh.size`` (everything else stays; an unset ``rim_size``
    follows it)."""
    path = Path(name_or_path)
    if path.suffix != ".toml" and len(path.parts) == 1:
        path = GEOMETRIES / f"{path.name}.toml"
        if not path.is_file():
            available = ", ".join(sorted(p.stem for p in GEOMETRIES.glob("*.toml")))
            raise ConfigError(f"no geometry named {str(name_or_path)!r} in {GEOMETRIES}; "
                              f"available: {available}")
    geometry = from_table(PlateGeometry, geometry_table(path), str(path))
    if size is None:
        return geometry
    if not size > 0:
        raise ValueError(f"size must be > 0 (mm), got {size}")
    return replace(geometry, mesh=replace(geometry.mesh, size=size))


@dataclass(frozen=True)
class Slice:
    """A layer of a cell's stack: its material and heights z0 < z1 (mm, from the bottom)."""

    material: str
    z0: float
    z1: float


def stacks(geometry: PlateGeometry) -> dict[int, list[Slice]]:
    """Cell tag → the stack of those cells (the plate model's): 0 the geometry's layers,
    REGION_TAG + 10 r the layers of region r (its materials replacing the layers it names),
    RIM_TAG + j a band rim's material through the whole thickness. Adjacent layers of one
    material are one slice (the leaf's PEGDA steps: 5 slices of 4 points would be 20 points
    of each stack to compile, merged at most 8)."""
    z = geometry.interfaces()
    plain = _merged([Slice(layer.material, z[i], z[i + 1])
                     for i, layer in enumerate(geometry.layers)])
    result = {0: plain}
    for r, region in enumerate(geometry.regions):
        result[REGION_TAG + 10 * r] = _merged([
            Slice(region.materials.get(layer.name, layer.material), z[i], z[i + 1])
            for i, layer in enumerate(geometry.layers)])
    for j, rim in enumerate(geometry.rims):
        if rim.is_beam:
            raise ValueError(f"rims[{j}]: the plate model has band rims only (width), not "
                             "beams (section)")
        result[RIM_TAG + j] = [Slice(rim.material, 0.0, geometry.thickness)]
    return result


def _merged(stack: list[Slice]) -> list[Slice]:
    """``stack`` with adjacent slices of one material joined."""
    merged = [stack[0]]
    for piece in stack[1:]:
        if piece.material == merged[-1].material:
            merged[-1] = Slice(piece.material, merged[-1].z0, piece.z1)
        else:
            merged.append(piece)
    return merged
