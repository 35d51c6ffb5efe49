"""Shapes from drawings: an SVG element (by ``id``) or the curves on a DXF ``layer`` become a
geometry's outline, holes, region shapes or beam paths, in mm, with curves flattened to a
stated tolerance.

In a geometry file a drawing reference stands where a shape or a path goes::

    outline = { kind = "drawing", file = "propeller.svg", id = "outline" }
    holes = [{ kind = "drawing", name = "vent", file = "plate.dxf", layer = "HOLES" }]
    [[rims]]
    path = { kind = "drawing", file = "propeller.svg", id = "beam0a" }

``file`` is relative to the geometry file. Units: ``scale`` (mm per drawing unit) defaults
to what the drawing states (an SVG's ``width`` in mm, cm, in, pt or pc with a ``viewBox``;
a DXF's ``$INSUNITS``); a drawing that states no physical size needs ``scale``. SVG y points
down the page, so it is flipped (y_mm = −(y − origin_y) × scale); DXF y points up.
``origin`` (drawing units) is the drawing point that becomes the plate's (0, 0).
``mirror = true`` reflects the curves about the plate's y axis (x → −x): the mirror-image
design from the same drawing.
:func:`resolve_drawings` replaces every reference of a geometry table by plain points before
the table is read, so the rest of hydrofold sees polygons and point lists only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hydrofold.config import ConfigError, from_table

#: Absolute units of an SVG length (a root width in one of them gives the drawing's size).
SVG_ABSOLUTE_UNITS = ("mm", "cm", "in", "pt", "pc")
#: CSS px per inch, as svgelements converts absolute lengths.
SVG_PPI = 96.0
#: mm per DXF drawing unit, by the header's $INSUNITS code (0: unitless).
DXF_UNITS_MM = {1: 25.4, 2: 304.8, 4: 1.0, 5: 10.0, 6: 1000.0, 8: 25.4e-6, 9: 25.4e-3,
                10: 914.4, 12: 1e-6, 13: 1e-3, 14: 100.0}


@dataclass(frozen=True)
class Drawing:
    """A reference to curves in a drawing file (the module docstring)."""

    file: str
    kind: str = "drawing"
    name: str = ""
    id: str = ""  # SVG: the element's id (a group stands for every shape in it)
    layer: str = ""  # DXF: every curve on this layer
    scale: float | None = None  # mm per drawing unit; default: the drawing's own units
    origin: tuple[float, float] = (0.0, 0.0)  # drawing units
    tolerance: float = 0.01  # mm: largest gap between a curve and its flattened polyline
    mirror: bool = False  # reflect about the plate's y axis (x -> -x)

    def __post_init__(self) -> None:
        suffix = Path(self.file).suffix.lower()
        if suffix not in (".svg", ".dxf"):
            raise ValueError(f"file: {self.file!r} is neither .svg nor .dxf")
        if suffix == ".svg" and (not self.id or self.layer):
            raise ValueError("an SVG drawing is referenced by id (the element's id), "
                             "not by layer")
        if suffix == ".dxf" and (not self.layer or self.id):
            raise ValueError("a DXF drawing is referenced by layer (its curves on that "
                             "layer), not by id")
        if self.scale is not None and not (self.scale > 0 and math.isfinite(self.scale)):
            raise ValueError(f"scale must be a number > 0 (mm per drawing unit), "
                             f"got {self.scale}")
        if not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise ValueError(f"tolerance must be > 0 (mm), got {self.tolerance}")

    @property
    def what(self) -> str:
        return f"id {self.id!r}" if self.id else f"layer {self.layer!r}"


@dataclass(frozen=True)
class Curve:
    """A flattened curve in mm: points (n, 2) and whether it closes on itself."""

    points: np.ndarray
    closed: bool


def read_curves(drawing: Drawing, base: Path) -> list[Curve]:
    """The curves ``drawing`` refers to, in mm, in drawing order."""
    path = (base / drawing.file).resolve()
    if not path.is_file():
        raise ValueError(f"file: no drawing {str(path)!r}")
    read = _svg_curves if path.suffix.lower() == ".svg" else _dxf_curves
    curves = read(path, drawing)
    if not curves:
        raise ValueError(f"{drawing.what}: {path.name} has no curve there")
    if drawing.mirror:
        curves = [Curve(c.points * np.array([-1.0, 1.0]), c.closed) for c in curves]
    return curves


def _svg_curves(path: Path, drawing: Drawing) -> list[Curve]:
    import svgelements as svg

    try:
        document = svg.SVG.parse(str(path), reify=True)
    except Exception as err:  # svgelements raises whatever its XML parser raises
        raise ValueError(f"{path.name} is not a readable SVG: {err}") from None
    element = document.get_element_by_id(drawing.id)
    if element is None:
        ids = sorted(e.id for e in document.elements() if getattr(e, "id", None))
        raise ValueError(f"id: {path.name} has no element {drawing.id!r}; ids: {ids}")
    # svgelements maps user units to CSS px through the viewport; undo that map so that
    # coordinates are the drawing's own units.
    viewport = svg.Matrix(document.viewbox_transform or "")
    to_user = ~viewport
    scale = drawing.scale or _svg_scale(document, viewport, path)
    shapes = ([e for e in element.select() if isinstance(e, svg.Shape)]
              if isinstance(element, svg.Group) else [element])
    # The curves are flattened where svgelements has them, in px: the tolerance in px.
    px_per_unit = min(abs(viewport.a), abs(viewport.d)) or 1.0
    tol = drawing.tolerance / scale * px_per_unit
    curves = []
    for shape in shapes:
        for points, closed in _svg_subpaths(svg.Path(shape), to_user, tol):
            mm = (points - np.asarray(drawing.origin)) * scale * np.array([1.0, -1.0])
            curves.append(Curve(mm, closed))
    return curves


def _svg_scale(document: Any, viewport: Any, path: Path) -> float:
    """mm per user unit, from the root's width in an absolute unit: svgelements maps user
    units to px through the viewport (its viewBox), and px are 1/96 in."""
    width = str(document.values.get("width", "")).strip()
    unit = width.lstrip("0123456789.+-eE")
    if unit not in SVG_ABSOLUTE_UNITS:
        raise ValueError(f"scale: {path.name} states no physical size (its width is "
                         f"{width or 'missing'}; a width in {', '.join(SVG_ABSOLUTE_UNITS)} "
                         "gives one); give scale (mm per drawing unit)")
    if not math.isclose(abs(viewport.a), abs(viewport.d)) or viewport.b or viewport.c:
        raise ValueError(f"scale: {path.name}: its viewBox stretches x and y differently; "
                         "give scale (mm per drawing unit)")
    return abs(viewport.a) * 25.4 / SVG_PPI


def _svg_subpaths(path: Any, to_user: Any, tol: float) -> list[tuple[np.ndarray, bool]]:
    """Each subpath of an svgelements Path (in px) flattened to ``tol`` (px), as points in
    user units and whether it is closed."""
    import svgelements as svg

    subpaths: list[tuple[list, bool]] = []
    for segment in path.segments():
        if isinstance(segment, svg.Move):
            subpaths.append(([segment.end], False))
            continue
        points, _ = subpaths[-1]
        if isinstance(segment, svg.Close):
            subpaths[-1] = (points, True)
            continue
        points.extend(_flatten(segment.point, tol)[1:])
    out = []
    for points, closed in subpaths:
        xy = np.array([to_user.point_in_matrix_space(p) for p in points], dtype=float)
        out.append(_tidy(xy, closed))
    return [c for c in out if len(c[0]) >= 2]


def _flatten(point, tol: float, t0: float = 0.0, t1: float = 1.0, depth: int = 0) -> list:
    """Points of a parametric curve ``point(t)`` on [t0, t1] (ends included) such that
    every chord stays within ``tol`` of the curve (checked at its quarter points)."""
    a, b = point(t0), point(t1)
    chord = np.array([b[0] - a[0], b[1] - a[1]], dtype=float)
    length = np.linalg.norm(chord)
    worst = 0.0
    for s in (0.25, 0.5, 0.75):
        p = point(t0 + s * (t1 - t0))
        d = np.array([p[0] - a[0], p[1] - a[1]], dtype=float)
        worst = max(worst, abs(chord[0] * d[1] - chord[1] * d[0]) / length
                    if length > 0 else float(np.linalg.norm(d)))
    if worst <= tol or depth >= 16:
        return [a, b]
    middle = 0.5 * (t0 + t1)
    return (_flatten(point, tol, t0, middle, depth + 1)[:-1]
            + _flatten(point, tol, middle, t1, depth + 1))


def _dxf_curves(path: Path, drawing: Drawing) -> list[Curve]:
    import ezdxf

    try:
        document = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFError) as err:
        raise ValueError(f"{path.name} is not a readable DXF: {err}") from None
    scale = drawing.scale
    if scale is None:
        units = document.header.get("$INSUNITS", 0)
        if units not in DXF_UNITS_MM:
            raise ValueError(f"scale: {path.name} states no units ($INSUNITS = {units}); "
                             "give scale (mm per drawing unit)")
        scale = DXF_UNITS_MM[units]
    entities = [e for e in document.modelspace() if e.dxf.layer == drawing.layer]
    if not entities:
        layers = sorted({e.dxf.layer for e in document.modelspace()})
        raise ValueError(f"layer: {path.name} has nothing on layer {drawing.layer!r}; "
                         f"layers: {layers}")
    curves = []
    for entity in entities:
        xy, closed = _tidy(*_dxf_points(entity, drawing.tolerance / scale, path.name))
        curves.append(Curve((xy - np.asarray(drawing.origin)) * scale, closed))
    return [c for c in curves if len(c.points) >= 2]


def _dxf_points(entity: Any, sagitta: float, file: str) -> tuple[np.ndarray, bool]:
    """A DXF curve's points (drawing units) and whether it is closed: lines exactly, arcs,
    circles, ellipses and splines by ezdxf's flattening (every chord within ``sagitta``),
    polylines piece by piece (their bulges are arcs)."""
    kind = entity.dxftype()
    if kind == "LINE":
        return np.array([entity.dxf.start, entity.dxf.end])[:, :2], False
    if kind in ("LWPOLYLINE", "POLYLINE"):
        points: list[np.ndarray] = []
        for piece in entity.virtual_entities():
            xy, _ = _dxf_points(piece, sagitta, file)
            if points and (np.linalg.norm(xy[-1] - points[-1])
                           < np.linalg.norm(xy[0] - points[-1])):
                xy = xy[::-1]  # an arc runs counter-clockwise, whichever way the bulge turns
            points.extend(xy if not points else xy[1:])
        closed = entity.closed if kind == "LWPOLYLINE" else entity.is_closed
        return np.array(points), bool(closed)
    if not hasattr(entity, "flattening"):
        raise ValueError(f"layer: {file}: a {kind} on layer {entity.dxf.layer!r} is not a "
                         "curve (lines, polylines, arcs, circles, ellipses, splines are)")
    return np.array([(v.x, v.y) for v in entity.flattening(sagitta)]), False


def _tidy(xy: np.ndarray, closed: bool) -> tuple[np.ndarray, bool]:
    """Drop repeated points; a curve that ends where it starts is closed (without the
    repeated end point)."""
    keep = np.ones(len(xy), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(xy, axis=0)) > 1e-12 * (1 + np.abs(xy[1:])), axis=1)
    xy = xy[keep]
    if len(xy) > 2 and np.allclose(xy[0], xy[-1], rtol=0, atol=1e-12 * (1 + np.abs(xy[0]).max())):
        return xy[:-1], True
    return xy, closed


# -- geometry tables -------------------------------------------------------------------------
def _is_reference(value: Any) -> bool:
    return isinstance(value, dict) and value.get("kind") == "drawing"


def _read(value: dict, base: Path, where: str) -> tuple[Drawing, list[Curve]]:
    """The reference at ``where`` and its curves; any problem is a ConfigError there."""
    drawing = from_table(Drawing, value, where)
    try:
        return drawing, read_curves(drawing, base)
    except ValueError as err:
        raise ConfigError(f"{where}: {err}") from None


def _polygons(value: dict, base: Path, where: str) -> tuple[Drawing, list[dict]]:
    """The reference at ``where`` and its curves as polygon tables (all must be closed)."""
    drawing, curves = _read(value, base, where)
    open_ = [i for i, c in enumerate(curves) if not c.closed or len(c.points) < 3]
    if open_:
        raise ConfigError(f"{where}: {drawing.what} in {drawing.file}: curve {open_[0]} is "
                          f"open; {where.rsplit('.', 1)[-1]} needs closed curves")
    return drawing, [{"kind": "polygon", "points": c.points.tolist()} for c in curves]


def _one_polygon(value: dict, base: Path, where: str) -> dict:
    drawing, shapes = _polygons(value, base, where)
    if len(shapes) != 1:
        raise ConfigError(f"{where}: {drawing.what} in {drawing.file} holds {len(shapes)} "
                          "curves; one is needed here")
    return dict(shapes[0], name=drawing.name) if drawing.name else shapes[0]


def _holes(value: dict, base: Path, where: str) -> list[dict]:
    """One hole per curve: ``name``, or ``name0``, ``name1``, ... for several."""
    drawing, shapes = _polygons(value, base, where)
    if not drawing.name:
        raise ConfigError(f"{where}: a hole from a drawing needs a name")
    names = ([drawing.name] if len(shapes) == 1
             else [f"{drawing.name}{k}" for k in range(len(shapes))])
    return [dict(shape, name=name) for shape, name in zip(shapes, names)]


def _path(value: dict, base: Path, where: str) -> list:
    drawing, curves = _read(value, base, where)
    if len(curves) != 1 or curves[0].closed:
        raise ConfigError(f"{where}: {drawing.what} in {drawing.file} must be one open curve "
                          f"(a beam path), got {len(curves)} curves"
                          + (", closed" if curves[0].closed else ""))
    return curves[0].points.tolist()


def resolve_drawings(table: dict[str, Any], source: Path) -> dict[str, Any]:
    """``table`` (a geometry file's, read from ``source``) with every drawing reference
    replaced by plain data: the outline and region shapes by one polygon each, each hole by
    one polygon per curve (several curves: holes ``{name}0``, ``{name}1``, ...), each rim
    path by its point list."""
    base = source.parent
    table = dict(table)
    if _is_reference(table.get("outline")):
        table["outline"] = _one_polygon(table["outline"], base, f"{source}.outline")
    if isinstance(table.get("holes"), list):
        table["holes"] = [
            expanded
            for i, hole in enumerate(table["holes"])
            for expanded in (_holes(hole, base, f"{source}.holes[{i}]")
                             if _is_reference(hole) else [hole])]
    for key, field, read in (("regions", "shape", _one_polygon), ("rims", "path", _path)):
        items = table.get(key)
        for i, item in enumerate(items if isinstance(items, list) else []):
            if isinstance(item, dict) and _is_reference(item.get(field)):
                item[field] = read(item[field], base, f"{source}.{key}[{i}].{field}")
    return table
