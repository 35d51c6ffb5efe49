"""Layered plates with programmed holes and rims, meshed by gmsh (OCC), read into dolfinx.

A plate is a 2D outline with holes, extruded into a stack of layers (bottom first). The 2D
mesh is all-quadrilateral, so every layer is a structured stack of hexahedra (``cells``
through its thickness); hexahedral Q2 elements bend without locking in thin layers.

Named curves: ``outline``, every hole by its name, and ``holes`` (all holes). A rim along a
named curve is the band of cells whose centre lies within ``width`` (in the plane) of that
curve, through the whole stack: it stands for the rolled edge ("tube") of the first paper, a
stiff beam of about that width bonded along the free boundary. The mesh is refined to
``rim_size`` inside the bands so they are resolved by at least a couple of cells.

A region (``[[regions]]``: a shape in the plane and a layer → material map) gives the layers
of the cells whose centre lies inside it other materials: a different stack there, e.g. gel
and film swapped along a valley fold. Stacks keep their layer thicknesses, so the mesh stays
one extrusion; the region's boundary follows the cells (align the mesh with it, or set
``mesh.conform_regions``: the 2D mesh then has the regions' boundaries as lines, so oblique
stripes or curved regions are exact on an unstructured mesh).

Cell tags: layer i (0-based, bottom first) has tag ``i + 1``; in region r, ``REGION_TAG +
10 r + i``; rim j overrides both with ``RIM_TAG + j``. Facet tags: ``bottom``, ``top``,
and the side faces of each named curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import dolfinx
import numpy as np
from mpi4py import MPI

from hydrofold import compat
from hydrofold.config import choice, positive

RIM_TAG = 100
REGION_TAG = 1000
FACET_BOTTOM, FACET_TOP, FACET_OUTLINE, FACET_HOLE, FACET_EDGE = 1, 2, 3, 10, 1000
#: Side names of a rectangle outline, in the order of Shape.polyline().
RECTANGLE_SIDES = ("y_min", "x_max", "y_max", "x_min")


# -- 2D shapes --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Shape:
    """A closed curve in the plane (mm). ``kind`` picks the form; unused keys must be absent.

    * ``circle``: ``center``, ``radius``
    * ``rectangle``: ``center`` (default origin), ``width``, ``height``
    * ``polygon``: ``points`` (counter-clockwise or not, not self-intersecting)
    * ``ellipse``: ``center``, ``width``, ``height`` (full axes along x, y)
    """

    kind: str = choice(("circle", "rectangle", "polygon", "ellipse"))
    name: str = ""
    center: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    width: float = 0.0
    height: float = 0.0
    points: list[tuple[float, float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        label = f"{self.kind} {self.name!r}" if self.name else self.kind
        if self.kind == "circle" and not self.radius > 0:
            raise ValueError(f"{label}: radius must be > 0, got {self.radius}")
        if self.kind in ("rectangle", "ellipse") and not (self.width > 0 and self.height > 0):
            raise ValueError(f"{label}: width and height must be > 0, got "
                             f"{self.width}, {self.height}")
        if self.kind == "polygon":
            if len(self.points) < 3:
                raise ValueError(f"{label}: needs at least 3 points, got {len(self.points)}")
            if abs(signed_area(np.asarray(self.points))) <= 0:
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
        return np.asarray(self.points, dtype=float)

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """In-plane distance (mm) of points (n, 2) to the curve."""
        xy = np.atleast_2d(xy)[:, :2]
        if self.kind == "circle":
            return np.abs(np.linalg.norm(xy - np.asarray(self.center), axis=1) - self.radius)
        return _polyline_distance(self.polyline(1024), xy)

    def area(self) -> float:
        if self.kind == "circle":
            return math.pi * self.radius**2
        if self.kind == "ellipse":
            return math.pi * self.width * self.height / 4
        return abs(signed_area(self.polyline()))

    def add_to_occ(self, occ) -> int:
        """Add the filled shape as an OCC surface; returns its tag."""
        cx, cy = self.center
        if self.kind == "circle":
            return occ.addDisk(cx, cy, 0.0, self.radius, self.radius)
        if self.kind == "ellipse":
            rx, ry = self.width / 2, self.height / 2
            if rx >= ry:
                return occ.addDisk(cx, cy, 0.0, rx, ry)
            disk = occ.addDisk(cx, cy, 0.0, ry, rx)  # OCC wants the major axis along x
            occ.rotate([(2, disk)], cx, cy, 0.0, 0, 0, 1, math.pi / 2)
            return disk
        if self.kind == "rectangle":
            return occ.addRectangle(cx - self.width / 2, cy - self.height / 2, 0.0,
                                    self.width, self.height)
        pts = [occ.addPoint(x, y, 0.0) for x, y in self.points]
        lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
        return occ.addPlaneSurface([occ.addCurveLoop(lines)])


def signed_area(p: np.ndarray) -> float:
    """Signed area (mm²) of the polygon with corners ``p`` (k × 2), positive counter-clockwise."""
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _polyline_distance(poly: np.ndarray, xy: np.ndarray) -> np.ndarray:
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a  # (m, 2)
    ap = xy[:, None, :] - a[None, :, :]  # (n, m, 2)
    t = np.clip(np.einsum("nmk,mk->nm", ap, ab) / np.einsum("mk,mk->m", ab, ab), 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(xy[:, None, :] - closest, axis=2), axis=1)


@dataclass(frozen=True)
class HoleRow:
    """``count`` equal circular holes with centres evenly spaced from ``start`` to ``end``
    (a programmed fold line). Hole i is named ``{name}{i}``."""

    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    count: int = positive()
    radius: float = positive()

    def holes(self) -> list[Shape]:
        t = np.linspace(0.0, 1.0, self.count) if self.count > 1 else np.array([0.5])
        p0, p1 = np.asarray(self.start), np.asarray(self.end)
        return [Shape(kind="circle", name=f"{self.name}{i}", center=tuple(p0 + s * (p1 - p0)),
                      radius=self.radius) for i, s in enumerate(t)]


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
class Rim:
    """A stiff band along named curves (see the module docstring)."""

    curves: list[str]
    width: float = positive()
    material: str = "rim"


@dataclass(frozen=True)
class Region:
    """A part of the plate with its own stack: in the cells whose centre lies inside
    ``shape``, layer ``name`` is made of ``materials[name]`` (layers not named keep theirs)."""

    name: str
    shape: Shape
    materials: dict[str, str]


@dataclass(frozen=True)
class MeshSize:
    """Target in-plane element sizes (mm)."""

    size: float = positive()
    rim_size: float | None = None  # inside rim bands and near holes; default size / 2
    degree: int = positive(2)  # Lagrange degree of the displacement
    #: Outlines without holes only, and a rectangle or a convex polygon: a structured mesh
    #: that keeps every symmetry of the plate (so symmetric bifurcations stay exact): for a
    #: rectangle a uniform grid of squares of ``size``, for a polygon the sector mesh of
    #: :func:`_sector_surfaces`.
    structured: bool = False
    #: Unstructured meshes only: the regions' boundaries (inside the outline) become mesh
    #: lines, so every cell lies on one side of each region boundary.
    conform_regions: bool = False

    def __post_init__(self) -> None:
        if self.rim_size is not None and not self.rim_size > 0:
            raise ValueError(f"rim_size must be > 0, got {self.rim_size}")
        if self.structured and self.conform_regions:
            raise ValueError("mesh.conform_regions needs an unstructured mesh "
                             "(mesh.structured = false)")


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
    description: str = ""

    def __post_init__(self) -> None:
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
        known = self.curve_names()
        for rim in self.rims:
            bad = [c for c in rim.curves if c not in known]
            if bad:
                raise ValueError(f"rims: no curve named {bad}; curves are {known}")

    def all_holes(self) -> list[Shape]:
        return list(self.holes) + [h for row in self.hole_rows for h in row.holes()]

    def curve_names(self) -> list[str]:
        return ["outline", "holes", *[h.name for h in self.all_holes()]]

    def curves(self, name: str) -> list[Shape]:
        if name == "outline":
            return [self.outline]
        if name == "holes":
            return self.all_holes()
        return [h for h in self.all_holes() if h.name == name]

    @property
    def thickness(self) -> float:
        return sum(layer.thickness for layer in self.layers)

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


@dataclass
class PlateMesh:
    """A meshed plate: dolfinx mesh, tags and what the tag values mean."""

    geometry: PlateGeometry
    mesh: dolfinx.mesh.Mesh
    cell_tags: dolfinx.mesh.MeshTags
    facet_tags: dolfinx.mesh.MeshTags
    #: material name → cell tag values (layers, regions' layers, rims)
    materials: dict[str, list[int]]
    facet_names: dict[str, int]

    def facets(self, name: str) -> np.ndarray:
        """Local boundary facets of a named face (``holes`` = all hole sides, ``outline`` =
        all sides of the outline)."""
        if name == "holes":
            values = [self.facet_names[h.name] for h in self.geometry.all_holes()]
        elif name == "outline" and self.geometry.outline_edges():
            values = [self.facet_names[e] for e in self.geometry.outline_edges()]
        else:
            values = [self.facet_names[name]]
        return self.facet_tags.indices[np.isin(self.facet_tags.values, values)]


def _inside(poly: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points (n, 2) against a closed polyline."""
    x, y = xy[:, 0][:, None], xy[:, 1][:, None]
    x0, y0 = poly[:, 0][None], poly[:, 1][None]
    x1, y1 = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.count_nonzero(crosses & (x < x_cross), axis=1) % 2 == 1


