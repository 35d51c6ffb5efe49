"""Scene and geometry files: every bad input gives one clear message and writes nothing."""

import json
import textwrap

import pytest

from hydrofold.cli import main
from hydrofold.config import ConfigError
from hydrofold.scene import load_scene

GEOMETRY = """
name = "plate"
outline = { kind = "rectangle", width = 10.0, height = 10.0 }
points = { corner = [5.0, 5.0] }
[mesh]
size = 2.5
structured = true
[[layers]]
name = "gel"
material = "gel"
thickness = 0.1
[[layers]]
name = "film"
material = "film"
thickness = 0.1
[[rims]]
curves = ["outline"]
width = 0.5
"""

SCENE = """
name = "plate"
geometry = "plate.toml"
[loading]
mu_start = -0.01
mu_end = -0.011
[output]
track = ["corner"]
"""


#: A lenticular disc heated through its thickness (geometries/mansfield-disc.toml's kind).
LENS = """
name = "plate"
outline = { kind = "circle", radius = 5.0 }
thickness_profile = { kind = 'lenticular', radius = 5.0 }
[mesh]
size = 1.0
[[layers]]
name = "plate"
material = "heated"
thickness = 0.05
"""

LENS_SCENE = """
name = "plate"
geometry = "plate.toml"
[model]
kind = 'plate'
[materials.heated]
kind = "eigenstrain"
E = 1000.0
nu = 0.3
through_thickness = 'linear'
[loading]
kind = "eigenstretch"
stretch_end = 1.001
[support]
kind = "mirror"
"""


def write(tmp_path, scene=SCENE, geometry=GEOMETRY):
    (tmp_path / "plate.toml").write_text(textwrap.dedent(geometry))
    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent(scene))
    return path


def test_good_scene_loads_with_defaults(tmp_path):
    scene = load_scene(str(write(tmp_path)))
    assert scene.materials["gel"].Nv == 0.001 and scene.materials["film"].E == 0.03
    assert scene.materials["rim"].E == 3.0
    assert scene.geometry.thickness == pytest.approx(0.2)


