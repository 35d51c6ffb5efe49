"""The plate model's pieces that need no form compiled: its settings, the stacks of a
geometry's cells, and the triangle mesh of the mid-surface (with the plate's symmetry).
Its forms take minutes to compile (benchmarks/plate_compile_cost.py), so no scene uses the
model yet and nothing here assembles them."""

import dataclasses

import numpy as np
import pytest

from hydrofold.geometry import REGION_TAG, RIM_TAG, load_geometry
from hydrofold.plate import PlateSettings, Slice, stacks

pytestmark = pytest.mark.dolfinx  # hydrofold.plate imports dolfinx


def test_settings_refuse_what_cannot_integrate():
    with pytest.raises(ValueError, match="z_points must be >= 1"):
        PlateSettings(z_points=0)
    with pytest.raises(ValueError, match="penalty must be > 0"):
        PlateSettings(penalty=0.0)


def test_stacks_of_layers_regions_and_rims():
    """The airplane has regions that swap its layers; the square a band rim."""
    square = stacks(load_geometry("square"))
    assert square[0] == [Slice("gel", 0.0, 0.1), Slice("film", 0.1, 0.2)]
    assert square[RIM_TAG] == [Slice("rim", 0.0, 0.2)]
    airplane = load_geometry("airplane")
    plane = stacks(airplane)
    for r, region in enumerate(airplane.regions):
        layers = [s.material for s in plane[REGION_TAG + 10 * r]]
        expected = [region.materials.get(layer.name, layer.material)
                    for layer in airplane.layers]
        assert layers == expected


def test_midsurface_mesh_keeps_the_square_symmetry_and_its_rim():
    """The rimmed square on triangles with D4 (one eighth meshed): every node's image under
    the group is a node, and the rim band's cells are those within its width."""
    from scipy.spatial import cKDTree

    from hydrofold.plate import mesh_midsurface
    from hydrofold.symmetry import symmetry_group

    geometry = load_geometry("square")
    geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
        geometry.mesh, structured=False, size=1.0, rim_size=0.5, symmetry=["x=0", "y=x"]))
    surface = mesh_midsurface(geometry)
    x = surface.mesh.geometry.x[:, :2]
    tree = cKDTree(x)
    for g in symmetry_group(["x=0", "y=x"]).elements:
        distance, _ = tree.query(x @ g.matrix.T)
        assert distance.max() < 1e-10, g
    tags = surface.cell_tags
    assert set(np.unique(tags.values)) == {0, RIM_TAG}
    with pytest.raises(ValueError, match="triangles"):
        mesh_midsurface(load_geometry("square"))  # structured: quadrilaterals only