def check_holes(geometry: PlateGeometry) -> None:
    """Each hole lies strictly inside the outline, and holes neither overlap nor touch."""
    outline = geometry.outline.polyline()
    holes = geometry.all_holes()
    tol = 1e-6 * np.sqrt(geometry.outline.area())
    for hole in holes:
        ring = hole.polyline()
        if not np.all(_inside(outline, ring)) or np.min(geometry.outline.distance(ring)) < tol:
            raise ValueError(f"hole {hole.name!r} is not inside the outline (it cuts or "
                             "touches it)")
    for i, a in enumerate(holes):
        ring_a = a.polyline()
        for b in holes[i + 1:]:
            ring_b = b.polyline()
            if (np.any(_inside(ring_a, ring_b)) or np.any(_inside(ring_b, ring_a))
                    or np.min(b.distance(ring_a)) < tol):
                raise ValueError(f"holes {a.name!r} and {b.name!r} overlap or touch")


def build_gmsh_model(geometry: PlateGeometry, gmsh) -> None:
    """Create the plate in the current gmsh model and mesh it (call on one rank)."""
    occ = gmsh.model.occ
    check_holes(geometry)
    surface = geometry.outline.add_to_occ(occ)
    holes = geometry.all_holes()
    if holes:
        tools = [(2, h.add_to_occ(occ)) for h in holes]
        cut, _ = occ.cut([(2, surface)], tools)
        if len(cut) != 1:
            raise ValueError("the holes split the plate into several pieces")
        surface = cut[0][1]
    surfaces = [(2, surface)]
    if geometry.mesh.conform_regions and geometry.regions:
        surfaces = _split_by_regions(geometry, occ, surface)
    occ.synchronize()

    size = geometry.mesh.size
    if geometry.mesh.structured and geometry.outline.kind == "polygon":
        occ.remove([(2, surface)], recursive=True)
        surfaces = _sector_surfaces(geometry.outline.polyline(), size, occ, gmsh)
    elif geometry.mesh.structured:
        _structured_rectangle(geometry, gmsh, surface)
    # Refinement near rims and holes.
    fine = geometry.mesh.rim_size or size / 2
    base_curves = [t for _, t in gmsh.model.getBoundary(surfaces, oriented=False)]
    band = max([rim.width for rim in geometry.rims], default=0.0)
    refine_curves = _curves_near(gmsh, base_curves, [c for rim in geometry.rims
                                                     for name in rim.curves
                                                     for c in geometry.curves(name)] + holes)
    if refine_curves and fine < size and not geometry.mesh.structured:
        dist = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(dist, "CurvesList", refine_curves)
        gmsh.model.mesh.field.setNumber(dist, "Sampling", 200)
        thr = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(thr, "InField", dist)
        gmsh.model.mesh.field.setNumber(thr, "SizeMin", fine)
        gmsh.model.mesh.field.setNumber(thr, "SizeMax", size)
        gmsh.model.mesh.field.setNumber(thr, "DistMin", band)
        gmsh.model.mesh.field.setNumber(thr, "DistMax", band + 2 * size)
        gmsh.model.mesh.field.setAsBackgroundMesh(thr)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", min(fine, size))
    gmsh.option.setNumber("Mesh.Algorithm", 8)  # frontal-Delaunay for quads
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 3)  # blossom, full-quad

    # Extrude layer by layer; each layer is a structured stack of hexahedra.
    volumes = []
    bottom = surfaces
    top = bottom
    for layer in geometry.layers:
        out = occ.extrude(top, 0, 0, layer.thickness, numElements=[layer.cells], recombine=True)
        volumes.append([t for d, t in out if d == 3])
        top = [out[k - 1] for k, (d, _) in enumerate(out) if d == 3]  # each volume's top
    occ.synchronize()

    for i, (layer, vols) in enumerate(zip(geometry.layers, volumes)):
        gmsh.model.addPhysicalGroup(3, vols, tag=i + 1, name=layer.name)
    _tag_faces(geometry, gmsh, bottom, top)
    gmsh.model.mesh.generate(3)
    types, _, _ = gmsh.model.mesh.getElements(3)
    if any(t != 5 for t in types):  # 5: 8-node hexahedron
        raise RuntimeError(f"gmsh produced non-hexahedral 3D elements (types {list(types)})")


