"""The plate model's pieces: its settings, the stacks of a geometry's cells, the triangle
mesh of the mid-surface (with the plate's symmetry), and the stacks' laminates (their
natural states and moments), the band rims (their edges as mesh lines, their torsion),
the chain rule's variations against UFL's derivatives, the rimmed square's first buckling
against the 3D solid's and a free strip against its laminate."""

import dataclasses
import json

import numpy as np
import pytest

from hydrofold.geometry import REGION_TAG, RIM_TAG, load_geometry
from hydrofold.plate import PlateSettings, Slice, stacks

pytestmark = pytest.mark.dolfinx  # hydrofold.plate imports dolfinx

#: The 3D solid's corners at mid-thickness at μ = −0.0112, u_z (mm) of the corner that went
#: down and of the one that went up: square-ci's settings on its structured 0.25 mm grid
#: (benchmarks/plate_vs_solid.py, 2026-12-23, benchmarks/RESULTS.md).
CORNERS_UZ_3D = (-1.20680, 0.68315)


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
    z = airplane.interfaces()
    for r, region in enumerate(airplane.regions):
        expected = [region.materials.get(layer.name, layer.material)
                    for layer in airplane.layers]
        if expected == ["film", "film"]:  # a crease: one film slice through the thickness
            assert plane[REGION_TAG + 10 * r] == [Slice("film", z[0], z[-1])]
        else:
            assert [s.material for s in plane[REGION_TAG + 10 * r]] == expected
    # The leaf's steps: adjacent slices of one material are one.
    leaf = load_geometry("leaf")
    z = leaf.interfaces()
    assert stacks(leaf)[0] == [Slice("ppgdma", z[0], z[-1])]
    assert [s.material for s in stacks(leaf)[REGION_TAG + 10]] == ["ppgdma", "pegda"]
    assert stacks(leaf)[REGION_TAG + 10][1].z0 == pytest.approx(z[-3])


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
    plain, rim = solid.probe(0), solid.probe(RIM_TAG)
    reference = np.r_[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(plain.state[0, :6], reference, atol=1e-10)
    curvatures = []
    for mu in (-0.0102, -0.011, -0.02):
        solid.mu = mu
        A11, A22, A12, B11, B22, B12 = plain.state[0, :6]
        assert A11 == pytest.approx(A22, rel=1e-12) and A11 < 1.0 and abs(A12) < 1e-12
        assert B11 == pytest.approx(B22, rel=1e-10) and B11 < 0.0 and abs(B12) < 1e-12
        curvatures.append(B11)
        assert np.abs(plain._evaluate(plain.state, 1)).max() < 1e-12
        hessian = plain._evaluate(plain.state, 2).reshape(plain.size, plain.size)
        assert np.linalg.eigvalsh(hessian).min() > 0
        np.testing.assert_allclose(rim.state[0, :6], reference, atol=1e-10)
    assert curvatures[0] > curvatures[1] > curvatures[2]


def test_a_failed_natural_state_leaves_no_stale_laminate(plate_square, monkeypatch):
    """A stack whose natural state is not found (LoadFailure: a failed step, whose mu the
    continuation may set again) leaves mu where it was set and no laminate half-updated:
    setting that mu again gives the laminates of a fresh computation."""
    from hydrofold.solver.snes import LoadFailure

    solid = plate_square
    solid.mu = -0.012
    expected = solid.laminate.x.array.copy()
    solid.mu = -0.011
    probe = solid.probe(0)
    real, calls = probe.natural_state, []

    def fails_at_the_second_search(*args, **kwargs):  # the search at mu + LOAD_STEP
        calls.append(None)
        if len(calls) == 2:
            raise LoadFailure("made to fail")
        return real(*args, **kwargs)

    monkeypatch.setattr(probe, "natural_state", fails_at_the_second_search)
    with pytest.raises(LoadFailure, match="made to fail"):
        solid.mu = -0.012
    assert solid.mu == -0.012
    monkeypatch.undo()
    solid.mu = -0.012
    np.testing.assert_allclose(solid.laminate.x.array, expected, rtol=1e-8, atol=1e-14)


def test_the_laminate_moment_vanishes_at_the_natural_state_and_is_linear(plate_square):
    """M of laminate_moment: zero at the natural (A, B); a change of B11 alone gives the
    condensed Hessian's entries; its mu-rate matches a difference of two mus."""
    import ufl

    from hydrofold.plate import laminate_moment, laminate_moment_rate

    solid = plate_square
    solid.mu = -0.011
    here = solid.probe(0).laminate()[0]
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
    above = solid.probe(0).laminate()[0]
    solid.mu = -0.011
    rate = (above - here) / 1e-5
    A = ufl.as_matrix([[bent[0], bent[2]], [bent[2], bent[1]]])
    B = ufl.as_matrix([[bent[3], bent[5]], [bent[5], bent[4]]])
    exact = laminate_moment_rate(ufl.as_vector(list(here)), ufl.as_vector(list(rate)), A, B)
    estimate = (moment(above, bent) - moment(here, bent)) / 1e-5
    np.testing.assert_allclose([[float(exact[i, j]) for j in range(2)] for i in range(2)],
                               estimate, rtol=1e-3, atol=1e-12)


def test_band_edges_are_mesh_lines():
    """The band rims' inner edges are lines of the plate's mesh: the rimmed square's band
    cells cover exactly the 0.5 mm ring (19 mm²), with D4 symmetry kept, and the corner
    holes' rings follow the holes."""
    import dolfinx
    import ufl

    from hydrofold.plate import mesh_midsurface

    def mesh_of(name, **mesh):
        geometry = load_geometry(name)
        geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
            geometry.mesh, structured=False, **mesh))
        return mesh_midsurface(geometry), geometry

    surface, _ = mesh_of("square", size=1.0, rim_size=0.5, symmetry=["x=0", "y=x"])
    dx = ufl.Measure("dx", domain=surface.mesh, subdomain_data=surface.cell_tags)
    form = dolfinx.fem.form(1.0 * dx(RIM_TAG, domain=surface.mesh))
    area = surface.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form))
    assert area == pytest.approx(19.0, rel=1e-12)
    # Around the corner holes: no cell straddles a band's edge (its corners, on the mesh
    # lines, are exactly the band's width from the curves).
    surface, geometry = mesh_of("corner-holes-4", size=1.0, rim_size=0.5)
    x = surface.mesh.geometry.x
    corners = x[surface.mesh.geometry.dofmap]
    distance = geometry.rims[0].distance(geometry, corners.reshape(-1, 3)).reshape(-1, 3)
    width = geometry.rims[0].width
    in_band = np.isin(np.arange(len(corners)), surface.cell_tags.find(RIM_TAG))
    assert np.all(distance[in_band] <= width + 1e-9)
    assert np.all(distance[~in_band] >= width - 1e-9)
    assert np.count_nonzero(np.isclose(distance, width, atol=1e-9)) > 0
    # Around a band on a path (the propeller's beams, C3 mesh): the band's cells are the
    # polygon of the points within its width of the path, inside the outline's band.
    import shapely

    from hydrofold.geometry import offset_shape
    from hydrofold.mesh import path_band_shapes

    surface, geometry = mesh_of("propeller")
    dx = ufl.Measure("dx", domain=surface.mesh, subdomain_data=surface.cell_tags)
    band = shapely.Polygon(path_band_shapes(geometry)[0].points)
    outline_band = geometry.rims[-1]
    assert outline_band.curves == ["outline"]
    inside = shapely.Polygon(offset_shape(geometry.outline, -outline_band.width, 1.0).points)
    form = dolfinx.fem.form(1.0 * dx(RIM_TAG, domain=surface.mesh))
    area = surface.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form))
    assert area == pytest.approx(band.intersection(inside).area, rel=1e-9)