@pytest.mark.parametrize(
    "scene, geometry, message",
    [
        (SCENE.replace("mu_end", "mu_edn"), GEOMETRY,
         "unknown key mu_edn; allowed: mu_start, mu_end"),
        (SCENE + "[suport]\nkind = 'rigid'\n", GEOMETRY, "unknown key suport"),
        (SCENE, GEOMETRY.replace("thickness = 0.1\n[[layers]]", "thickness = -0.1\n[[layers]]"),
         "thickness: must be > 0"),
        (SCENE, GEOMETRY.replace("size = 2.5", "size = 0"), "size: must be > 0"),
        (SCENE, GEOMETRY.replace("width = 10.0", "width = 0.0"), "width and height must be > 0"),
        (SCENE, GEOMETRY.replace('curves = ["outline"]', 'curves = ["outlne"]'),
         "no curve named ['outlne']"),
        (SCENE, GEOMETRY.replace("structured = true", "structured = false") +
         '[[holes]]\nkind = "circle"\nname = "h"\ncenter = [4.8, 0.0]\nradius = 0.5\n',
         "hole 'h' is not inside the outline"),
        (SCENE, GEOMETRY.replace("structured = true", "structured = false") +
         '[[holes]]\nkind = "circle"\nname = "a"\ncenter = [0.0, 0.0]\nradius = 1.0\n'
         '[[holes]]\nkind = "circle"\nname = "b"\ncenter = [1.5, 0.0]\nradius = 1.0\n',
         "holes 'a' and 'b' overlap"),
        (SCENE, GEOMETRY.replace("structured = true", "structured = false") +
         '[[hole_rows]]\nname = "row"\nstart = [0.0, -2.0]\nend = [0.0, 2.0]\ncount = 6\n'
         'radius = 0.4\n', "hole row 'row' leaves no material between its holes: centres "
         "0.8 mm apart, diameter 0.8 mm"),
        (SCENE, GEOMETRY.replace("structured = true", "structured = false") +
         '[[rims]]\npath = [[-2.0, 0.0], [2.0, 0.0]]\nwidth = 0.25\n'
         '[[rims]]\npath = [[-2.0, 0.6], [2.0, 0.6]]\nwidth = 0.25\n',
         "rims[1].path and rims[2].path leave a gap of 0.1 mm of plate between them, "
         "narrower than the mesh there (mesh.rim_size = 1.25 mm)"),
        (SCENE.replace("mu_end = -0.011", "mu_end = -0.01"), GEOMETRY, "does not move"),
        (SCENE.replace('track = ["corner"]', 'track = ["tip"]'), GEOMETRY,
         "no point named ['tip']"),
        (SCENE + "[materials.film]\nE = -1.0\n", GEOMETRY, "E must be > 0"),
        (SCENE + "[materials.film]\nkind = 'rubber'\n", GEOMETRY,
         "'rubber' is not one of gel, elastic"),
        (SCENE + "[support]\nkind = 'clamp'\nfaces = ['left']\n", GEOMETRY,
         "no face named ['left']"),
        (SCENE + "[support]\nkind = 'pinned'\n", GEOMETRY,
         "'pinned' is not one of rigid, mirror, midplanes, symmetry, clamp"),
        (SCENE.replace('geometry = "plate.toml"', 'geometry = "nowhere.toml"'), GEOMETRY,
         "no such file"),
        (SCENE.replace("mu_end = -0.011", "mu_end = -0.011\nbranch = 'up'"), GEOMETRY,
         "'up' is not one of either, +, -"),
        (SCENE.replace("mu_end = -0.011", "mu_end = -0.011\nbranch = '+'").replace(
            'track = ["corner"]', "track = []"), GEOMETRY, "branch_point: not set"),
        (SCENE.replace("mu_end = -0.011", "mu_end = -0.011\nbranch = '-'\n"
                       "branch_point = 'tip'"), GEOMETRY, "branch_point: no point named 'tip'"),
        (SCENE + "stop_at_self_contact = 'yes'\n", GEOMETRY,
         "output.stop_at_self_contact: expected bool, got 'yes'"),
        # Above the gel's last free-swelling state (mu = 1.66e-4 for Nv = 0.001, chi = 0.1)
        # there is no equilibrium: refused before the run, not run until killed.
        (SCENE.replace("mu_end = -0.011", "mu_end = 1e300"), GEOMETRY,
         "[loading].mu_end: the gel 'gel' has no equilibrium there (free swelling: no "
         "stable equilibrium for mu = [1e+300]"),
        (SCENE.replace("mu_start = -0.01", "mu_start = 0.001"), GEOMETRY,
         "[loading].mu_start: the gel 'gel' has no equilibrium there"),
        (SCENE.replace("mu_end = -0.011", "mu_end = nan"), GEOMETRY,
         "loading.mu_end: expected a finite number, got nan"),
        # An optional number (float | None) is checked as a number is (inf got through).
        (SCENE + "[support]\nz = inf\n", GEOMETRY, "support.z: expected a finite number, got inf"),
        # The plate model: what it cannot express.
        (SCENE + "[model]\nkind = 'shell'\n", GEOMETRY,
         "'shell' is not one of solid, plate, auto"),
        (SCENE + "[model]\nkind = 'plate'\n", GEOMETRY,
         "the plate meshes triangles; set [mesh] structured = false"),
        (SCENE + "[model]\nkind = 'plate'\n[mesh]\nstructured = false\n"
         "[support]\nkind = 'clamp'\nfaces = ['outline']\n", GEOMETRY,
         "[support] kind = 'clamp': the plate takes kind = rigid | mirror | midplanes"),
        (SCENE + "[model]\nkind = 'plate'\n[mesh]\nstructured = false\n",
         GEOMETRY.replace("width = 0.5", "section = { kind = 'circle', radius = 0.1 }"),
         "rims [0] are beams (a section); the plate has band rims (width) only"),
        (SCENE + "[model]\nkind = 'plate'\n[mesh]\nstructured = false\n",
         GEOMETRY.replace("thickness = 0.1", "thickness = 0.6"),
         "the geometry is 1.2 mm thick on 10 mm, more than 0.1 of its length: a block, not "
         "a plate; use kind = \"solid\" or \"auto\""),
        (SCENE + "[model]\nkind = 'plate'\n[model.plate]\nz_points = 0\n[mesh]\n"
         "structured = false\n", GEOMETRY, "z_points must be >= 1"),
        (SCENE + "[mesh]\nsymmetry = ['x=0']\n", GEOMETRY,
         "mesh.symmetry is for unstructured meshes"),
        # A thickness varying over the plate, an eigenstrain linear through it: plate only.
        (LENS_SCENE, LENS.replace("radius = 5.0 }\n[mesh]", "radius = 4.0 }\n[mesh]"),
         "thickness_profile: the outline reaches beyond the radius 4.0 mm of the lenticular "
         "profile about [0.0, 0.0], where its thickness is negative"),
        (LENS_SCENE, LENS + "[[rims]]\ncurves = ['outline']\nwidth = 0.5\n",
         "thickness_profile: rims on a plate of varying thickness are not supported"),
        (LENS_SCENE.replace("kind = 'plate'", "kind = 'solid'"), LENS,
         "[model]: the solid ([model] kind = \"solid\") cannot express the geometry's "
         "thickness_profile and materials ['heated']"),
        (LENS_SCENE.replace("kind = 'plate'", "kind = 'solid'"),
         LENS.replace("thickness_profile = { kind = 'lenticular', radius = 5.0 }\n", ""),
         "cannot express materials ['heated'] with through_thickness = \"linear\""),
        (LENS_SCENE.replace("'linear'", "'quadratic'"), LENS,
         "through_thickness must be one of uniform, linear, got 'quadratic'"),
    ],
)
def test_bad_input_is_one_clear_error(tmp_path, capsys, scene, geometry, message):
    path = write(tmp_path, scene, geometry)
    with pytest.raises(ConfigError, match=None) as err:
        load_scene(str(path))
    assert message in str(err.value)
    out = tmp_path / "results"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    stderr = capsys.readouterr().err
    assert stderr.startswith("hydrofold run: error:") and message in stderr
    assert stderr.count("\n") == 1  # one line, no traceback
    assert not out.exists() and not (tmp_path / "results.partial").exists()


