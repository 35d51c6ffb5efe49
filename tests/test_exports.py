"""Run outputs of the folded shape: the boundary surface exported as STL/PLY (closed, turned
outward, enclosing the deformed mesh's volume, on flat and bent plates, serially and on 2
ranks), the ``[output]`` keys that ask for it and for the folding animation, and a cheap run
that writes both (folding.gif frame by frame, shape_<load>.stl/.ply)."""

import numpy as np
import pytest

from hydrofold.config import ConfigError
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape
from hydrofold.scene import Output, scene_file
from tests.strips import run_strip

LAYERS = [Layer("gel", "gel", 0.1), Layer("film", "film", 0.1)]
THICKNESS = 0.2  # mm, the two layers


def strip() -> PlateGeometry:
    """A 6 × 2 mm strip on a 0.5 mm grid."""
    return PlateGeometry(name="strip", outline=Shape(kind="rectangle", width=6.0, height=2.0),
                         layers=LAYERS, mesh=MeshSize(size=0.5, structured=True))


def holed_plate() -> PlateGeometry:
    """A 6 × 4 mm plate with a circular hole of radius 0.8 mm off its centre."""
    return PlateGeometry(name="holed", outline=Shape(kind="rectangle", width=6.0, height=4.0),
                         layers=LAYERS, mesh=MeshSize(size=0.5),
                         holes=[Shape(kind="circle", name="h", center=(1.0, 0.5),
                                      radius=0.8)])


# -- surface checks (NumPy) ------------------------------------------------------------------
def undirected_edge_counts(triangles: np.ndarray) -> np.ndarray:
    """How many triangles share each edge."""
    edges = np.sort(triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    return np.unique(edges, axis=0, return_counts=True)[1]


def directed_edges_unique(triangles: np.ndarray) -> bool:
    """Whether no directed edge is traversed twice (neighbours agree on the orientation)."""
    edges = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return len(np.unique(edges, axis=0)) == len(edges)


def enclosed_volume(points: np.ndarray, triangles: np.ndarray) -> float:
    """Volume (mm³) enclosed by a closed triangle surface, by the divergence theorem:
    positive when its normals point outward."""
    p = points[triangles]
    return float(np.sum(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2]))) / 6.0)


def test_a_single_hexahedron_gives_twelve_outward_triangles():
    from hydrofold.io.shapes import boundary_triangles

    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
    x = corners * [2.0, 3.0, 0.5]
    triangles = boundary_triangles(np.arange(8)[None, :], x)
    assert triangles.shape == (12, 3)
    assert np.all(undirected_edge_counts(triangles) == 2) and directed_edges_unique(triangles)
    assert enclosed_volume(x, triangles) == pytest.approx(3.0, rel=1e-14)
    # a cell numbered the other way round (mirrored) still gives outward faces
    mirrored = np.array([[1, 0, 3, 2, 5, 4, 7, 6]])
    assert enclosed_volume(x, boundary_triangles(mirrored, x)) == pytest.approx(3.0, rel=1e-14)


def test_a_prism_of_three_tetrahedra_gives_its_eight_outward_triangles():
    """The plate model's thin solid (hydrofold.io.plate_view) is tetrahedra: the three of a
    prism share two faces inside, the eight outside (two ends, three sides split in two)
    are outward and closed, whichever way each tetrahedron is numbered."""
    from hydrofold.io.shapes import boundary_triangles

    x = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [0, 0, 0.5], [2, 0, 0.5], [0, 1, 0.5]],
                 float)
    prism = np.array([[0, 1, 2, 5], [0, 1, 4, 5], [0, 3, 4, 5]])
    for cells in (prism, prism[:, ::-1]):
        triangles = boundary_triangles(cells, x)
        assert triangles.shape == (8, 3)
        assert np.all(undirected_edge_counts(triangles) == 2)
        assert directed_edges_unique(triangles)
        assert enclosed_volume(x, triangles) == pytest.approx(0.5, rel=1e-14)