def test_a_path_bands_tangent_is_its_segments_direction_on_the_path_too():
    """The torsion frame of a band on a path: the nearest segment's direction, also at a
    midpoint on the path itself, where the distance's gradient vanishes."""
    from hydrofold.plate import _nearest_segment_directions

    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]])
    points = np.array([[1.0, 0.0], [1.0, 0.1], [2.0, 2.0], [2.1, 1.0], [-0.5, 0.2]])
    expected = [[1, 0], [1, 0], [0, 1], [0, 1], [1, 0]]
    np.testing.assert_allclose(_nearest_segment_directions(path, points), expected)


def test_band_rims_twist_with_their_section_torsion(plate_square):
    """The band's torsion correction: the rim frame's tangent runs along the square's sides
    and its stiffness lowers the Kirchhoff–Love strip's G b h³/3 to G J of the 0.5 × 0.2 mm
    rectangle (Roark), i.e. by a quarter."""
    import dolfinx

    from hydrofold.geometry import Section

    solid = plate_square
    frame = solid.rim_frame.x.array.reshape(-1, 3)
    cells = solid._cells_of[RIM_TAG]
    midpoints = dolfinx.mesh.compute_midpoints(solid.mesh, 2, cells)
    side = (np.abs(midpoints[:, 1]) > 4.5) & (np.abs(midpoints[:, 0]) < 4.0)
    assert np.count_nonzero(side) > 0
    np.testing.assert_allclose(np.abs(frame[cells[side], 0]), 1.0, atol=1e-9)
    np.testing.assert_allclose(frame[cells[side], 1], 0.0, atol=1e-9)
    G = 3.0 / (2 * 1.3)  # the rim: E = 3 MPa, nu = 0.3
    J = Section(kind="rectangle", width=0.5, height=0.2).torsion_constant
    strip = 0.5 * 0.2**3 / 3
    np.testing.assert_allclose(frame[cells, 2], G * (strip - J) / 0.5, rtol=1e-12)
    assert 0.2 < 1 - J / strip < 0.3


