"""Shapes from drawings (hydrofold.drawing): SVG elements by id and DXF layers become
outlines, holes and beam paths in mm, curves flattened within the stated tolerance, and a bad
reference is one message naming the geometry file and key. Needs NumPy, shapely,
svgelements and ezdxf only."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from hydrofold.config import ConfigError
from hydrofold.geometry import Shape, load_geometry

LAYERS = """
[mesh]
size = 1.0

[[layers]]
name = "gel"
material = "gel"
thickness = 0.1
"""

SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="40mm"
     viewBox="0 0 {vb} {vb}">
  <path id="plate" d="M 0 0 L 20 0 L 20 20 L 0 20 Z"/>
  <circle id="round" cx="5" cy="5" r="2"/>
  <g id="row" transform="translate(10 10)">
    <circle cx="0" cy="0" r="1"/>
    <path d="M 3 -1 C 4 -1 4 1 3 1 L 2.5 0 Z"/>
  </g>
  <path id="beam" d="M 12 3 L 17 3 L 17 6"/>
</svg>
"""


def geometry_file(tmp_path: Path, body: str, width: str = "40mm", vb: float = 20) -> Path:
    (tmp_path / "plate.svg").write_text(SVG.format(width=width, vb=vb))
    path = tmp_path / "plate.toml"
    path.write_text(f'name = "drawn"\n{body}\n{LAYERS}')
    return path


def test_an_svg_outline_is_flipped_and_scaled_by_the_drawings_own_size(tmp_path):
    """40 mm over a viewBox 20 wide: 2 mm per unit; the page's y points down."""
    outline = 'outline = { kind = "drawing", file = "plate.svg", id = "plate" }'
    geometry = load_geometry(geometry_file(tmp_path, outline))
    corners = np.asarray(geometry.outline.points)
    assert np.allclose(corners, [[0, 0], [40, 0], [40, -40], [0, -40]])
    origin = ('outline = { kind = "drawing", file = "plate.svg", id = "plate", '
              'origin = [10, 10], scale = 0.5 }')
    corners = np.asarray(load_geometry(geometry_file(tmp_path, origin)).outline.points)
    assert np.allclose(corners, [[-5, 5], [5, 5], [5, -5], [-5, -5]])


@pytest.mark.parametrize("tolerance", [0.05, 0.001])
def test_curves_are_flattened_within_the_tolerance(tmp_path, tolerance):
    """A circle of radius 4 mm (2 units): every vertex on it, every chord within the
    tolerance of it, and no more vertices than the tolerance needs (a factor 4 margin)."""
    body = (f'outline = {{ kind = "drawing", file = "plate.svg", id = "plate" }}\n'
            f'holes = [{{ kind = "drawing", name = "round", file = "plate.svg", id = "round", '
            f'tolerance = {tolerance} }}]')
    (hole,) = load_geometry(geometry_file(tmp_path, body)).holes
    xy = np.asarray(hole.points) - [10.0, -10.0]
    assert np.allclose(np.linalg.norm(xy, axis=1), 4.0, atol=1e-9)
    angles = np.arctan2(xy[:, 1], xy[:, 0])
    turns = np.diff(np.unwrap(np.append(angles, angles[0])))  # every chord, the closing one too
    sagitta = 4.0 * (1 - np.cos(np.abs(turns) / 2))
    assert sagitta.max() <= tolerance
    needed = np.pi / np.arccos(1 - tolerance / 4.0)
    assert len(xy) <= 4 * needed


@pytest.mark.parametrize("units", [20, 2000])  # viewBox widths: 2 mm and 0.02 mm a unit
def test_the_tolerance_is_in_mm_whatever_the_drawings_units(tmp_path, units):
    k = units / 20
    (tmp_path / "fine.svg").write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" width="40mm" height="40mm" '
        f'viewBox="0 0 {units} {units}"><circle id="c" cx="{5 * k}" cy="{5 * k}" '
        f'r="{2 * k}"/></svg>')
    path = tmp_path / "fine.toml"
    path.write_text('name = "fine"\noutline = { kind = "drawing", file = "fine.svg", id = "c", '
                    'tolerance = 0.05 }\n' + LAYERS)
    xy = np.asarray(load_geometry(path).outline.points) - [10.0, -10.0]
    angles = np.arctan2(xy[:, 1], xy[:, 0])
    turns = np.diff(np.unwrap(np.append(angles, angles[0])))
    assert np.max(4.0 * (1 - np.cos(np.abs(turns) / 2))) <= 0.05
    assert len(xy) <= 4 * np.pi / np.arccos(1 - 0.05 / 4.0)