# -- on meshed plates ------------------------------------------------------------------------
def displacement(geometry: PlateGeometry, bend_radius: float | None):
    """u (Q2) on ``geometry``'s mesh: zero, or rolling the plate into a cylinder of
    ``bend_radius`` (mm, its bottom face) about the line x = 0, z = -bend_radius."""
    import dolfinx

    from hydrofold.mesh import mesh_plate

    plate = mesh_plate(geometry)
    V = dolfinx.fem.functionspace(plate.mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    if bend_radius is not None:
        R = bend_radius

        def rolled(x):
            angle, r = x[0] / R, R + x[2]
            return np.array([r * np.sin(angle) - x[0], 0.0 * x[1], r * np.cos(angle) - R - x[2]])

        u.interpolate(rolled)
    return u


def mesh_volume(u) -> float:
    """Volume (mm³) of the mesh deformed by u's vertex values: the sum of the trilinear
    cells' volumes, ∫ det(I + ∇u₁) dx (u₁ the Q1 interpolant), on every rank."""
    import dolfinx
    import ufl
    from mpi4py import MPI

    mesh = u.function_space.mesh
    u1 = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (3,))))
    u1.interpolate(u)
    F = ufl.Identity(3) + ufl.grad(u1)
    form = dolfinx.fem.form(ufl.det(F) * ufl.dx(metadata={"quadrature_degree": 6}))
    return mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("make, bend", [(strip, None), (strip, 2.0),
                                        (holed_plate, None), (holed_plate, 3.0)])
def test_the_surface_is_closed_turned_outward_and_holds_the_mesh_volume(make, bend):
    from mpi4py import MPI

    from hydrofold.io.shapes import gather_mesh, gather_surface, outward_faces, split_quads

    geometry = make()
    u = displacement(geometry, bend)
    volume = mesh_volume(u)
    surface = gather_surface(u)
    mesh = gather_mesh(u)
    if MPI.COMM_WORLD.rank != 0:
        assert surface is None and mesh is None
        return
    triangles = surface.triangles
    assert np.all(undirected_edge_counts(triangles) == 2), "not watertight"
    assert directed_edges_unique(triangles), "not consistently oriented"
    assert len(np.unique(triangles)) == len(surface.points)  # no stray points
    enclosed = enclosed_volume(surface.points, triangles)
    # the sum of the cells' volumes, each bounded by its own six faces split as on the surface
    cells = enclosed_volume(mesh.x + mesh.u, split_quads(outward_faces(mesh.cells, mesh.x)))
    assert enclosed == pytest.approx(cells, rel=1e-12)
    if make is strip or bend is None:  # plane faces: the triangles are the trilinear cells'
        assert enclosed == pytest.approx(volume, rel=1e-6)
    else:  # the unstructured quadrilaterals warp on the cylinder: two triangles cut a corner
        assert enclosed == pytest.approx(volume, rel=2e-3)


@pytest.mark.dolfinx
def test_the_mesh_volume_is_the_plates():
    """The reference volume itself: the flat strip's 6 × 2 × 0.2 mm; the flat holed plate's
    less the hole (a polygon in the mesh: a little smaller than the circle); the rolled strip
    of 12 cells a sum of 12 trapezoidal prisms (chords of the rolled faces)."""
    assert mesh_volume(displacement(strip(), None)) == pytest.approx(6 * 2 * THICKNESS,
                                                                      rel=1e-12)
    full, hole = 6 * 4 * THICKNESS, np.pi * 0.8**2 * THICKNESS
    volume = mesh_volume(displacement(holed_plate(), None))
    assert full - hole < volume < full - 0.97 * hole
    R, angle = 2.0, 0.5 / 2.0  # each 0.5 mm cell turns by 0.25 rad
    prisms = 12 * 2.0 * (2 * R + THICKNESS) * THICKNESS * np.sin(angle) / 2
    assert mesh_volume(displacement(strip(), R)) == pytest.approx(prisms, rel=1e-12)


# -- the [output] keys -----------------------------------------------------------------------
def output_of(**keys) -> Output:
    table = {"name": "s", "geometry": "g.toml", "loading": {"mu_start": -0.01, "mu_end": -0.02},
             "output": keys}
    return scene_file(table, "s.toml").output