def _split_by_regions(geometry: PlateGeometry, occ, surface: int) -> list[tuple[int, int]]:
    """Fragment the plate's surface by the regions' shapes; returns the pieces of the plate
    (the parts of the shapes outside it are removed)."""
    tools = [(2, region.shape.add_to_occ(occ)) for region in geometry.regions]
    _, pieces = occ.fragment([(2, surface)], tools)
    plate = pieces[0]
    outside = {dt for piece in pieces[1:] for dt in piece} - set(plate)
    occ.remove(sorted(outside), recursive=True)
    return plate


def _structured_rectangle(geometry: PlateGeometry, gmsh, surface: int) -> None:
    """Transfinite grid of (about) ``size`` squares on a rectangle surface."""
    size = geometry.mesh.size
    for _, curve in gmsh.model.getBoundary([(2, surface)], oriented=False):
        lo, hi = gmsh.model.getParametrizationBounds(1, curve)
        a = np.array(gmsh.model.getValue(1, curve, [lo[0]]))
        b = np.array(gmsh.model.getValue(1, curve, [hi[0]]))
        cells = max(1, round(float(np.linalg.norm(b - a)) / size))
        gmsh.model.mesh.setTransfiniteCurve(curve, cells + 1)
    gmsh.model.mesh.setTransfiniteSurface(surface)
    gmsh.model.mesh.setRecombine(2, surface)


