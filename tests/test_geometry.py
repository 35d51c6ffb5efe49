"""Plates as data and as meshes: regular polygons, patterns of holes and regions, and gmsh
plates with holes, hole rows and rims (tags, faces and rim bands measured).

The data tests need only NumPy; the meshing tests are marked ``dolfinx`` and import the FE
stack inside the test."""

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from hydrofold.config import ConfigError, from_table
from hydrofold.geometry import (
    RIM_TAG,
    HoleRow,
    Layer,
    MeshSize,
    Pattern,
    PlateGeometry,
    Region,
    Rim,
    Shape,
    load_geometry,
    signed_area,
)

GEOMETRIES = Path(__file__).resolve().parent.parent / "geometries"
LAYERS = [Layer("gel", "gel", 0.1), Layer("film", "film", 0.05)]


def plate_of(outline: Shape, **kwargs) -> PlateGeometry:
    return PlateGeometry(name="p", outline=outline, layers=LAYERS, mesh=MeshSize(size=0.5),
                         **kwargs)


# -- regular polygons -------------------------------------------------------------------------
def test_regular_polygon_is_the_polygon_of_its_corners():
    hexagon = Shape(kind="regular_polygon", sides=6, circumradius=2.0, center=(1.0, -1.0),
                    rotation=30.0)
    t = np.radians(30.0 + 60.0 * np.arange(6))
    corners = np.column_stack([1.0 + 2.0 * np.cos(t), -1.0 + 2.0 * np.sin(t)])
    assert np.allclose(hexagon.polyline(), corners, atol=1e-12)
    assert signed_area(hexagon.polyline()) > 0  # counter-clockwise
    assert hexagon.area() == pytest.approx(1.5 * math.sqrt(3) * 2.0**2, rel=1e-12)
    # The centre is an apothem R cos(π/n) from every side.
    assert hexagon.distance(np.array([[1.0, -1.0]]))[0] == pytest.approx(
        2.0 * math.cos(math.pi / 6), rel=1e-12)
    plate = plate_of(hexagon)
    assert plate.outline.kind == "polygon"
    assert np.allclose(plate.outline.points, corners, atol=1e-12)
    edges = plate.outline_edges()
    assert list(edges) == [f"edge{k}" for k in range(6)]
    assert np.allclose(edges["edge0"], corners[:2]) and np.allclose(edges["edge5"],
                                                                    corners[[5, 0]])
    assert [f for f in plate.facet_tags() if f.startswith("edge")] == list(edges)


def test_regular_polygon_has_a_corner_on_plus_y_by_default():
    """The default rotation (90°) gives the corner order of the plate files."""
    pentagon = plate_of(Shape(kind="regular_polygon", sides=5, circumradius=6.0)).outline
    assert pentagon.points[0] == pytest.approx((0.0, 6.0), abs=1e-12)
    assert pentagon.points[1] == pytest.approx((-5.706339097771, 1.85410196625), abs=1e-11)
    heptagon = load_geometry(GEOMETRIES / "plate-heptagon.toml").outline
    assert heptagon.kind == "polygon" and len(heptagon.points) == 7
    turned = load_geometry(GEOMETRIES / "plate-octagon-turned.toml").outline
    midpoint = 0.5 * (np.array(turned.points[-1]) + np.array(turned.points[0]))
    assert midpoint == pytest.approx((0.0, 6.0 * math.cos(math.pi / 8)), abs=1e-12)


def test_repeated_polygon_turns_one_period_about_its_centre():
    star = Shape(kind="polygon", points=[(1.0, 0.0), (3.0, 0.0)], repeat=4, center=(1.0, 1.0))
    assert np.allclose(star.polyline(), [(1, 0), (3, 0), (2, 1), (2, 3), (1, 2), (-1, 2),
                                         (0, 1), (0, -1)], atol=1e-12)
    plain = plate_of(star).outline
    assert plain.kind == "polygon" and plain.repeat is None and len(plain.points) == 8


