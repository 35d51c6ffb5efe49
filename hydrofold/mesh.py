"""Meshing a :class:`~hydrofold.geometry.PlateGeometry`: gmsh (OCC) on one rank, read into dolfinx.

The 2D mesh is all-quadrilateral, so every layer is a structured stack of hexahedra
(``cells`` through its thickness); hexahedral Q2 elements bend without locking in thin
layers. Structured meshes: a transfinite grid on a rectangle, the symmetric sector mesh of
:func:`_sector_surfaces` on a convex polygon. With ``mesh.symmetry`` an unstructured mesh
(holes allowed) keeps the group of its mirror lines or rotations exactly
(:func:`_symmetric_surfaces`).
With ``mesh.conform_regions`` the regions' boundaries are mesh lines. Cells are tagged by
layer, region and rim, facets by face name, with the tag values of :mod:`hydrofold.geometry`.
Lengths in mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import dolfinx
import numpy as np
import shapely
from mpi4py import MPI

from hydrofold import compat
from hydrofold.geometry import (
    FACET_BOTTOM,
    FACET_TOP,
    REGION_TAG,
    RIM_TAG,
    PlateGeometry,
    Shape,
    check_holes,
    offset_shape,
    path_facet_tag,
    points_inside,
    polygon_shape,
    polyline_distance,
    shapely_curve,
    side_distances,
    signed_area,
)
from hydrofold.symmetry import cos_sin, in_wedge, symmetry_group, wedge_polygon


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

    def face_tags(self, name: str) -> list[int]:
        """Facet tag values of a named face (``holes`` = all hole sides, ``outline`` = all
        sides of the outline)."""
        if name == "holes":
            return [self.facet_names[h.name] for h in self.geometry.all_holes()]
        if name == "outline" and self.geometry.outline_edges():
            return [self.facet_names[e] for e in self.geometry.outline_edges()]
        return [self.facet_names[name]]

    def facets(self, name: str) -> np.ndarray:
        """Local boundary facets of a named face (see :meth:`face_tags`)."""
        return self.facet_tags.indices[np.isin(self.facet_tags.values, self.face_tags(name))]


def add_shape(occ, shape: Shape) -> int:
    """Add the filled ``shape`` to gmsh's OCC kernel ``occ`` as a surface; returns its tag."""
    cx, cy = shape.center
    if shape.kind == "circle":
        return occ.addDisk(cx, cy, 0.0, shape.radius, shape.radius)
    if shape.kind == "ellipse":
        rx, ry = shape.width / 2, shape.height / 2
        if rx >= ry:
            return occ.addDisk(cx, cy, 0.0, rx, ry)
        disk = occ.addDisk(cx, cy, 0.0, ry, rx)  # OCC wants the major axis along x
        occ.rotate([(2, disk)], cx, cy, 0.0, 0, 0, 1, math.pi / 2)
        return disk
    if shape.kind == "rectangle":
        return occ.addRectangle(cx - shape.width / 2, cy - shape.height / 2, 0.0,
                                shape.width, shape.height)
    pts = [occ.addPoint(x, y, 0.0) for x, y in shape.points]
    lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    return occ.addPlaneSurface([occ.addCurveLoop(lines)])




#: gmsh's command-line options: one thread (the mesh is made on one rank).
GMSH_ARGUMENTS = ["-nt", "1"]
#: (2D algorithm, recombination algorithm) tried in turn until every cell is a hexahedron:
#: frontal-Delaunay for quads with the full-quad blossom first; on a surface whose boundary
#: the blossom cannot close with quadrilaterals only (e.g. a mirrored wedge with narrow
#: ligaments between holes, or beam bands close to an outline) Delaunay or the simple
#: full-quad recombination often can. Every attempt meshes the same sizes; a failed one
#: can leave gmsh unable to mesh at all, so the next attempt restarts it.
QUAD_ATTEMPTS = ((8, 3), (5, 3), (6, 2), (6, 3), (5, 2), (8, 2))


def _hexahedra_only(gmsh) -> str | None:
    """None if the generated 3D mesh is all 8-node hexahedra, else what it is."""
    types, _, _ = gmsh.model.mesh.getElements(3)
    if len(types) and all(t == 5 for t in types):
        return None
    return f"element types {[int(t) for t in types]}"