def test_a_file_that_is_not_utf8_is_named(tmp_path, capsys):
    path = write(tmp_path)
    path.write_bytes(path.read_bytes().replace(b'name = "plate"', b'name = "pl\xe4te"'))
    with pytest.raises(ConfigError, match=rf"{path}: not UTF-8 text \(byte 11: b'\\xe4'\)"):
        load_scene(str(path))
    assert main(["run", str(path), "--out", str(tmp_path / "results"), "--quiet"]) == 2
    stderr = capsys.readouterr().err
    assert str(path) in stderr and stderr.count("\n") == 1


def test_unknown_scene_name_lists_the_available_ones(capsys):
    assert main(["run", "sqaure", "--quiet"]) == 2
    assert "no scene named 'sqaure'; available:" in capsys.readouterr().err


@pytest.mark.dolfinx
def test_first_step_that_cannot_converge_leaves_a_status(tmp_path, capsys):
    """Start far from the reference state with two Newton iterations allowed."""
    scene = SCENE.replace("mu_start = -0.01", "mu_start = -0.3").replace(
        "mu_end = -0.011", "mu_end = -0.31") + "[solver]\npetsc = { snes_max_it = 2 }\n"
    # A rim wide enough to get cells of the coarse grid (a rim without cells is refused).
    path = write(tmp_path, scene, GEOMETRY.replace("width = 0.5", "width = 2.0"))
    out = tmp_path / "results"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 1
    assert "step 0: no equilibrium at mu = -0.3" in capsys.readouterr().err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "failed" and "step 0" in status["reason"]
    assert (out / "path.csv").read_text().count("\n") == 1  # header only: nothing converged
    assert not (tmp_path / "results.partial").exists()