# -- patterns ---------------------------------------------------------------------------------
def test_rotate_pattern_turns_holes_about_the_centre():
    hole = Shape(kind="circle", name="h", center=(3.0, 1.0), radius=0.5,
                 pattern=Pattern(kind="rotate", count=4, center=(0.0, 1.0)))
    plate = plate_of(Shape(kind="rectangle", width=10.0, height=10.0), holes=[hole],
                     hole_rows=[HoleRow(name="r", start=(-1, 4), end=(1, 4), count=2,
                                        radius=0.2)])
    assert [h.name for h in plate.holes] == ["h0", "h1", "h2", "h3"]
    assert all(h.pattern is None and h.radius == 0.5 for h in plate.holes)
    assert np.allclose([h.center for h in plate.holes], [(3, 1), (0, 4), (-3, 1), (0, -2)],
                       atol=1e-12)
    assert list(plate.facet_tags())[-6:] == ["h0", "h1", "h2", "h3", "r0", "r1"]
    assert plate.curve_names() == ["outline", "y_min", "x_max", "y_max", "x_min", "holes",
                                   "h0", "h1", "h2", "h3", "r0", "r1"]
    # A fan: 3 copies over 90 degrees, 30 degrees apart.
    fan = Pattern(kind="rotate", count=3, angle=90.0).place(Shape(kind="circle",
                                                                  center=(2.0, 0.0),
                                                                  radius=0.1))
    assert np.allclose([c.center for c in fan],
                       [(2, 0), (2 * math.cos(math.pi / 6), 1), (1, 2 * math.sin(math.pi / 3))])


def test_rotate_pattern_turns_a_rectangle_region_into_polygons():
    bar = Shape(kind="rectangle", center=(2.0, 0.0), width=2.0, height=1.0)
    region = Region(name="bar", shape=bar, materials={"film": "gel"},
                    pattern=Pattern(kind="rotate", count=2))  # turned by 0 and 180°
    plate = plate_of(Shape(kind="circle", radius=5.0), regions=[region])
    first, second = plate.regions
    assert (first.name, second.name) == ("bar0", "bar1")
    assert first.shape == bar  # copy 0 is the shape as written
    assert second.shape.kind == "polygon"  # a turned rectangle
    assert np.allclose(second.shape.points, -bar.polyline(), atol=1e-12)  # same corner order
    assert first.materials == second.materials == {"film": "gel"}


def test_row_pattern_moves_regions_and_takes_the_stacks_in_turn():
    stripe = Shape(kind="polygon", points=[(-0.5, -2), (0.5, -2), (1.5, 2), (0.5, 2)])
    stacks = [{"film": "gel"}, {"gel": "film"}]
    row = Region(name="s", shape=stripe, materials=stacks,
                 pattern=Pattern(kind="row", count=3, step=(2.0, 0.5)))
    centred = Region(name="c", shape=Shape(kind="circle", radius=0.2), materials=stacks[0],
                     pattern=Pattern(kind="row", count=4, step=(0.0, 1.0), centered=True))
    plate = plate_of(Shape(kind="rectangle", width=20.0, height=10.0), regions=[row, centred])
    assert [r.name for r in plate.regions] == ["s0", "s1", "s2", "c0", "c1", "c2", "c3"]
    for i, region in enumerate(plate.regions[:3]):
        assert np.allclose(region.shape.points, np.array(stripe.points) + i * np.array([2, 0.5]))
        assert region.materials == stacks[i % 2] and region.pattern is None
    assert [r.shape.center for r in plate.regions[3:]] == [(0, -1.5), (0, -0.5), (0, 0.5),
                                                          (0, 1.5)]


PATTERNED = """
name = "patterned"
outline = { kind = "regular_polygon", sides = 8, circumradius = 10.0, rotation = 22.5 }
[mesh]
size = 0.5
[[layers]]
name = "gel"
material = "gel"
thickness = 0.1
[[layers]]
name = "film"
material = "film"
thickness = 0.1
[[holes]]
kind = "circle"
name = "h"
center = [6.0, 0.0]
radius = 0.5
pattern = { kind = "rotate", count = 6 }
[[regions]]
name = "petal"
shape = { kind = "rectangle", center = [3.0, 0.0], width = 3.0, height = 1.0 }
pattern = { kind = "rotate", count = 4, center = [0.0, 0.0], angle = 360 }
materials = [{ gel = "film" }, { film = "gel" }]
"""