def _check_convex(corners: np.ndarray) -> None:
    """A structured polygon mesh needs a convex polygon (every turn the same way)."""
    edges = np.roll(corners, -1, axis=0) - corners
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    if not (np.all(turns > 0) or np.all(turns < 0)):
        raise ValueError("mesh.structured needs a convex polygon outline (its sectors around "
                         "the centroid of its corners are meshed)")


def _sector_surfaces(corners: np.ndarray, size: float, occ, gmsh) -> list[tuple[int, int]]:
    """Quadrilateral surfaces of a convex polygon, meshed transfinite: the triangle from the
    centroid c of the corners to each side is split at its centroid into three quadrilaterals
    (one at c, one at each corner), every curve with the same number of cells (the longest
    over ``size``). Each sector is mirror symmetric about its bisector, so a regular polygon's
    mesh has every symmetry of the polygon. Returns the surfaces, synchronised."""
    if signed_area(corners) < 0:
        corners = corners[::-1]
    k = len(corners)
    c = corners.mean(axis=0)
    xy: dict[str, np.ndarray] = {"c": c}
    for i in range(k):
        a, b = corners[i], corners[(i + 1) % k]
        xy[f"P{i}"], xy[f"M{i}"], xy[f"E{i}"] = a, 0.5 * (c + a), 0.5 * (a + b)
        xy[f"G{i}"] = (c + a + b) / 3
    points = {name: occ.addPoint(x, y, 0.0) for name, (x, y) in xy.items()}
    lines: dict[frozenset, int] = {}

    def line(p: str, q: str) -> int:
        key = frozenset((p, q))
        if key not in lines:
            lines[key] = occ.addLine(points[p], points[q])
        return lines[key]  # OCC orients a curve loop itself

    quads = []
    for i in range(k):
        j = (i + 1) % k
        for loop in (("c", f"M{i}", f"G{i}", f"M{j}"), (f"P{i}", f"E{i}", f"G{i}", f"M{i}"),
                     (f"P{j}", f"M{j}", f"G{i}", f"E{i}")):
            curves = [line(loop[m], loop[(m + 1) % 4]) for m in range(4)]
            quads.append((occ.addPlaneSurface([occ.addCurveLoop(curves)]), loop))
    occ.synchronize()
    longest = max(float(np.linalg.norm(xy[p] - xy[q])) for p, q in map(tuple, lines))
    nodes = max(1, math.ceil(longest / size - 1e-9)) + 1
    for tag in lines.values():
        gmsh.model.mesh.setTransfiniteCurve(tag, nodes)
    for surface, loop in quads:
        gmsh.model.mesh.setTransfiniteSurface(surface, cornerTags=[points[p] for p in loop])
        gmsh.model.mesh.setRecombine(2, surface)
    return [(2, surface) for surface, _ in quads]