def build_hexahedral_model(geometry: PlateGeometry, gmsh) -> None:
    """:func:`build_gmsh_model` with the first of :data:`QUAD_ATTEMPTS` that meshes
    ``geometry`` with hexahedra only (in gmsh's current model, named after the geometry),
    or a RuntimeError listing what each attempt gave."""
    failures = []
    terminal = gmsh.option.getNumber("General.Terminal")
    for algorithm, recombination in QUAD_ATTEMPTS:
        if failures:  # a failed attempt can leave gmsh unable to mesh: start it afresh
            gmsh.finalize()
            gmsh.initialize(GMSH_ARGUMENTS, interruptible=False)
            gmsh.option.setNumber("General.Terminal", terminal)
        gmsh.model.add(geometry.name)
        try:
            build_gmsh_model(geometry, gmsh, algorithm, recombination)
        except ValueError:
            raise
        except Exception as err:  # gmsh raises a bare Exception ("Perfect Match failed")
            failures.append(f"{algorithm}/{recombination}: {err}")
            continue
        problem = _hexahedra_only(gmsh)
        if problem is None:
            return
        failures.append(f"{algorithm}/{recombination}: {problem}")
    raise RuntimeError("gmsh made no all-hexahedral mesh (2D algorithm/recombination: "
                       + "; ".join(failures) + "); try another mesh.size or mesh.rim_size")


def build_gmsh_model(geometry: PlateGeometry, gmsh, algorithm: int = 8,
                     recombination: int = 3) -> None:
    """Create the plate in the current gmsh model and mesh it (call on one rank)."""
    surfaces = _plate_surfaces(geometry, gmsh, algorithm)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", recombination)  # 3: blossom

    # Extrude layer by layer; each layer is a structured stack of hexahedra.
    occ = gmsh.model.occ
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


def build_triangle_model(geometry: PlateGeometry, gmsh) -> None:
    """The plate's flat mid-surface in the current gmsh model, meshed with triangles (the
    plate model, :mod:`hydrofold.plate`): the same surfaces, symmetry, embedded paths and
    sizes as the solid's mesh, one physical surface (tag 1), in a new gmsh model named after
    the geometry. Call on one rank."""
    if geometry.mesh.structured:
        raise ValueError("mesh.structured: the plate model meshes with triangles; use an "
                         "unstructured mesh (with mesh.symmetry to keep the plate's symmetry)")
    gmsh.model.add(geometry.name)
    surfaces = _plate_surfaces(geometry, gmsh, algorithm=6, band_edges=True)
    gmsh.model.addPhysicalGroup(2, [t for _, t in surfaces], tag=1, name="plate")
    gmsh.model.mesh.generate(2)


def _plate_surfaces(geometry: PlateGeometry, gmsh, algorithm: int, band_edges: bool = False
                    ) -> list[tuple[int, int]]:
    """The plate's flat surfaces (holes cut, split by regions or symmetry wedges, paths
    embedded) with their mesh sizes and 2D ``algorithm`` set; the model is synchronised.
    With ``band_edges`` the inner edges of the band rims along the outline and the holes
    are mesh lines too (:func:`band_edge_shapes`)."""
    occ = gmsh.model.occ
    check_holes(geometry)
    surface = add_shape(occ, geometry.outline)
    holes = geometry.all_holes()
    if holes:
        tools = [(2, add_shape(occ, h)) for h in holes]
        cut, _ = occ.cut([(2, surface)], tools)
        if len(cut) != 1:
            raise ValueError("the holes split the plate into several pieces")
        surface = cut[0][1]
    surfaces = [(2, surface)]
    shapes = [region.shape for region in geometry.regions] if geometry.mesh.conform_regions else []
    if band_edges:
        shapes += band_edge_shapes(geometry)
    if shapes:
        surfaces = _split_by_shapes(occ, surface, shapes)
    if geometry.mesh.symmetry:
        surfaces = _symmetric_surfaces(geometry, surfaces, occ, gmsh)
    occ.synchronize()

    size = geometry.mesh.size
    if geometry.mesh.structured and geometry.outline.kind == "polygon":
        occ.remove([(2, surface)], recursive=True)
        surfaces = _sector_surfaces(geometry.outline.polyline(), size, occ, gmsh)
    elif geometry.mesh.structured:
        _structured_rectangle(geometry, gmsh, surface)
    paths = _embed_paths(geometry, occ, gmsh, surfaces, bands=not band_edges)
    if geometry.mesh.symmetry:
        _copy_wedge_meshes(geometry, gmsh, surfaces)
    if not geometry.mesh.structured:
        _refine_near_curves(geometry, gmsh, surfaces, paths)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", min(geometry.mesh.rim_size or size / 2, size))
    gmsh.option.setNumber("Mesh.Algorithm", algorithm)  # 8: frontal-Delaunay for quads
    return surfaces