def test_patterns_from_a_file_expand_once():
    plate = from_table(PlateGeometry, tomllib.loads(PATTERNED), "patterned.toml")
    assert [h.name for h in plate.holes] == [f"h{i}" for i in range(6)]
    assert [r.name for r in plate.regions] == ["petal0", "petal1", "petal2", "petal3"]
    assert [r.materials for r in plate.regions] == [{"gel": "film"}, {"film": "gel"}] * 2
    assert np.allclose(plate.regions[1].shape.points, [(0.5, 1.5), (0.5, 4.5), (-0.5, 4.5),
                                                       (-0.5, 1.5)], atol=1e-12)
    # The demos replace the mesh of a loaded geometry: expanding again changes nothing.
    again = dataclasses.replace(plate, mesh=MeshSize(size=0.25))
    assert again.holes == plate.holes and again.regions == plate.regions
    assert again.outline == plate.outline


def test_flower_and_helix_files_are_patterns():
    flower = load_geometry(GEOMETRIES / "flower.toml")
    assert len(flower.outline.points) == 24
    assert [r.name for r in flower.regions] == [f"petal{k}" for k in range(8)]
    for k, petal in enumerate(flower.regions):
        tip = np.mean(petal.shape.points[1:3], axis=0)  # petal k points along 45 k degrees
        assert tip == pytest.approx(10 * np.array([math.cos(k * math.pi / 4),
                                                   math.sin(k * math.pi / 4)]), abs=1e-12)
        assert sorted(petal.materials) == (["top"] if k % 2 == 0 else ["middle", "top"])
    helix = load_geometry(GEOMETRIES / "helix-ribbon.toml")
    assert [r.name for r in helix.regions] == [f"stripe{i}" for i in range(11)]
    middle = np.mean(helix.regions[5].shape.points, axis=0)
    assert middle == pytest.approx((0.0, 0.0), abs=1e-12)
    assert helix.outline.width == pytest.approx(9 * 2 * math.sqrt(2), abs=1e-11)


def _with(table: str, old: str, new: str) -> dict:
    assert old in table
    return tomllib.loads(table.replace(old, new))


@pytest.mark.parametrize("old, new, message", [
    ("sides = 8", "sides = 2",
     r"^bad\.toml\.outline: regular_polygon: sides must be an integer >= 3, got 2$"),
    ("sides = 8", "sides = 6.5", r"^bad\.toml\.outline\.sides: expected an integer, got 6\.5$"),
    ("circumradius = 10.0", "circumradius = 0.0",
     r"^bad\.toml\.outline: regular_polygon: circumradius must be > 0 \(mm\), got 0\.0$"),
    ("count = 6", "count = 0", r"^bad\.toml\.holes\[0\]\.pattern\.count: must be > 0, got 0$"),
    ('kind = "rotate", count = 4', 'kind = "spiral", count = 4',
     r"^bad\.toml\.regions\[0\]\.pattern\.kind: 'spiral' is not one of rotate, row$"),
    ('kind = "rotate", count = 4', 'kind = "row", count = 4',
     r"^bad\.toml\.regions\[0\]\.pattern: pattern: center and angle are keys of rotate "),
    ("angle = 360", "angle = 720", r"^bad\.toml\.regions\[0\]\.pattern: pattern\.angle: 720 "
     "degrees over 4 copies puts copy 2 on top of copy 0$"),
    ("angle = 360", "step = [1, 0]",
     r"^bad\.toml\.regions\[0\]\.pattern: pattern: step and centered are keys of row"),
    ('pattern = { kind = "rotate", count = 4, center = [0.0, 0.0], angle = 360 }\n', "",
     r"^bad\.toml\.regions\[0\]: region 'petal': materials as a list .* needs a pattern"),
    ("rotation = 22.5 }", 'rotation = 22.5, pattern = { kind = "rotate", count = 2 } }',
     r"^bad\.toml: outline: a pattern makes copies; it is a key of holes and regions$"),
    ("width = 3.0, height = 1.0 }", 'width = 3.0, height = 1.0, pattern = { kind = "row", '
     "count = 2, step = [0, 1] } }",
     r"^bad\.toml\.regions\[0\]: region 'petal': the pattern is a key of the region, not "),
    ('kind = "rectangle", center = [3.0, 0.0], width = 3.0, height = 1.0',
     'kind = "ellipse", center = [3.0, 0.0], width = 3.0, height = 1.0',
     r"^bad\.toml: pattern: an ellipse turns by multiples of 180 degrees only .* got 90$"),
    ('name = "h"\n', "", r"^bad\.toml: holes: a hole with a pattern needs a name"),
    ("radius = 0.5\n", "radius = 0.5\nsides = 3\n",
     r"^bad\.toml\.holes\[0\]: circle 'h': sides, circumradius and rotation are keys of "
     "regular_polygon shapes$"),
])
def test_bad_polygons_and_patterns_give_one_message_naming_the_key(old, new, message):
    with pytest.raises(ConfigError, match=message):
        from_table(PlateGeometry, _with(PATTERNED, old, new), "bad.toml")