def test_the_animation_is_on_and_shapes_go_to_both_formats_by_default():
    output = output_of()
    assert output.animation and output.animation_frames == 60
    assert output.export == [] and output.export_formats == ["stl", "ply"]
    assert output_of(export=[-0.015], export_formats=["ply"]).export_formats == ["ply"]


@pytest.mark.parametrize("keys, message", [
    (dict(export_formats=["stl", "obj"]), r"output.export_formats\[1\]: 'obj' is not one of "
                                          r"stl, ply"),
    (dict(export_formats="stl"), r"output.export_formats: expected a list"),
    (dict(export=[-0.015], export_formats=[]), r"export_formats: empty.*stl, ply"),
    (dict(export=["-0.015"]), r"output.export\[0\]: expected a number"),
    (dict(export=-0.015), r"output.export: expected a list"),
    (dict(animation="yes"), r"output.animation: expected bool"),
    (dict(animation_frames=0), r"output.animation_frames: must be > 0"),
    (dict(animation_frames=2.5), r"output.animation_frames: expected an integer"),
    (dict(magnify=0), r"output.magnify: must be > 0"),
    (dict(magnify="big"), r"output.magnify: expected a number"),
    (dict(animations=True), r"unknown key animations; allowed: .*animation, animation_frames, "
                            r"export, export_formats"),
])
def test_bad_animation_and_export_keys_are_refused_naming_the_key(keys, message):
    with pytest.raises(ConfigError, match=message):
        output_of(**keys)


# -- the animation's frames ------------------------------------------------------------------
def frames_of(loads, frames: int, kinds=None) -> list[float]:
    """The loads of the frames folding.gif would show of states at ``loads`` (a path from
    0 to 1), with ``frames`` at most."""
    from hydrofold.run import _AnimationFrames
    from hydrofold.solver.settings import StepRecord

    animation = _AnimationFrames(0.0, 1.0, frames)
    base = (np.zeros(9, dtype=np.int64), np.array([12]), np.zeros((8, 3)))
    for step, (load, kind) in enumerate(zip(loads, kinds or ["step"] * len(loads))):
        animation.offer(StepRecord(step, load, 0.0, 1, 0.0, 0, kind=kind),
                        (*base, np.full((8, 3), load)))
    chosen = animation.chosen()
    assert all(grid[0] is base[0] and np.all(grid[3] == load) for load, grid in chosen)
    return [load for load, _ in chosen]


@pytest.mark.dolfinx
def test_the_frames_are_spread_by_load_with_every_jump_and_the_last_state():
    steps = list(np.linspace(0.0, 1.0, 21))  # 0.05 apart: every other one 0.1 on
    assert frames_of(steps, 11) == pytest.approx(steps[::2])
    assert frames_of(steps[:-1], 11) == pytest.approx(steps[:-1:2] + [0.95])  # the last
    # the jump at 0.5 is kept, 0.52 as the last state: 4 spread over 3 (first, jump, last)
    assert frames_of([0.0, 0.02, 0.5, 0.5, 0.52], 4, ["step", "step", "step", "jump",
                                                      "step"]) == [0.0, 0.5, 0.5, 0.52]
    assert frames_of([0.0, 0.02, 0.5, 0.5, 0.52], 3, ["step", "step", "step", "jump",
                                                      "step"]) == [0.0, 0.5, 0.52]
    assert frames_of(steps, 1) == [1.0]
    kept = frames_of([0.0, 0.5, 0.5, 0.5, 0.5, 1.0], 3, ["step", "step", "jump", "jump",
                                                          "jump", "step"])
    assert kept == [0.0, 0.5, 1.0]  # 6 kept, spread over 3


# -- a run -----------------------------------------------------------------------------------
SCENE = """
name = "exported-strip"
geometry = "exported-strip.toml"
[loading]
mu_start = -0.01
mu_end = -0.0104
step = 1e-4
max_step = 1e-4
[support]
kind = "rigid"
[output]
fields = false
animation_frames = 3
export = [-0.0102, -0.0104]
"""

