"""Mirror symmetry: the groups mirror lines generate, the geometry checks, and meshes of plates
with holes that keep their group exactly (every node's and cell's image is a node and a cell
of the mesh, and its tags map onto tags)."""

import numpy as np
import pytest

from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Rim, Shape
from hydrofold.symmetry import mirror_group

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
    from scipy.spatial import cKDTree

    from hydrofold.mesh import mesh_plate

    geometry = corner_holes(corners, mirrors)
    plate = mesh_plate(geometry)
    x = plate.mesh.geometry.x
    cells = plate.mesh.geometry.dofmap
    tags = dict(zip(plate.cell_tags.indices.tolist(), plate.cell_tags.values.tolist()))
    tagged = {tuple(sorted(c)): tags[i] for i, c in enumerate(cells.tolist())}
    tree = cKDTree(x)
    for g in mirror_group(mirrors).elements:
        M = np.eye(3)
        M[:2, :2] = g.matrix
        distance, image = tree.query(x @ M.T)
        assert distance.max() < 1e-10, g
        for i, cell in enumerate(cells.tolist()):  # cells onto cells of the same material
            assert tagged.get(tuple(sorted(image[cell]))) == tags[i], g