def test_chain_rule_variations_are_the_energys_derivatives(plate_square):
    """The residual and tangent the plate hands the minimiser (strain_energy's chain rule
    through the strain coordinates) are UFL's derivatives of its energy, cells and facets,
    band torsion included, at a curved, stretched state past mu0."""
    import dolfinx
    import ufl
    from dolfinx.fem.petsc import assemble_matrix, assemble_vector

    solid = plate_square
    saved = solid.u.x.array.copy()
    solid.mu = -0.011
    solid.u.sub(0).interpolate(lambda x: np.stack([
        0.01 * x[1], -0.002 * x[0] * x[1], 0.05 * x[0] * x[1] - 0.02 * x[0] ** 2]))
    solid.u.sub(1).interpolate(lambda x: 1.0 + 0.01 * np.arange(solid.points)[:, None]
                               * np.ones((1, x.shape[1])))
    solid.u.x.scatter_forward()
    fast = {"cffi_extra_compile_args": ["-O0"]}  # only compiled here: no need to optimise

    def assembled(form):
        compiled = dolfinx.fem.form(form, jit_options=fast)
        if len(form.arguments()) == 1:
            return assemble_vector(compiled)
        matrix = assemble_matrix(compiled)
        matrix.assemble()
        return matrix

    try:
        for part in solid.parts:  # each kind of stack's cells, then the facets
            residual = ufl.derivative(part.energy, solid.u)
            for chain, auto in ((part.residual, residual),
                                (part.tangent, ufl.derivative(residual, solid.u))):
                x, y = assembled(chain), assembled(auto)
                norm = y.norm()
                y.axpy(-1.0, x)
                assert norm > 1e-3 and y.norm() < 1e-11 * norm
        parts = sum(dolfinx.fem.assemble_scalar(dolfinx.fem.form(part.energy, jit_options=fast))
                    for part in solid.parts)
        total = dolfinx.fem.assemble_scalar(dolfinx.fem.form(solid.energy, jit_options=fast))
        assert parts == pytest.approx(total, rel=1e-13)
    finally:
        solid.u.x.array[:] = saved