def _embed_paths(geometry: PlateGeometry, occ, gmsh, surfaces, bands: bool = True
                 ) -> list[int]:
    """Make the rims' open paths lines of the 2D mesh (so the extruded mesh has faces along
    them: a beam's, a band's edge follows them better; with ``bands`` false only the
    beams', the bands' edges being mesh lines already); returns their gmsh curves. On a
    symmetric mesh (one surface per wedge, the fundamental one first) the paths in the
    fundamental wedge are embedded there, their images in the images of the wedge, each
    image periodic with its original (gmsh copies the wedge's mesh with its lines)."""
    paths = [np.asarray(rim.path, dtype=float) for rim in geometry.rims
             if rim.path is not None and (bands or rim.is_beam)]
    if not paths:
        return []
    elements = [None]
    if geometry.mesh.symmetry:
        group = symmetry_group(geometry.mesh.symmetry)
        tol = geometry.symmetry_tolerance()
        paths = [p for p in paths if in_wedge(group, p, tol)]
        elements = group.elements
    if len(surfaces) != len(elements):
        raise ValueError("rims: a rim on a path needs a plate meshed as one surface per "
                         "wedge (mesh.structured and mesh.conform_regions cannot embed it)")
    wedge_curves = []
    for g in elements:
        curves = []
        for path in paths:
            image = path if g is None else path @ g.matrix.T
            tags = [occ.addPoint(x, y, 0.0) for x, y in image]
            curves += [occ.addLine(a, b) for a, b in zip(tags[:-1], tags[1:])]
        wedge_curves.append(curves)
    occ.synchronize()
    for (_, surface), curves in zip(surfaces, wedge_curves):
        gmsh.model.mesh.embed(1, curves, 2, surface)
    for g, curves in zip(elements[1:], wedge_curves[1:]):
        gmsh.model.mesh.setPeriodic(1, curves, wedge_curves[0], _affine(g))
    return [c for curves in wedge_curves for c in curves]


def _affine(g) -> list[float]:
    """The 4 × 4 affine map (row-major, as gmsh's setPeriodic takes it) of the in-plane
    group element ``g``."""
    affine = np.eye(4)
    affine[:2, :2] = g.matrix
    return affine.ravel().tolist()


def _refine_near_curves(geometry: PlateGeometry, gmsh, surfaces, paths: list[int]) -> None:
    """Cells of ``rim_size`` (default size / 2) at every rim's curve, beam path, hole and
    region boundary (within the widest band rim's width of them), growing to ``size`` over
    2 ``size``."""
    size = geometry.mesh.size
    fine = geometry.mesh.rim_size or size / 2
    if not fine < size:
        return
    # Each surface's own curves: their union's boundary misses the curves two surfaces share
    # (the boundaries of conforming regions).
    base_curves = sorted({t for _, t in gmsh.model.getBoundary(surfaces, combined=False,
                                                                 oriented=False)})
    rimmed = [name for rim in geometry.rims for name in rim.curves]
    near = [*geometry.all_holes(), *[region.shape for region in geometry.regions],
            *path_band_shapes(geometry)]
    curves = _curves_near(gmsh, base_curves, near)
    curves += [t for t in base_curves if t not in curves and any(
        geometry.curve_distance(name, _curve_midpoint(gmsh, t)[None])[0] < 1e-6
        for name in rimmed)]
    curves += [t for t in paths if t not in curves]
    band = max([rim.width for rim in geometry.rims if not rim.is_beam], default=0.0)
    if curves:
        dist = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(dist, "CurvesList", curves)
        gmsh.model.mesh.field.setNumber(dist, "Sampling", 200)
        thr = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(thr, "InField", dist)
        gmsh.model.mesh.field.setNumber(thr, "SizeMin", fine)
        gmsh.model.mesh.field.setNumber(thr, "SizeMax", size)
        gmsh.model.mesh.field.setNumber(thr, "DistMin", band)
        gmsh.model.mesh.field.setNumber(thr, "DistMax", band + 2 * size)
        gmsh.model.mesh.field.setAsBackgroundMesh(thr)
    if geometry.regions and not geometry.mesh.conform_regions:
        # Region boundaries that are not mesh lines: a distance to their polylines.
        boundaries = shapely.MultiLineString([shapely_curve(region.shape.polyline(512))
                                              for region in geometry.regions])
        gmsh.model.mesh.setSizeCallback(
            lambda dim, tag, x, y, z, lc: min(lc, _threshold(
                shapely.distance(boundaries, shapely.Point(x, y)), fine, size, band)))
    elif not curves:
        return
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)


