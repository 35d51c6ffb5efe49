"""Symmetry: the groups mirror lines (or an n-fold rotation) generate, the geometry checks, and
meshes of plates with holes and beam paths that keep their group exactly (every node's and
cell's image is a node and a cell of the mesh, and its tags map onto tags)."""

import numpy as np
import pytest

from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Rim, Shape, load_geometry
from hydrofold.symmetry import in_wedge, mirror_group, symmetry_group

LAYERS = [Layer("gel", "gel", 0.1), Layer("film", "film", 0.1)]
CORNERS = {"pp": (3.6, 3.6), "mp": (-3.6, 3.6), "pm": (3.6, -3.6), "mm": (-3.6, -3.6)}


def corner_holes(corners, mirrors, rims=True, size=0.5) -> PlateGeometry:
    """The 10 mm square with 1 mm holes at the named corners, rims on outline and holes."""
    holes = [Shape(kind="circle", name=f"h_{c}", center=CORNERS[c], radius=1.0)
             for c in corners]
    return PlateGeometry(
        name="corners", outline=Shape(kind="rectangle", width=10.0, height=10.0),
        layers=LAYERS, mesh=MeshSize(size=size, symmetry=list(mirrors)), holes=holes,
        rims=[Rim(curves=["outline", "holes"], width=0.25)] if rims else [])


# -- groups and checks (NumPy only) -----------------------------------------------------------
@pytest.mark.parametrize("mirrors, order, opening", [
    (["x=0"], 2, 180.0), (["y=x"], 2, 180.0), (["x=0", "y=0"], 4, 90.0),
    (["x=0", "y=x"], 8, 45.0), ([0, 30], 12, 30.0), (["y=x", "y=-x"], 4, 90.0)])
def test_mirrors_generate_their_dihedral_group(mirrors, order, opening):
    group = mirror_group(mirrors)
    assert len(group.elements) == order
    assert group.opening == pytest.approx(opening)
    matrices = [g.matrix for g in group.elements]
    for a in matrices:  # closed under products, and every element is orthogonal
        np.testing.assert_allclose(a @ a.T, np.eye(2), atol=1e-15)
        for b in matrices:
            assert any(np.allclose(a @ b, c, atol=1e-12) for c in matrices)


@pytest.mark.parametrize("n", [2, 3, 6])
def test_rotation_group_has_n_turns_and_a_wedge_centred_on_y(n):
    group = symmetry_group([f"C{n}"])
    assert [g.kind for g in group.elements] == ["rotation"] * n
    assert group.opening == pytest.approx(360.0 / n)
    assert group.start + group.opening / 2 == pytest.approx(90.0)
    turn = group.elements[1].matrix
    np.testing.assert_allclose(np.linalg.matrix_power(turn, n), np.eye(2), atol=1e-14)
    assert in_wedge(group, np.array([[0.0, 1.0], [0.0, 0.0]]))
    assert not in_wedge(group, np.array([[0.0, -1.0]]))


@pytest.mark.parametrize("spec, message", [
    (["C3", "x=0"], "stands alone"), (["C1"], "2 ... 360"), (["C0"], "2 ... 360")])
def test_bad_rotation_groups_are_refused(spec, message):
    with pytest.raises(ValueError, match=message):
        symmetry_group(spec)


def _plate_with_paths(paths, symmetry) -> PlateGeometry:
    return PlateGeometry(name="p", outline=Shape(kind="rectangle", width=10.0, height=10.0),
                         layers=LAYERS, mesh=MeshSize(size=0.5, symmetry=symmetry),
                         rims=[Rim(path=p, width=0.25) for p in paths])


def test_rim_paths_must_have_their_images_and_one_in_the_wedge():
    beam = [(1.0, 1.0), (3.0, 2.0)]
    image = [(-1.0, -1.0), (-3.0, -2.0)]  # turned by 180 degrees
    _plate_with_paths([beam, image], ["C2"])  # an orbit with one path in the wedge y >= 0
    with pytest.raises(ValueError, match=r"rims\[0\]\.path has no image under the rotation"):
        _plate_with_paths([beam], ["C2"])
    with pytest.raises(ValueError, match=r"rims\[0\]\.path crosses the edge"):
        _plate_with_paths([[(0.0, -2.0), (0.0, 2.0)]], ["C2"])  # its own image, across y = 0
    with pytest.raises(ValueError, match="has no image under the reflection"):
        _plate_with_paths([beam, image], ["x=0"])