def _curves_near(gmsh, curve_tags: list[int], shapes: list[Shape]) -> list[int]:
    """The gmsh curves (of ``curve_tags``) whose midpoint lies on one of ``shapes``."""
    chosen = []
    for tag in curve_tags:
        lo, hi = gmsh.model.getParametrizationBounds(1, tag)
        mid = np.array(gmsh.model.getValue(1, tag, [0.5 * (lo[0] + hi[0])]))[:2]
        if any(shape.distance(mid[None])[0] < 1e-6 for shape in shapes):
            chosen.append(tag)
    return chosen


def _tag_faces(geometry: PlateGeometry, gmsh, bottom, top) -> None:
    tags = geometry.facet_tags()
    gmsh.model.addPhysicalGroup(2, [t for _, t in bottom], tag=FACET_BOTTOM, name="bottom")
    gmsh.model.addPhysicalGroup(2, [t for _, t in top], tag=FACET_TOP, name="top")
    sides: dict[str, list[int]] = {}
    for _, s in gmsh.model.getEntities(2):
        if s in [t for _, t in bottom + top]:
            continue
        lo, hi = gmsh.model.getParametrizationBounds(2, s)
        point = np.array(gmsh.model.getValue(2, s, [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2]))
        if abs(point[2]) < 1e-12 or any(abs(point[2] - z) < 1e-12 for z in geometry.interfaces()):
            continue  # a horizontal face (interface between layers)
        for name, distance in _side_distances(geometry).items():
            if distance(point[None, :2])[0] < 1e-6:
                sides.setdefault(name, []).append(s)
                break
    for name, surfaces in sides.items():
        gmsh.model.addPhysicalGroup(2, surfaces, tag=tags[name], name=name)


def _side_distances(geometry: PlateGeometry) -> dict:
    """Face name → in-plane distance function, for classifying the side faces."""
    edges = geometry.outline_edges()
    # A closed polyline of two points is the segment itself.
    faces = {name: (lambda xy, seg=seg: _polyline_distance(seg, xy))
             for name, seg in edges.items()}
    if not edges:
        faces["outline"] = geometry.outline.distance
    for hole in geometry.all_holes():
        faces[hole.name] = hole.distance
    return faces


def mesh_plate(geometry: PlateGeometry, comm: MPI.Comm = MPI.COMM_WORLD,
               verbose: bool = False) -> PlateMesh:
    """Mesh ``geometry`` with gmsh on rank 0 and distribute it; tag regions and rims."""
    import gmsh

    gmsh.initialize(["-nt", "1"], interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
        error = None
        if comm.rank == 0:
            gmsh.model.add(geometry.name)
            try:
                build_gmsh_model(geometry, gmsh)
            except ValueError as err:
                error = str(err)
        error = comm.bcast(error, root=0)
        if error:
            raise ValueError(error)
        mesh, cell_tags, facet_tags = compat.mesh_from_gmsh(gmsh.model, comm, rank=0, gdim=3)
    finally:
        gmsh.finalize()
    cell_tags, materials = _tag_cells(geometry, mesh, cell_tags)
    return PlateMesh(geometry, mesh, cell_tags, facet_tags, materials, geometry.facet_tags())


def _tag_cells(geometry: PlateGeometry, mesh: dolfinx.mesh.Mesh, layer_tags):
    """Cell tags of layers, regions and rims (module docstring) and material → tags."""
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
    values = np.zeros(len(cells), dtype=np.int32)
    values[layer_tags.indices] = layer_tags.values
    midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)
    materials: dict[str, list[int]] = {}
    for i, layer in enumerate(geometry.layers):
        materials.setdefault(layer.material, []).append(i + 1)
    layer_of_cell = values.copy()
    for r, region in enumerate(geometry.regions):
        inside = _inside(region.shape.polyline(), midpoints[:, :2])
        for i, layer in enumerate(geometry.layers):
            tag = REGION_TAG + 10 * r + i
            values[inside & (layer_of_cell == i + 1)] = tag
            materials.setdefault(region.materials.get(layer.name, layer.material), []).append(tag)
    for j, rim in enumerate(geometry.rims):
        distance = np.min([shape.distance(midpoints) for name in rim.curves
                           for shape in geometry.curves(name)], axis=0)
        values[distance < rim.width] = RIM_TAG + j
        materials.setdefault(rim.material, []).append(RIM_TAG + j)
    return dolfinx.mesh.meshtags(mesh, tdim, cells, values), materials


def load_geometry(path) -> PlateGeometry:
    """Read a ``geometries/*.toml`` file (keys: the fields of :class:`PlateGeometry`)."""
    from hydrofold.config import from_table, load_toml

    return from_table(PlateGeometry, load_toml(path), str(path))