def test_pattern_names_must_stay_unique():
    twice = PATTERNED + PATTERNED[PATTERNED.index("[[regions]]"):]
    with pytest.raises(ConfigError, match=r"regions: duplicate names \['petal0', 'petal1', "):
        from_table(PlateGeometry, tomllib.loads(twice), "bad.toml")
    clash = _with(PATTERNED, "[[holes]]", '[[holes]]\nkind = "circle"\nname = "h1"\n'
                  "center = [-6.0, -3.0]\nradius = 0.3\n[[holes]]")
    with pytest.raises(ConfigError, match=r"holes: duplicate or reserved names \['h1'\]"):
        from_table(PlateGeometry, clash, "bad.toml")


# -- meshes -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def plate():
    from mpi4py import MPI

    from hydrofold.mesh import mesh_plate

    geometry = PlateGeometry(
        name="holes",
        outline=Shape(kind="polygon", points=[(-5, -4), (5, -4), (5, 4), (-5, 4)]),
        holes=[Shape(kind="circle", name="big", center=(-2.0, 0.0), radius=1.0)],
        hole_rows=[HoleRow(name="fold", start=(2.0, -2.0), end=(2.0, 2.0), count=3,
                           radius=0.3)],
        layers=[Layer("gel", "gel", 0.1), Layer("film", "film", 0.05, cells=2)],
        rims=[Rim(curves=["big"], width=0.4)],
        mesh=MeshSize(size=0.8, rim_size=0.1),
    )
    return mesh_plate(geometry, MPI.COMM_WORLD)