def _threshold(distance: float, fine: float, size: float, band: float) -> float:
    """gmsh's Threshold field: ``fine`` within ``band``, linear to ``size`` at band + 2 size."""
    t = min(max((distance - band) / (2 * size), 0.0), 1.0)
    return fine + t * (size - fine)


def band_edge_shapes(geometry: PlateGeometry) -> list[Shape]:
    """The closed curves that bound the band rims inside the plate: the outline's band
    ``width`` inside the outline, a hole's outside the hole, a path's the curve ``width``
    around it (:func:`path_band_shapes`). Rims along single straight sides have none: their
    bands are the cells whose midpoints lie within ``width``."""
    spacing = geometry.mesh.rim_size or geometry.mesh.size / 2
    holes = {h.name: h for h in geometry.all_holes()}
    shapes = path_band_shapes(geometry)
    for rim in geometry.rims:
        if rim.is_beam or rim.path is not None:
            continue
        for name in rim.curves:
            if name == "outline":
                shapes.append(offset_shape(geometry.outline, -rim.width, spacing))
            for hole in holes.values() if name == "holes" else [holes.get(name)]:
                if hole is not None:
                    shapes.append(offset_shape(hole, rim.width, spacing))
    return shapes


def path_band_shapes(geometry: PlateGeometry) -> list[Shape]:
    """The closed curve around each band rim on a path: the points ``width`` from it (its
    round ends as polygons of about ``rim_size`` sides), the edge of the cells that are the
    band."""
    spacing = geometry.mesh.rim_size or geometry.mesh.size / 2
    rims = [rim for rim in geometry.rims if rim.path is not None and not rim.is_beam]
    paths = [(np.asarray(rim.path, dtype=float), rim.width) for rim in rims]
    if geometry.mesh.symmetry and paths:  # the fundamental wedge's and their exact images
        group = symmetry_group(geometry.mesh.symmetry)
        tol = geometry.symmetry_tolerance()
        paths = [(p @ g.matrix.T, w) for p, w in paths if in_wedge(group, p, tol)
                 for g in group.elements]
    shapes = []
    for path, width in paths:
        segments = max(2, math.ceil(math.pi * width / 2 / spacing))  # per quarter circle
        shapes.append(polygon_shape(shapely.LineString(path).buffer(width, quad_segs=segments)))
    return shapes


def _split_by_shapes(occ, surface: int, shapes: list[Shape]) -> list[tuple[int, int]]:
    """Fragment the plate's surface by the filled ``shapes``; returns the pieces of the
    plate (the parts of the shapes outside it are removed)."""
    tools = [(2, add_shape(occ, shape)) for shape in shapes]
    _, pieces = occ.fragment([(2, surface)], tools)
    plate = pieces[0]
    outside = {dt for piece in pieces[1:] for dt in piece} - set(plate)
    occ.remove(sorted(outside), recursive=True)
    return plate