def test_a_group_gives_one_hole_per_shape_with_its_transform(tmp_path):
    body = ('outline = { kind = "drawing", file = "plate.svg", id = "plate" }\n'
            'holes = [{ kind = "drawing", name = "h", file = "plate.svg", id = "row" }]')
    holes = load_geometry(geometry_file(tmp_path, body)).holes
    assert [h.name for h in holes] == ["h0", "h1"]
    circle = np.asarray(holes[0].points)
    assert np.allclose(circle.mean(axis=0), [20.0, -20.0], atol=1e-3)  # translate(10 10)
    assert np.allclose(np.linalg.norm(circle - [20.0, -20.0], axis=1), 2.0)


def test_an_open_svg_path_is_a_beam_path(tmp_path):
    body = ('outline = { kind = "drawing", file = "plate.svg", id = "plate" }\n'
            '[[rims]]\nwidth = 0.5\npath = { kind = "drawing", file = "plate.svg", id = "beam" }')
    (rim,) = load_geometry(geometry_file(tmp_path, body)).rims
    assert np.allclose(rim.path, [[24, -6], [34, -6], [34, -12]])


def write_dxf(path: Path, units: int) -> None:
    import ezdxf

    document = ezdxf.new()
    document.header["$INSUNITS"] = units
    space = document.modelspace()
    space.add_lwpolyline([(0, 0), (3, 0), (3, 2), (0, 2)], close=True,
                         dxfattribs={"layer": "OUTLINE"})
    space.add_circle((1, 1), 0.25, dxfattribs={"layer": "HOLES"})
    space.add_circle((2, 1), 0.25, dxfattribs={"layer": "HOLES"})
    space.add_line((0.5, 0.5), (2.5, 0.5), dxfattribs={"layer": "BEAM"})
    # A slot: two straight sides and two half circles of radius 0.1 (bulge 1: 180 degrees).
    space.add_lwpolyline([(1.2, 1.6, 0, 0, 0), (1.8, 1.6, 0, 0, 1), (1.8, 1.8, 0, 0, 0),
                          (1.2, 1.8, 0, 0, 1)], format="xyseb", close=True,
                         dxfattribs={"layer": "SLOT"})
    document.saveas(path)


@pytest.mark.parametrize("units, mm", [(4, 1.0), (5, 10.0)])  # mm, cm
def test_a_dxf_gives_outline_holes_and_path_in_its_units(tmp_path, units, mm):
    write_dxf(tmp_path / "plate.dxf", units)
    path = tmp_path / "plate.toml"
    path.write_text(
        'name = "dxf"\n'
        'outline = { kind = "drawing", file = "plate.dxf", layer = "OUTLINE" }\n'
        'holes = [{ kind = "drawing", name = "h", file = "plate.dxf", layer = "HOLES", '
        'tolerance = 0.002 }]\n'
        '[[rims]]\nwidth = 0.1\npath = { kind = "drawing", file = "plate.dxf", layer = "BEAM" }\n'
        + LAYERS)
    geometry = load_geometry(path)
    assert np.allclose(geometry.outline.points, mm * np.array([[0, 0], [3, 0], [3, 2], [0, 2]]))
    assert [h.name for h in geometry.holes] == ["h0", "h1"]
    for hole, x in zip(geometry.holes, (1.0, 2.0)):
        radii = np.linalg.norm(np.asarray(hole.points) - mm * np.array([x, 1.0]), axis=1)
        assert np.allclose(radii, 0.25 * mm, atol=1e-9)
        assert hole.area() == pytest.approx(np.pi * (0.25 * mm) ** 2, rel=2e-2)
    assert np.allclose(geometry.rims[0].path, mm * np.array([[0.5, 0.5], [2.5, 0.5]]))


def test_a_dxf_polyline_with_bulges_is_flattened_along_its_arcs(tmp_path):
    write_dxf(tmp_path / "plate.dxf", 4)
    path = tmp_path / "plate.toml"
    path.write_text('name = "dxf"\noutline = { kind = "drawing", file = "plate.dxf", '
                    'layer = "OUTLINE" }\nholes = [{ kind = "drawing", name = "slot", '
                    'file = "plate.dxf", layer = "SLOT", tolerance = 1e-4 }]\n' + LAYERS)
    (slot,) = load_geometry(path).holes
    xy = np.asarray(slot.points)
    assert xy[:, 0].min() == pytest.approx(1.1, abs=1e-9)  # the arcs bulge outwards
    assert xy[:, 0].max() == pytest.approx(1.9, abs=1e-9)
    assert slot.area() == pytest.approx(0.6 * 0.2 + np.pi * 0.01, rel=1e-3)