def integrate(mesh, measure):
    import dolfinx

    one = dolfinx.fem.Constant(mesh, 1.0)
    return mesh.comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * measure)))


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_layers_holes_and_faces(plate):
    import ufl

    mesh = plate.mesh
    holes_area = math.pi * 1.0**2 + 3 * math.pi * 0.3**2
    dx = ufl.Measure("dx", domain=mesh, subdomain_data=plate.cell_tags)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=plate.facet_tags)
    total = sum(integrate(mesh, dx(tuple(t))) for t in plate.materials.values())
    # Polygonal hole boundaries in the mesh: a few 1e-3 of the hole area.
    assert total == pytest.approx((80.0 - holes_area) * 0.15, rel=2e-3)
    assert integrate(mesh, ds(plate.facet_names["bottom"])) == pytest.approx(
        80.0 - holes_area, rel=2e-3)
    outline = [plate.facet_names[f"edge{k}"] for k in range(4)]  # polygon sides, in order
    assert integrate(mesh, ds(tuple(outline))) == pytest.approx(36 * 0.15)
    assert integrate(mesh, ds(plate.facet_names["edge1"])) == pytest.approx(8 * 0.15)
    assert mesh.comm.allreduce(len(plate.facets("outline"))) == sum(
        mesh.comm.allreduce(len(plate.facets(f"edge{k}"))) for k in range(4))
    assert integrate(mesh, ds(plate.facet_names["big"])) == pytest.approx(
        2 * math.pi * 0.15, rel=2e-3)
    for i in range(3):
        assert integrate(mesh, ds(plate.facet_names[f"fold{i}"])) == pytest.approx(
            2 * math.pi * 0.3 * 0.15, rel=5e-3)
    n_hole_facets = mesh.comm.allreduce(len(plate.facets("holes")))
    n_named = sum(mesh.comm.allreduce(len(plate.facets(n))) for n in ["big", "fold0", "fold1",
                                                                       "fold2"])
    assert n_hole_facets == n_named > 0


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_rim_band_around_the_hole(plate):
    import dolfinx
    import ufl

    mesh = plate.mesh
    dx = ufl.Measure("dx", domain=mesh, subdomain_data=plate.cell_tags)
    band = integrate(mesh, dx(RIM_TAG))
    exact = math.pi * (1.4**2 - 1.0**2) * 0.15
    # Cells whose centre lies within the width: refined to 0.1 mm, the band is resolved to a
    # few per cent.
    assert band == pytest.approx(exact, rel=0.05)
    tags = plate.cell_tags
    centres = dolfinx.mesh.compute_midpoints(mesh, 3, tags.indices[tags.values == RIM_TAG])
    r = np.linalg.norm(centres[:, :2] - [-2.0, 0.0], axis=1)
    assert np.all((r > 1.0) & (r < 1.4))


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_region_swaps_the_stack_of_a_fold_line():
    """A valley fold: gel and film swapped in a band across a strip (mesh aligned with it)."""
    import ufl
    from mpi4py import MPI

    from hydrofold.geometry import REGION_TAG
    from hydrofold.mesh import mesh_plate

    band = Shape(kind="rectangle", center=(0.0, 0.0), width=2.0, height=4.0)
    geometry = PlateGeometry(
        name="valley",
        outline=Shape(kind="rectangle", width=10.0, height=2.0),
        layers=[Layer("bottom", "gel", 0.1), Layer("top", "film", 0.05)],
        regions=[Region(name="valley", shape=band,
                        materials={"bottom": "film", "top": "gel"})],
        mesh=MeshSize(size=0.5, structured=True),
    )
    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    dx = ufl.Measure("dx", domain=plate.mesh, subdomain_data=plate.cell_tags)
    volume = {name: integrate(plate.mesh, dx(tuple(tags)))
              for name, tags in plate.materials.items()}
    # Outside the 2 mm band (8 × 2 mm): gel below, film above; inside (2 × 2 mm) swapped.
    assert volume["gel"] == pytest.approx(16 * 0.1 + 4 * 0.05)
    assert volume["film"] == pytest.approx(16 * 0.05 + 4 * 0.1)
    assert sorted(plate.materials["gel"]) == [1, REGION_TAG + 1]


def test_region_naming_a_missing_layer_is_refused():
    with pytest.raises(ValueError, match=r"region 'hinge' names layers \['gell'\]"):
        PlateGeometry(name="x", outline=Shape(kind="rectangle", width=1.0, height=1.0),
                      layers=[Layer("gel", "gel", 0.1)], mesh=MeshSize(size=0.5),
                      regions=[Region(name="hinge", shape=Shape(kind="circle", radius=0.2),
                                      materials={"gell": "film"})])


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_conforming_regions_make_an_oblique_stripe_exact():
    """A 45° PEGDA stripe across a ribbon: with ``conform_regions`` the unstructured mesh
    follows its edges, so the stripe's volume is exact and the pieces stay one solid."""
    import ufl
    from mpi4py import MPI

    from hydrofold.mesh import mesh_plate

    # Stripe between the lines x − y = −0.5 and x − y = 0.5 (1/√2 mm wide), past the ribbon.
    stripe = Shape(kind="polygon", points=[(-2.5, -2.0), (-1.5, -2.0), (2.5, 2.0), (1.5, 2.0)])
    geometry = PlateGeometry(
        name="stripe",
        outline=Shape(kind="rectangle", width=6.0, height=2.0),
        layers=[Layer("support", "film", 0.2, cells=2), Layer("top", "film", 0.05)],
        regions=[Region(name="stripe", shape=stripe, materials={"top": "gel"})],
        mesh=MeshSize(size=0.7, conform_regions=True),
    )
    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    mesh = plate.mesh
    dx = ufl.Measure("dx", domain=mesh, subdomain_data=plate.cell_tags)
    # Inside the 2 mm wide ribbon the stripe is a parallelogram of base 1 mm and height 2 mm.
    assert integrate(mesh, dx(tuple(plate.materials["gel"]))) == pytest.approx(2.0 * 0.05,
                                                                              rel=1e-10)
    assert integrate(mesh, dx(tuple(plate.materials["film"]))) == pytest.approx(
        12.0 * 0.25 - 2.0 * 0.05, rel=1e-10)
    # Exterior area: top, bottom and the four sides only (no duplicated inner faces).
    assert integrate(mesh, ufl.ds(domain=mesh)) == pytest.approx(2 * 12.0 + 16.0 * 0.25,
                                                                  rel=1e-10)
    assert integrate(mesh, ufl.Measure("ds", domain=mesh, subdomain_data=plate.facet_tags)(
        plate.facet_names["top"])) == pytest.approx(12.0, rel=1e-10)


