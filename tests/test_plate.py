"""The plate model's pieces: its settings, the stacks of a geometry's cells, the triangle
mesh of the mid-surface (with the plate's symmetry), and the stacks' laminates (their
natural states and moments). No scene uses the model yet; its path on the square is
benchmarks/plate_square.py (benchmarks/RESULTS.md)."""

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


@pytest.fixture(scope="module")
def plate_square():
    from hydrofold.plate import PlateSolid, mesh_midsurface
    from hydrofold.scene import load_scene

    scene = load_scene("square-ci")
    geometry = dataclasses.replace(scene.geometry, mesh=dataclasses.replace(
        scene.geometry.mesh, structured=False, size=2.0, rim_size=1.0))
    return PlateSolid(mesh_midsurface(geometry), scene.materials)


def test_the_laminates_natural_state_follows_mu(plate_square):
    """At mu0 the gel/film stack is free in its reference (A = I, B = 0); as mu falls the gel
    shrinks under the inert film, so the mid-surface shrinks and curves (the film side
    convex: B < 0 with n pointing up to the film) by ever more; the rim, gel-free, stays.
    Each state is a minimum: the probe's gradient vanishes there, its Hessian is positive."""
    solid = plate_square
    plain, rim = solid._probes[0], solid._probes[RIM_TAG]
    reference = np.r_[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(plain.state[:6], reference, atol=1e-10)
    curvatures = []
    for mu in (-0.0102, -0.011, -0.02):
        solid.mu = mu
        A11, A22, A12, B11, B22, B12 = plain.state[:6]
        assert A11 == pytest.approx(A22, rel=1e-12) and A11 < 1.0 and abs(A12) < 1e-12
        assert B11 == pytest.approx(B22, rel=1e-10) and B11 < 0.0 and abs(B12) < 1e-12
        curvatures.append(B11)
        assert np.abs(plain._evaluate(plain.state, 1)).max() < 1e-12
        hessian = plain._evaluate(plain.state, 2).reshape(len(plain.state), -1)
        assert np.linalg.eigvalsh(hessian).min() > 0
        np.testing.assert_allclose(rim.state[:6], reference, atol=1e-10)
    assert curvatures[0] > curvatures[1] > curvatures[2]


def test_the_laminate_moment_vanishes_at_the_natural_state_and_is_linear(plate_square):
    """M of laminate_moment: zero at the natural (A, B); a change of B11 alone gives the
    condensed Hessian's entries; its mu-rate matches a difference of two mus."""
    import ufl

    from hydrofold.plate import laminate_moment, laminate_moment_rate

    solid = plate_square
    solid.mu = -0.011
    here = solid._probes[0].laminate()
    natural = here[18:]

    def moment(coefficients, x):
        A = ufl.as_matrix([[x[0], x[2]], [x[2], x[1]]])
        B = ufl.as_matrix([[x[3], x[5]], [x[5], x[4]]])
        M = laminate_moment(ufl.as_vector(list(coefficients)), A, B)
        return np.array([[float(M[i, j]) for j in range(2)] for i in range(2)])

    np.testing.assert_allclose(moment(here, natural), 0.0, atol=1e-16)
    bent = natural + np.r_[0, 0, 0, 0.01, 0, 0]
    rows = here[:18].reshape(3, 6)
    np.testing.assert_allclose(moment(here, bent), [[0.01 * rows[0, 3], 0.005 * rows[2, 3]],
                                                    [0.005 * rows[2, 3], 0.01 * rows[1, 3]]],
                               rtol=1e-12)
    solid.mu = -0.011 + 1e-5
    above = solid._probes[0].laminate()
    solid.mu = -0.011
    rate = (above - here) / 1e-5
    A = ufl.as_matrix([[bent[0], bent[2]], [bent[2], bent[1]]])
    B = ufl.as_matrix([[bent[3], bent[5]], [bent[5], bent[4]]])
    exact = laminate_moment_rate(ufl.as_vector(list(here)), ufl.as_vector(list(rate)), A, B)
    estimate = (moment(above, bent) - moment(here, bent)) / 1e-5
    np.testing.assert_allclose([[float(exact[i, j]) for j in range(2)] for i in range(2)],
                               estimate, rtol=1e-3, atol=1e-12)