#: The strip's outer faces: top and bottom of 20 × 2 cells, the sides of 2 layers of cells.
STRIP_TRIANGLES = 2 * (2 * 20 * 2 + 2 * (20 + 2) * 2)


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_run_writes_the_folding_animation_and_the_exported_shapes(shared_tmp):
    """A rimless strip bending over 5 states (steps of 1e-4 in mu): folding.gif has 3 frames
    (the first state, the one 2e-4 on, the last), 8 per second, the last held 1.5 s;
    shape_<load>.stl/.ply at the two export loads read back as closed surfaces of the strip's
    triangles, the STL (a triangle soup of 32-bit floats) enclosing the PLY's volume."""
    import csv
    import json

    import meshio
    from PIL import Image

    status, out = run_strip(shared_tmp("exports"), "exported-strip", SCENE)
    assert status["state"] == "complete"
    with open(out / "path.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == 5
    with Image.open(out / "folding.gif") as gif:
        assert gif.n_frames == 3 and gif.size == (800, 600)
        assert gif.info["loop"] == 0
        durations = []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
    assert durations == [120, 120, 1500]  # GIF delays are whole centiseconds
    shapes = sorted(p.name for p in out.glob("shape_*"))
    assert shapes == ["shape_mu-0.01020.ply", "shape_mu-0.01020.stl",
                      "shape_mu-0.01040.ply", "shape_mu-0.01040.stl"]
    volumes = {}
    for name in shapes:
        mesh = meshio.read(out / name)
        triangles = mesh.cells_dict["triangle"]
        assert len(triangles) == STRIP_TRIANGLES
        volumes[name] = enclosed_volume(mesh.points.astype(float), triangles)
        if name.endswith(".ply"):
            assert np.all(undirected_edge_counts(triangles) == 2)
            assert directed_edges_unique(triangles)
    for load in ("0.01020", "0.01040"):
        stl, ply = volumes[f"shape_mu-{load}.stl"], volumes[f"shape_mu-{load}.ply"]
        assert stl == pytest.approx(ply, rel=1e-5)
        assert 0.9 * 10 * 1 * THICKNESS < ply < 1.1 * 10 * 1 * THICKNESS
    timings = json.loads((out / "run.json").read_text())["timings"]
    assert timings["export"]["calls"] == 2 and timings["animation"]["calls"] == 1  # rendering


@pytest.mark.dolfinx
def test_magnify_draws_a_small_deflection_larger():
    """``[output] magnify``: the pictures draw N times the displacement (a cap 0.1 mm deep on
    a 10 mm plate: flat to the eye drawn true, much taller in the picture drawn 20 times)."""
    from hydrofold.io.render import _deformed_points, render_frames

    n = 21
    x, y = np.meshgrid(np.linspace(-5, 5, n), np.linspace(-5, 5, n))
    points = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    u = np.zeros_like(points)
    u[:, 2] = -0.1 * (x.ravel() ** 2 + y.ravel() ** 2) / 50.0
    quads = [[j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i]
             for j in range(n - 1) for i in range(n - 1)]
    cells = np.hstack([[4, *q] for q in quads])
    grid = (cells, np.full(len(quads), 9, dtype=np.uint8), points, u)

    assert np.ptp(_deformed_points(grid, 20.0)[:, 2]) == pytest.approx(20 * np.ptp(u[:, 2]))

    def drawn(magnify: float) -> np.ndarray:
        return render_frames([grid], ["cap"], size=(400, 300), magnify=magnify)[0].astype(int)

    true, magnified = drawn(1.0), drawn(20.0)
    assert np.array_equal(true, drawn(1.0))
    # the magnified cap's silhouette (its lowered corners, its raised centre) moves
    # pixels all over the frame (8 % of them here; 0 if magnify were ignored)
    assert np.mean(np.any(np.abs(magnified - true) > 30, axis=2)) > 0.04
    assert output_of(magnify=20).magnify == 20.0