@pytest.mark.dolfinx
def test_cells_along_a_conforming_region_boundary_are_of_rim_size():
    """A region boundary inside the plate is refined as rims and holes are: edges of
    ``rim_size`` on it (it is shared by two gmsh surfaces, not on their union's boundary;
    before 2026-12-24 it kept edges of ``size``: the airplane's creases)."""
    import gmsh

    from hydrofold.mesh import build_triangle_model

    stripe = Shape(kind="rectangle", center=(0.0, 0.0), width=8.0, height=1.0)
    geometry = PlateGeometry(
        name="stripe", outline=Shape(kind="rectangle", width=6.0, height=6.0), layers=LAYERS,
        regions=[Region(name="stripe", shape=stripe, materials={"film": "gel"})],
        mesh=MeshSize(size=1.0, rim_size=0.2, conform_regions=True))
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        build_triangle_model(geometry, gmsh)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = dict(zip(tags, coords.reshape(-1, 3)))
        _, _, nodes = gmsh.model.mesh.getElements(2)
    finally:
        gmsh.finalize()
    triangles = np.array([[xyz[t] for t in tri] for tri in nodes[0].reshape(-1, 3)])
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    on_boundary = np.all(np.isclose(np.abs(edges[:, :, 1]), 0.5, atol=1e-9), axis=1)
    lengths = np.linalg.norm(edges[on_boundary, 0] - edges[on_boundary, 1], axis=1)
    assert len(lengths) > 0 and lengths.max() < 1.5 * 0.2


def test_conforming_regions_need_an_unstructured_mesh():
    with pytest.raises(ValueError, match="conform_regions needs an unstructured mesh"):
        MeshSize(size=0.5, structured=True, conform_regions=True)


def regular_polygon(corners: int, radius: float = 3.0) -> Shape:
    a = np.pi / 2 + 2 * np.pi * np.arange(corners) / corners
    return Shape(kind="polygon", points=[(radius * np.cos(t), radius * np.sin(t)) for t in a])


def structured_sector_mesh(outline: Shape):
    """The structured sector mesh of ``outline`` (0.2 mm thick) and all its nodes (every
    rank)."""
    from hydrofold.mesh import mesh_plate

    plate = mesh_plate(PlateGeometry(name="sectors", outline=outline,
                                     layers=[Layer("a", "film", 0.2)],
                                     mesh=MeshSize(size=0.7, structured=True)))
    mesh = plate.mesh
    nodes = np.concatenate(mesh.comm.allgather(
        mesh.geometry.x[:mesh.geometry.index_map().size_local]))
    return mesh, nodes


def symmetry_error(nodes: np.ndarray, matrix: np.ndarray, center: tuple[float, float]) -> float:
    """Largest distance (mm) from an image of a node under the in-plane map ``matrix`` (2 × 2)
    about ``center`` to the nearest node: 0 when the map takes the mesh onto itself."""
    from scipy.spatial import cKDTree

    c = np.array([*center, 0.0])
    full = np.eye(3)
    full[:2, :2] = matrix
    return float(cKDTree(nodes).query((nodes - c) @ full.T + c)[0].max())


def turn(angle: float) -> np.ndarray:
    return np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])