def test_the_propeller_from_its_drawing_is_the_propeller_as_typed():
    """geometries/propeller.svg holds the outline that is the polygon of one period
    repeated three times (its hub corner exactly on the hub circle), and the beams that
    were typed to 4 decimals."""
    geometry = load_geometry("propeller")
    hub = 2.5 * np.cos(np.radians(30.0))
    period = [[2.0, 1.5], [2.0, 9.0], [-2.0, 9.0], [-2.0, 1.5], [-hub, 1.25]]
    typed = Shape(kind="polygon", points=period, repeat=3).polyline()
    assert np.allclose(geometry.outline.polyline(), typed, atol=1e-10)
    beams = [rim.path for rim in geometry.rims if rim.path is not None]
    assert np.allclose(beams[0], [[-0.57, 3.907], [1.429, 6.4058]])
    assert np.allclose(beams[2], [[-3.0986, -2.4472], [-6.2621, -1.9654]], atol=1e-4)
    assert np.allclose(beams[5], [[5.8577, -4.0402], [4.6932, -1.0596]][::-1], atol=1e-4)


def test_a_mirrored_drawing_gives_the_mirror_image():
    """propeller-left reads propeller.svg with mirror = true: x -> -x, point for point."""
    right, left = load_geometry("propeller"), load_geometry("propeller-left")
    flip = np.array([-1.0, 1.0])
    assert np.array_equal(np.asarray(left.outline.points), np.asarray(right.outline.points) * flip)
    paths = [(a.path, b.path) for a, b in zip(right.rims, left.rims) if a.path is not None]
    assert len(paths) == 6
    for a, b in paths:
        assert np.array_equal(np.asarray(b), np.asarray(a) * flip)


@pytest.mark.parametrize("reference, message", [
    ('{ kind = "drawing", file = "none.svg", id = "plate" }', r"file: no drawing"),
    ('{ kind = "drawing", file = "plate.svg", id = "nope" }',
     r"id: plate\.svg has no element 'nope'; ids: \['beam', 'plate', 'round', 'row'\]"),
    ('{ kind = "drawing", file = "plate.svg", id = "beam" }', r"curve 0 is open"),
    ('{ kind = "drawing", file = "plate.svg", id = "row" }', r"holds 2 curves; one is needed"),
    ('{ kind = "drawing", file = "plate.svg", layer = "A" }', r"referenced by id"),
    ('{ kind = "drawing", file = "plate.png", id = "plate" }', r"neither \.svg nor \.dxf"),
    ('{ kind = "drawing", file = "plate.svg", id = "plate", scale = -1 }', r"scale must be"),
    ('{ kind = "drawing", file = "plate.svg", id = "plate", colour = 1 }', r"unknown key colour"),
])
def test_bad_drawing_references_name_the_file_and_key(tmp_path, reference, message):
    path = geometry_file(tmp_path, f"outline = {reference}")
    with pytest.raises(ConfigError, match=re.escape(f"{path}.outline: ") + ".*" + message):
        load_geometry(path)


def test_an_svg_without_physical_size_needs_a_scale(tmp_path):
    path = geometry_file(tmp_path, 'outline = { kind = "drawing", file = "plate.svg", '
                                   'id = "plate" }', width="200")
    with pytest.raises(ConfigError, match=r"outline: scale: plate\.svg states no physical "
                                          r"size .* give scale"):
        load_geometry(path)
    scaled = path.read_text().replace('id = "plate" }', 'id = "plate", scale = 0.25 }')
    path.write_text(scaled)
    assert np.allclose(load_geometry(path).outline.points[2], [5.0, -5.0])


def test_a_missing_dxf_layer_lists_the_layers(tmp_path):
    write_dxf(tmp_path / "plate.dxf", 4)
    path = tmp_path / "plate.toml"
    path.write_text('name = "dxf"\noutline = { kind = "drawing", file = "plate.dxf", '
                    'layer = "PLATE" }\n' + LAYERS)
    layers = r"\['BEAM', 'HOLES', 'OUTLINE', 'SLOT'\]"
    with pytest.raises(ConfigError, match=r"outline: layer: plate\.dxf has nothing on layer "
                                          r"'PLATE'; layers: " + layers):
        load_geometry(path)


def test_a_self_intersecting_outline_is_refused():
    with pytest.raises(ValueError, match=r"polygon: its sides cross or touch each other"):
        Shape(kind="polygon", points=[(0, 0), (1, 1), (1, 0), (0, 1)])