def _symmetric_surfaces(geometry: PlateGeometry, plate: list[tuple[int, int]], occ, gmsh
                        ) -> list[tuple[int, int]]:
    """The plate's surfaces as wedges of its symmetry group (``mesh.symmetry``): the part of
    ``plate`` inside the fundamental wedge, and its images under the other elements
    (occ.rotate and occ.mirror keep circles exact), glued by a fragment (each image's mesh is
    made a copy of the fundamental part's by :func:`_copy_wedge_meshes`). Returns every
    wedge's surfaces, wedge by wedge in the order of the group's elements, the fundamental
    ones first; the model is synchronised."""
    group = symmetry_group(geometry.mesh.symmetry)
    radius = 2.0 * float(np.max(np.linalg.norm(geometry.outline.polyline(1024), axis=1)))
    corners = [occ.addPoint(x, y, 0.0) for x, y in wedge_polygon(group, radius)]
    lines = [occ.addLine(corners[i], corners[(i + 1) % len(corners)])
             for i in range(len(corners))]
    wedge = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    _, pieces = occ.fragment(plate, [(2, wedge)])  # fragment keeps region pieces apart
    inside = {dt for piece in pieces[:len(plate)] for dt in piece} & set(pieces[len(plate)])
    fundamental = sorted(inside)
    occ.remove(sorted({dt for piece in pieces for dt in piece} - inside), recursive=True)
    if not fundamental:
        raise ValueError("mesh.symmetry: the plate has no part in the fundamental wedge")
    wedges = [fundamental]
    for g in group.elements[1:]:
        image = occ.copy(fundamental)
        if g.kind == "rotation":
            occ.rotate(image, 0, 0, 0, 0, 0, 1, math.radians(g.angle))
        else:
            c, s = cos_sin(g.angle)
            occ.mirror(image, -s, c, 0.0, 0.0)  # the plane through the line, normal (−s, c)
        wedges.append(image)
    flat = [dt for w in wedges for dt in w]
    _, glued = occ.fragment(flat, [])
    occ.synchronize()
    if any(len(piece) != 1 for piece in glued):
        raise ValueError("mesh.symmetry: the wedges' images overlap")
    tag = {dt: piece[0] for dt, piece in zip(flat, glued)}
    return [tag[dt] for dt in flat]


def _copy_wedge_meshes(geometry: PlateGeometry, gmsh, surfaces) -> None:
    """Make each wedge's surfaces (``surfaces`` of :func:`_symmetric_surfaces`) periodic
    copies of the fundamental ones, with the group element's affine map (gmsh takes
    reflections too); after the paths are embedded, so that their lines are copied."""
    elements = symmetry_group(geometry.mesh.symmetry).elements
    count = len(surfaces) // len(elements)
    for k, g in enumerate(elements[1:], start=1):
        for source, target in zip(surfaces[:count], surfaces[k * count:(k + 1) * count]):
            gmsh.model.mesh.setPeriodic(2, [target[1]], [source[1]], _affine(g))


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


def _curve_midpoint(gmsh, tag: int) -> np.ndarray:
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    return np.array(gmsh.model.getValue(1, tag, [0.5 * (lo[0] + hi[0])]))[:2]


def _curves_near(gmsh, curve_tags: list[int], shapes: list[Shape]) -> list[int]:
    """The gmsh curves (of ``curve_tags``) whose midpoint lies on one of ``shapes``."""
    return [tag for tag in curve_tags
            if any(shape.distance(_curve_midpoint(gmsh, tag)[None])[0] < 1e-6
                   for shape in shapes)]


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
        for name, distance in side_distances(geometry).items():
            if distance(point[None, :2])[0] < 1e-6:
                sides.setdefault(name, []).append(s)
                break
    for name, surfaces in sides.items():
        gmsh.model.addPhysicalGroup(2, surfaces, tag=tags[name], name=name)


def mesh_plate(geometry: PlateGeometry, comm: MPI.Comm = MPI.COMM_WORLD,
               verbose: bool = False) -> PlateMesh:
    """Mesh ``geometry`` with gmsh on rank 0 and distribute it; tag regions and rims."""
    # A beam on a path is an integral over interior facets: they need both cells on every
    # rank that holds one.
    ghosts = (dolfinx.mesh.GhostMode.shared_facet
              if any(rim.path is not None for rim in geometry.rims)
              else dolfinx.mesh.GhostMode.none)
    mesh, cell_tags, facet_tags = distribute_gmsh(geometry, build_hexahedral_model, comm,
                                                  gdim=3, ghost_mode=ghosts, verbose=verbose)
    cell_tags, materials = _tag_cells(geometry, mesh, cell_tags)
    facet_tags = _tag_path_facets(geometry, mesh, facet_tags)
    return PlateMesh(geometry, mesh, cell_tags, facet_tags, materials, geometry.facet_tags())