@pytest.mark.parametrize("mirrors, message", [
    ([0, 41.41], "no finite group"), (["x=1"], "not a mirror line"), ([], None)])
def test_mirror_lines_that_make_no_group_are_refused(mirrors, message):
    if message is None:
        corner_holes(["pp"], mirrors)  # no symmetry asked: nothing to check
        return
    with pytest.raises(ValueError, match=message):
        corner_holes(["pp"], mirrors)


@pytest.mark.parametrize("corners, mirrors, message", [
    (["pp"], ["x=0"], "hole 'h_pp' has no image"),
    (["pp", "mp", "pm"], ["y=-x"], "has no image"),
    (["pp", "mp"], ["x=0", "y=0"], "has no image"),
])
def test_a_plate_without_the_symmetry_asked_for_is_refused(corners, mirrors, message):
    with pytest.raises(ValueError, match=message):
        corner_holes(corners, mirrors)


def test_rims_must_share_the_symmetry():
    with pytest.raises(ValueError, match=r"rims\[0\]"):
        PlateGeometry(name="p", outline=Shape(kind="rectangle", width=10.0, height=10.0),
                      layers=LAYERS, mesh=MeshSize(size=0.5, symmetry=["y=x"]),
                      holes=[Shape(kind="circle", name=f"h_{c}", center=CORNERS[c],
                                   radius=1.0) for c in ("pm", "mp")],
                      rims=[Rim(curves=["h_pm"], width=0.25)])
    with pytest.raises(ValueError, match="unstructured"):
        MeshSize(size=0.5, structured=True, symmetry=["x=0"])


# -- meshes -----------------------------------------------------------------------------------
@pytest.mark.dolfinx
@pytest.mark.parametrize("corners, mirrors", [
    (["pp", "mp", "pm", "mm"], ["x=0", "y=x"]),  # D4, from two generators
    (["pp", "mp"], ["x=0"]),
    (["pp"], ["y=x"]),
    (["pp", "mm"], ["y=x", "y=-x"]),  # two mirrors and the half turn
    (["pp", "mp", "pm"], ["y=x"]),
])
def test_symmetric_mesh_maps_onto_itself(corners, mirrors):
    from hydrofold.mesh import mesh_plate

    assert_mesh_keeps(mesh_plate(corner_holes(corners, mirrors)), mirror_group(mirrors))


def assert_mesh_keeps(plate, group) -> None:
    """Every element of ``group`` maps the mesh's nodes onto nodes, its cells onto cells
    of the same material and its tagged faces onto faces of the same kind (along a rim's
    path or not)."""
    import dolfinx
    from scipy.spatial import cKDTree

    from hydrofold.geometry import FACET_PATH

    mesh = plate.mesh
    x = mesh.geometry.x
    fdim = mesh.topology.dim - 1
    material = {tag: name for name, tags in plate.materials.items() for tag in tags}
    kinds = {fdim: [v >= FACET_PATH for v in plate.facet_tags.values.tolist()],
             fdim + 1: [material[v] for v in plate.cell_tags.values.tolist()]}
    by_nodes = {}
    for dim, entities in ((fdim, plate.facet_tags.indices), (fdim + 1, plate.cell_tags.indices)):
        nodes = dolfinx.mesh.entities_to_geometry(mesh, dim, entities)
        by_nodes[dim] = {tuple(sorted(n)): k for n, k in zip(nodes.tolist(), kinds[dim])}
    tree = cKDTree(x)
    for g in group.elements:
        M = np.eye(3)
        M[:2, :2] = g.matrix
        distance, image = tree.query(x @ M.T)
        assert distance.max() < 1e-10, g
        for dim, tagged in by_nodes.items():
            for nodes, value in tagged.items():
                assert tagged.get(tuple(sorted(image[list(nodes)]))) == value, (g, dim, value)



@pytest.mark.dolfinx
@pytest.mark.parametrize("name", ["propeller", "propeller-left"])
def test_propeller_mesh_keeps_its_threefold_rotation(name):
    """The chiral propeller (C3, beams on paths from its drawing): nodes, cells with their
    rim tags and the faces along the beams map onto themselves under the turns."""
    from hydrofold.geometry import RIM_TAG, path_facet_tag
    from hydrofold.mesh import mesh_plate

    plate = mesh_plate(load_geometry(name))
    assert len({t for t in plate.cell_tags.values if t >= RIM_TAG}) == 7  # 6 beams, outline
    assert {path_facet_tag(j) for j in range(6)} <= set(plate.facet_tags.values.tolist())
    assert_mesh_keeps(plate, symmetry_group(["C3"]))