def mirror(angle: float) -> np.ndarray:
    """Reflection about the line at ``angle`` (radians) from +x."""
    return np.array([[np.cos(2 * angle), np.sin(2 * angle)],
                     [np.sin(2 * angle), -np.cos(2 * angle)]])


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("corners", [5, 8])
def test_structured_polygon_mesh_keeps_the_polygons_symmetries(corners):
    """The sector mesh maps onto itself under the rotation by 2π/n and the mirror x → −x,
    and fills the polygon exactly."""
    import ufl

    outline = regular_polygon(corners)
    mesh, nodes = structured_sector_mesh(outline)
    assert integrate(mesh, ufl.dx(domain=mesh)) == pytest.approx(0.2 * outline.area(),
                                                                 rel=1e-12)
    assert symmetry_error(nodes, turn(2 * np.pi / corners), (0.0, 0.0)) < 1e-9
    assert symmetry_error(nodes, mirror(np.pi / 2), (0.0, 0.0)) < 1e-9
    cells = mesh.comm.allreduce(mesh.topology.index_map(3).size_local)
    assert cells % (3 * corners) == 0  # three transfinite quadrilaterals per sector


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_structured_regular_polygon_mesh_keeps_its_symmetries():
    """A regular_polygon off the origin and turned: the same sector mesh, symmetric under
    the turn by 60° about its centre and the mirror through its first corner."""
    import ufl

    outline = Shape(kind="regular_polygon", sides=6, circumradius=3.0, center=(1.0, -0.5),
                    rotation=15.0)
    mesh, nodes = structured_sector_mesh(outline)
    assert integrate(mesh, ufl.dx(domain=mesh)) == pytest.approx(0.2 * outline.area(),
                                                                 rel=1e-12)
    assert symmetry_error(nodes, turn(np.pi / 3), outline.center) < 1e-9
    assert symmetry_error(nodes, mirror(np.radians(15.0)), outline.center) < 1e-9
    cells = mesh.comm.allreduce(mesh.topology.index_map(3).size_local)
    assert cells % (3 * 6) == 0


def test_structured_mesh_refuses_a_non_convex_polygon():
    arrow = Shape(kind="polygon", points=[(0, 0), (4, 2), (0, 4), (1, 2)])
    with pytest.raises(ValueError, match="mesh.structured needs a convex polygon"):
        PlateGeometry(name="arrow", outline=arrow, layers=[Layer("a", "film", 0.2)],
                      mesh=MeshSize(size=0.5, structured=True))


@pytest.mark.parametrize("sides", [5, 6, 7, 8])
def test_regular_polygon_corners_are_exactly_mirror_symmetric(sides):
    """The default orientation (a corner on +y) is mirror-symmetric about the y axis to the
    last bit: round-off there seeds the nearly neutral orientation mode of a swelling plate
    (tests/bilayer/test_plates.py turned 4.5e-3° off its axis with cos/sin-computed
    corners)."""
    from hydrofold.geometry import Shape

    corners = Shape(kind="regular_polygon", sides=sides, circumradius=6.0).polyline()
    mirrored = corners * [-1.0, 1.0]
    assert corners[0, 0] == 0.0
    assert sorted(map(tuple, mirrored)) == sorted(map(tuple, corners))


def test_offset_shape_of_circles_and_polygons():
    """offset_shape: a circle's concentric circle; a rectangle's mitred offset is the
    rectangle grown (or shrunk) by the distance on every side; nothing left is an error."""
    from hydrofold.geometry import Shape, offset_shape

    hole = offset_shape(Shape(kind="circle", center=(1.0, 2.0), radius=1.5), 0.5, 0.25)
    assert (hole.kind, hole.center, hole.radius) == ("circle", (1.0, 2.0), 2.0)
    inner = offset_shape(Shape(kind="rectangle", width=10.0, height=6.0), -0.5, 0.25)
    corners = np.array(inner.points)
    assert inner.kind == "polygon" and len(corners) == 4
    np.testing.assert_allclose(np.sort(np.abs(corners), axis=0)[0], [4.5, 2.5], atol=1e-12)
    np.testing.assert_allclose(np.abs(corners).max(axis=0), [4.5, 2.5], atol=1e-12)
    ellipse = offset_shape(Shape(kind="ellipse", width=4.0, height=2.0), 0.5, 0.25)
    assert 32 <= len(ellipse.points) <= 80  # about 0.25 mm apart
    with pytest.raises(ValueError, match="nothing is left"):
        offset_shape(Shape(kind="circle", radius=0.4), -0.5, 0.25)
    with pytest.raises(ValueError, match="not one closed curve"):
        offset_shape(Shape(kind="rectangle", width=1.0, height=1.0), -0.6, 0.25)