def distribute_gmsh(geometry: PlateGeometry, build, comm: MPI.Comm, gdim: int,
                    ghost_mode: dolfinx.mesh.GhostMode, verbose: bool = False
                    ) -> compat.GmshMesh:
    """Run ``build(geometry, gmsh)`` on rank 0 (a ValueError there is raised on every rank)
    and distribute the gmsh model it makes as a dolfinx mesh with its tags."""
    import gmsh

    gmsh.initialize(GMSH_ARGUMENTS, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
        error = None
        if comm.rank == 0:
            try:
                build(geometry, gmsh)
            except ValueError as err:
                error = str(err)
        error = comm.bcast(error, root=0)
        if error:
            raise ValueError(error)
        return compat.mesh_from_gmsh(gmsh.model, comm, rank=0, gdim=gdim,
                                     ghost_mode=ghost_mode)
    finally:
        gmsh.finalize()


def facet_corners(mesh: dolfinx.mesh.Mesh, facets: np.ndarray) -> np.ndarray:
    """Coordinates (n × corners × 3, mm) of the corners of local ``facets``."""
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, mesh.topology.dim)
    return mesh.geometry.x[dolfinx.mesh.entities_to_geometry(mesh, fdim, facets)]


def _tag_path_facets(geometry: PlateGeometry, mesh: dolfinx.mesh.Mesh,
                     facet_tags: dolfinx.mesh.MeshTags) -> dolfinx.mesh.MeshTags:
    """``facet_tags`` plus the vertical faces along each beam rim's path (tag
    :func:`~hydrofold.geometry.path_facet_tag`): the facets whose corners all lie on it."""
    paths = [(j, np.asarray(rim.path, dtype=float)) for j, rim in enumerate(geometry.rims)
             if rim.path is not None]
    if not paths:
        return facet_tags
    fdim = mesh.topology.dim - 1
    facets = np.arange(mesh.topology.index_map(fdim).size_local
                       + mesh.topology.index_map(fdim).num_ghosts, dtype=np.int32)
    corners = facet_corners(mesh, facets)[..., :2]
    tol = 1e-6 * geometry.mesh.size
    indices, values = [facet_tags.indices], [facet_tags.values]
    for j, path in paths:
        distance = polyline_distance(path, corners.reshape(-1, 2), closed=False)
        on_path = np.all(distance.reshape(corners.shape[:2]) < tol, axis=1)
        indices.append(facets[on_path])
        values.append(np.full(np.count_nonzero(on_path), path_facet_tag(j), dtype=np.int32))
        length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
        if mesh.comm.allreduce(int(np.count_nonzero(on_path))) == 0:
            raise ValueError(f"{geometry.name}: rims[{j}]: no mesh face lies along its path "
                             f"({length:g} mm)")
    indices, values = np.concatenate(indices), np.concatenate(values)
    order = np.argsort(indices)
    return dolfinx.mesh.meshtags(mesh, fdim, indices[order], values[order])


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
        inside = points_inside(region.shape.polyline(), midpoints[:, :2])
        for i, layer in enumerate(geometry.layers):
            tag = REGION_TAG + 10 * r + i
            values[inside & (layer_of_cell == i + 1)] = tag
            materials.setdefault(region.materials.get(layer.name, layer.material), []).append(tag)
    for j, rim in enumerate(geometry.rims):
        if rim.is_beam:
            continue
        in_rim = rim.distance(geometry, midpoints) < rim.width
        if mesh.comm.allreduce(int(np.count_nonzero(in_rim[:imap.size_local]))) == 0:
            raise ValueError(
                f"{geometry.name}: rims[{j}] (on {rim.label()}, {rim.width} mm wide) "
                f"gets no cell: no cell midpoint lies within {rim.width} mm of its curves on "
                f"this mesh (mesh.size = {geometry.mesh.size} mm, rim_size = "
                f"{geometry.mesh.rim_size}); make the cells next to the rim smaller than its "
                f"width")
        values[in_rim] = RIM_TAG + j
        materials.setdefault(rim.material, []).append(RIM_TAG + j)
    return dolfinx.mesh.meshtags(mesh, tdim, cells, values), materials
