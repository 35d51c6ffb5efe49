"""gmsh plates with holes, hole rows and rims: tags, faces and rim bands measured."""

import math

import dolfinx
import numpy as np
import pytest
import ufl
from mpi4py import MPI

from hydrofold.geometry import (
    RIM_TAG,
    HoleRow,
    Layer,
    MeshSize,
    PlateGeometry,
    Rim,
    Shape,
)
from hydrofold.mesh import mesh_plate

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


@pytest.fixture(scope="module")
def plate():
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
    one = dolfinx.fem.Constant(mesh, 1.0)
    return mesh.comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * measure)))


def test_layers_holes_and_faces(plate):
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


def test_rim_band_around_the_hole(plate):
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


def test_region_swaps_the_stack_of_a_fold_line():
    """A valley fold: gel and film swapped in a band across a strip (mesh aligned with it)."""
    from hydrofold.geometry import REGION_TAG, Region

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
    from hydrofold.geometry import Region

    with pytest.raises(ValueError, match=r"region 'hinge' names layers \['gell'\]"):
        PlateGeometry(name="x", outline=Shape(kind="rectangle", width=1.0, height=1.0),
                      layers=[Layer("gel", "gel", 0.1)], mesh=MeshSize(size=0.5),
                      regions=[Region(name="hinge", shape=Shape(kind="circle", radius=0.2),
                                      materials={"gell": "film"})])


def test_conforming_regions_make_an_oblique_stripe_exact():
    """A 45° PEGDA stripe across a ribbon: with ``conform_regions`` the unstructured mesh
    follows its edges, so the stripe's volume is exact and the pieces stay one solid."""
    from hydrofold.geometry import Region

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


def test_conforming_regions_need_an_unstructured_mesh():
    with pytest.raises(ValueError, match="conform_regions needs an unstructured mesh"):
        MeshSize(size=0.5, structured=True, conform_regions=True)


def regular_polygon(corners: int, radius: float = 3.0) -> Shape:
    a = np.pi / 2 + 2 * np.pi * np.arange(corners) / corners
    return Shape(kind="polygon", points=[(radius * np.cos(t), radius * np.sin(t)) for t in a])


@pytest.mark.parametrize("corners", [5, 8])
def test_structured_polygon_mesh_keeps_the_polygons_symmetries(corners):
    """The sector mesh maps onto itself under the rotation by 2π/n and the mirror x → −x,
    and fills the polygon exactly."""
    from scipy.spatial import cKDTree

    outline = regular_polygon(corners)
    plate = mesh_plate(PlateGeometry(name="sectors", outline=outline,
                                     layers=[Layer("a", "film", 0.2)],
                                     mesh=MeshSize(size=0.7, structured=True)))
    mesh = plate.mesh
    assert integrate(mesh, ufl.dx(domain=mesh)) == pytest.approx(0.2 * outline.area(),
                                                                 rel=1e-12)
    nodes = np.concatenate(mesh.comm.allgather(
        mesh.geometry.x[:mesh.geometry.index_map().size_local]))
    a = 2 * np.pi / corners
    rotation = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    tree = cKDTree(nodes)
    assert tree.query(nodes @ rotation.T)[0].max() < 1e-9
    assert tree.query(nodes * [-1.0, 1.0, 1.0])[0].max() < 1e-9
    cells = mesh.comm.allreduce(mesh.topology.index_map(3).size_local)
    assert cells % (3 * corners) == 0  # three transfinite quadrilaterals per sector


def test_structured_mesh_refuses_a_non_convex_polygon():
    arrow = Shape(kind="polygon", points=[(0, 0), (4, 2), (0, 4), (1, 2)])
    with pytest.raises(ValueError, match="mesh.structured needs a convex polygon"):
        PlateGeometry(name="arrow", outline=arrow, layers=[Layer("a", "film", 0.2)],
                      mesh=MeshSize(size=0.5, structured=True))