@pytest.mark.dolfinx
@pytest.mark.parametrize("loading, petsc, message, states", [
    # one Newton iteration allowed (and no chord corrector): every step past the exact,
    # zero-iteration start state fails
    ("jump = false\nstep = 2e-4\nmin_step = 2e-4\ncorrector = \"newton\"\n",
     "snes_max_it = 1", "failed: step 1: Newton failed at mu = -0.0102", 1),
    # a tolerance no state meets, not even the start (its |R| is 6e-13): PETSc's line search
    # declares convergence there all the same (F·Y below its own atol), hydrofold does not
    ("jump = false\nstep = 2e-4\nmin_step = 2e-4\nload_tolerance = 1e-300\n",
     "snes_rtol = 1e-300", "failed: step 0: no equilibrium at mu = -0.01", 0),
])
def test_a_path_that_cannot_go_on_is_never_reported_as_converged(tmp_path, capsys, loading,
                                                                 petsc, message, states):
    """Forced non-convergence: the run says failed (exit status 1, status.json, the
    reason), path.csv holds only the states that met the tolerance, and status.json names
    the last of them."""
    scene = SCENE.replace("mu_end = -0.011\n", "mu_end = -0.011\n" + loading) + (
        f"[solver]\npetsc = {{ {petsc} }}\n")
    path = write(tmp_path, scene, GEOMETRY.replace("width = 0.5", "width = 2.0"))
    out = tmp_path / "results"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 1
    assert message in capsys.readouterr().err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "failed"
    rows = (out / "path.csv").read_text().splitlines()[1:]
    assert len(rows) == states
    assert status["last_converged_mu"] == (-0.01 if states else None)
    if states:
        assert rows[0].split(",")[2] == "-0.01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plate.toml", "results", "scene.toml"]
    assert not (out / "checkpoint").exists()


@pytest.mark.dolfinx
def test_a_rim_without_cells_is_refused(tmp_path):
    """The 2.5 mm grid has no cell midpoint within 0.5 mm of the outline."""
    from mpi4py import MPI

    from hydrofold.mesh import mesh_plate

    scene = load_scene(str(write(tmp_path)))
    with pytest.raises(ValueError, match=r"rims\[0\] \(on outline, 0.5 mm wide\) gets no cell"):
        mesh_plate(scene.geometry, MPI.COMM_WORLD)


def test_run_branch_option_needs_a_point_to_decide_the_side(tmp_path, capsys):
    """`hydrofold run --branch +` sets [loading] branch; a scene that tracks no point and
    names no branch_point is refused before anything runs."""
    path = write(tmp_path, SCENE.replace('track = ["corner"]', "track = []"))
    out = tmp_path / "results"
    assert main(["run", str(path), "--branch", "+", "--out", str(out), "--quiet"]) == 2
    assert "branch_point: not set (branch = '+' needs one" in capsys.readouterr().err
    assert not out.exists()
    scene = load_scene(str(write(tmp_path)), [("loading.branch", "-")])
    assert scene.settings.loading.branch == "-"


@pytest.mark.parametrize(("name", "overrides", "message"), [
    ("s-strip", [("loading.wet_faces", ["top"])],
     "region 'thin': the pegda layer at z = 0-0.051 mm touches no wet face (top)"),
    ("s-strip", [("loading.wet_faces", ["top", "bottom", "x_min"])],
     "[loading].wet_faces ['x_min']: on the plate water enters through 'top' and "
     "'bottom' only"),
    ("s-strip", [("model.plate.metric_order", 3)], "metric_order must be 1 or 2, got 3"),
    ("plate-pentagon", [("support.kind", "clamp"), ("support.faces", ["edge0"])],
     "[support] kind = 'clamp': the plate "
     "takes kind = rigid | mirror | midplanes"),
])
def test_what_the_plate_cannot_express_is_refused(name, overrides, message):
    """A water scene on the plate needs each PEGDA layer wet at the bottom or top face; a
    plate is held by a reaction-free support (one message each, before anything runs)."""
    plate = [("model.kind", "plate"), ("mesh.structured", False)]
    with pytest.raises(ConfigError) as err:
        load_scene(name, plate + overrides)
    assert message in str(err.value)


def test_auto_model_picks_the_plate_only_where_it_is_validated():
    """[model] kind = "auto": the plate for the thin rimmed square on triangles (thickness /
    size 0.02, where the plate is validated), the solid on a structured mesh or for a
    thicker plate, each with the reason run.json and the screen give."""
    kind, why = load_scene("square-plate", [("model.kind", "auto")]).model
    assert kind == "plate" and "thickness / size 0.02 <= 0.02" in why
    kind, why = load_scene("square-ci", [("model.kind", "auto")]).model
    assert kind == "solid" and "structured mesh" in why
    kind, why = load_scene("square-plate", [("model.kind", "auto"),
                                            ("geometry.layers.film.thickness", 0.3)]).model
    assert kind == "solid" and "thickness / size 0.04 > 0.02" in why
    assert load_scene("square-plate").model == ("plate", '[model] kind = "plate"')
    # The default is auto: the square's structured grid keeps the solid.
    assert load_scene("square-ci").model == ("solid", "auto: a structured mesh (the plate "
                                                      "meshes triangles)")