@pytest.mark.mpi
def test_square_plate_scene_against_the_solid(scene_run):
    """`hydrofold run square-plate` (the rimmed square on the plate model, D4 triangles of
    1.0 mm, 0.5 mm at the rims) writes a solid's outputs from its thin-solid view, buckles
    within 2 % in μ_c − μ0 of the 3D solid's converged −3.828e-4 (a simple bifurcation,
    benchmarks/RESULTS.md) and, at μ = −0.0112, has the corners of its two diagonals (one
    down, one up: which one is the branch's choice) within 2 % of the plate's size of the
    3D solid's there (CORNERS_UZ_3D). On one rank or several."""
    out = scene_run("square-plate")
    assert json.loads((out / "status.json").read_text())["state"] == "complete"
    run = json.loads((out / "run.json").read_text())
    assert run["size"]["model"]["kind"] == "plate"
    first = json.loads((out / "critical.json").read_text())[0]
    assert first["kind"] == "bifurcation" and first["multiplicity"] == 1
    assert (first["mu_c"] + 0.01) / -3.828e-4 == pytest.approx(1.0, abs=0.02)
    rows = np.genfromtxt(out / "path.csv", delimiter=",", names=True, dtype=None,
                         encoding="utf-8")
    assert rows["mu"][-1] == pytest.approx(-0.0112, abs=1e-12)
    corners = sorted(rows[f"{name}_uz_mm"][-1] for name in ("corner", "corner2"))
    np.testing.assert_allclose(corners, CORNERS_UZ_3D, atol=0.02 * 10.0)
    for name in ("snapshot_mu-0.01120.png", "folding.gif", "tracked.png", "mode_1_0.bp"):
        assert (out / name).exists(), name


@pytest.mark.slow
def test_the_square_plates_two_branches_are_images_with_equal_energy(shared_tmp):
    """Perfect symmetry, no imperfection: the holeless square's first pitchfork followed to
    either side (--branch + and -) gives images of one state under the square's symmetry,
    the corner that went up on one side going down on the other, with equal energies."""
    from hydrofold.cli import main

    finals = {}
    for sign in "+-":
        out = shared_tmp(f"square-plate{sign}") / "out"
        assert main(["run", "square-plate", "--branch", sign, "--out", str(out),
                     "--quiet"]) == 0
        rows = np.genfromtxt(out / "path.csv", delimiter=",", names=True, dtype=None,
                             encoding="utf-8")
        assert all(rows["negative_eigenvalues"] == 0)
        finals[sign] = rows[-1]
    plus, minus = finals["+"], finals["-"]
    assert plus["energy_mJ"] == pytest.approx(minus["energy_mJ"], rel=1e-9)
    assert plus["corner_uz_mm"] > 0 > minus["corner_uz_mm"]
    assert plus["corner2_uz_mm"] < 0 < minus["corner2_uz_mm"]


def test_narrow_free_strip_takes_its_laminates_natural_curvature():
    """A free 10 × 1 mm gel/film strip (no rims) at μ = −0.0102 on the plate model takes the
    stack's natural state by itself: the centreline's curvature and stretch are the
    laminate's (the stack's energy per area least over uniform stretch and curvature, the
    nonlinear laminate theory of the same energies: StackProbe) within 1 % and 1e-4."""
    from hydrofold.plate import mesh_midsurface
    from hydrofold.problem import build_plate_problem
    from hydrofold.scene import Support, load_scene

    scene = load_scene("square-ci")
    geometry = load_geometry("strip")
    geometry = dataclasses.replace(geometry, mesh=dataclasses.replace(
        geometry.mesh, structured=False, size=0.5, symmetry=["x=0", "y=0"]))
    problem = build_plate_problem(mesh_midsurface(geometry), scene.materials,
                                  Support(kind="rigid", arm=0.5), prefix="test_plate_strip_")
    solid = problem.solid
    for mu in (-0.0101, -0.0102):
        solid.mu = mu
        assert problem.minimiser.solve().converged
    natural = solid.probe(0).state[0]
    curvature, stretch = abs(natural[3]) / natural[0], np.sqrt(natural[0])
    u = solid.displacement()
    x = u.function_space.tabulate_dof_coordinates()
    values = u.x.array.reshape(-1, 3)
    line = np.abs(x[:, 1]) < 1e-9
    X, deformed = x[line, 0], x[line] + values[line]
    order = np.argsort(X)
    X, deformed = X[order], deformed[order]
    # The circle through the deformed centreline (x, z) by least squares.
    px, pz = deformed[:, 0], deformed[:, 2]
    M = np.column_stack([px, pz, np.ones_like(px)])
    a, b, c = np.linalg.lstsq(M, px**2 + pz**2, rcond=None)[0]
    radius = np.sqrt(c + (a / 2) ** 2 + (b / 2) ** 2)
    assert 1 / radius == pytest.approx(curvature, rel=0.01)
    arc = np.sum(np.linalg.norm(np.diff(deformed, axis=0), axis=1))
    assert arc / (X[-1] - X[0]) == pytest.approx(stretch, rel=1e-4)
    problem.destroy()

