"""The hydrofold command line (in-process)."""

import csv
import dataclasses
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import hydrofold
from hydrofold.cli import main
from hydrofold.swelling import free_swelling_stretch

REPOSITORY = Path(__file__).resolve().parent.parent


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert hydrofold.__version__ in capsys.readouterr().out


def test_swell_writes_table_csv_and_plot(tmp_path, capsys):
    plot = tmp_path / "curve.png"
    assert main(["swell", "--Nv", "0.001", "--chi", "0.1", "--mu", "-0.03:0:7",
                 "--out", str(tmp_path), "--plot", str(plot)]) == 0
    table = capsys.readouterr().out
    assert "-0.01" in table and "1.878879" in table  # mu = -0.01 row, the paper's 1.87888
    with open(tmp_path / "swelling.csv") as f:
        rows = list(csv.DictReader(f))
    mu = np.array([float(r["mu"]) for r in rows])
    lam = np.array([float(r["free_stretch"]) for r in rows])
    np.testing.assert_allclose(mu, np.linspace(-0.03, 0.0, 7))
    np.testing.assert_allclose(lam, free_swelling_stretch(mu, 0.001, 0.1), rtol=1e-11)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curve.png", "swelling.csv"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--mu", "0:0"], "does not move"),
        (["--mu", "-0.03"], "START:STOP"),
        (["--mu", "-0.03:zero"], "could not convert"),
        (["--Nv", "-1"], "Nv must be"),
        # Beyond the model's range the scan overflowed (NumPy warnings, then a stretch of 1
        # or "mu must not exceed -inf"): found by tests/test_fuzz_cli.py.
        (["--Nv", "1e308"], "Nv must be a number in (0, 1]"),
        (["--chi", "1e308"], "chi must be a number in [-10, 10]"),
        (["--mu", "0.5:1"], "mu must not exceed"),
        # The plot's name too long for the system: found by tests/test_fuzz_cli.py; the
        # table was written first and stayed (now both or neither).
        (["--plot", "9" * 400], "File name too long"),
    ],
)
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_swell_bad_input_fails_cleanly(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    assert main(["swell", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hydrofold swell: error:") and message in err
    assert not out.exists()


def _help(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--help"])
    assert exit_info.value.code == 0
    return capsys.readouterr().out


def test_help_is_plain_text_with_commands_and_examples(capsys):
    text = _help(capsys, [])
    assert "``" not in text and ":mod:" not in text
    assert text.splitlines()[2] == "Design and simulate self-folding soft bilayers with FEniCSx."
    for command in ("swell", "run", "list", "check", "bilayer"):
        assert f"\n    {command} " in text
    assert "examples:" in text and "hydrofold run square" in text and "Exit status" in text


@pytest.mark.parametrize("argv, written", [
    (["swell"], ["OUT/swelling.csv", "OUT/swelling.png", "results/swell"]),
    (["run"], ["results/<scene name>/", "path.csv", "critical.json", "displacement.bp",
               "snapshot_mu*.png", "tracked.png", "folding.gif", "shape_mu*.stl",
               "run.json", "status.json", "OUT.partial/"]),
    (["list"], ["Writes nothing"]),
    (["check"], ["Writes nothing"]),
    (["bilayer"], ["print only", "results/bilayer/"]),
    (["bilayer", "curvature"], ["Writes nothing"]),
    (["bilayer", "figure"], ["OUT/fig<NAME>.png", "OUT/fig<NAME>.csv", "results/bilayer"]),
    (["bilayer", "design"], ["Writes nothing"]),
])
def test_every_command_help_says_what_it_writes(capsys, argv, written):
    text = _help(capsys, argv)
    assert "``" not in text
    for item in written:
        assert item in text


def _entries(out: str) -> dict[str, list[tuple[str, str, str]]]:
    """``hydrofold list`` output → {"scenes"|"geometries": [(name, description, details)]}."""
    sections: dict[str, list] = {}
    lines = out.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("Scenes") or line.startswith("Geometries"):
            current = sections.setdefault(line.split()[0].lower(), [])
        elif line.startswith("    ") and not line.startswith("     "):
            name, _, description = line.strip().partition(" ")
            current.append((name, description.strip(), lines[i + 1].strip()))
    return sections


def _description(path: Path) -> str:
    return tomllib.loads(path.read_text())["description"]


def test_list_shows_scenes_and_geometries_with_what_they_use(capsys, monkeypatch):
    monkeypatch.chdir(REPOSITORY / "docs")  # no scenes/ here: the source tree's are listed
    monkeypatch.delenv("HYDROFOLD_SCENES", raising=False)
    assert main(["list"]) == 0
    sections = _entries(capsys.readouterr().out)
    scenes = {name: (d, details) for name, d, details in sections["scenes"]}
    geometries = {name: (d, details) for name, d, details in sections["geometries"]}
    assert sorted(scenes) == sorted(p.stem for p in (REPOSITORY / "scenes").glob("*.toml"))
    assert sorted(geometries) == sorted(
        p.stem for p in (REPOSITORY / "geometries").glob("*.toml"))
    assert scenes["square"] == (_description(REPOSITORY / "scenes/square.toml"),
                                "loading mu; geometry square; materials gel, film, rim")
    assert geometries["square"][0] == _description(REPOSITORY / "geometries/square.toml")
    assert geometries["square"][1] == ("layers gel/film (bottom first), rims rim; 0 holes, "
                                       "1 rim, 0 regions")
    assert geometries["s-strip"][1] == ("layers ppgdma/ppgdma/ppgdma (bottom first), regions "
                                        "pegda; 0 holes, 0 rims, 2 regions")


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_list_searches_like_run_first_folder_wins(tmp_path, capsys, monkeypatch):
    """./scenes, then $HYDROFOLD_SCENES, then the source tree; geometries beside each; a name
    in an earlier folder hides the later ones; a broken file is reported, not fatal."""
    work, extra = tmp_path / "work", tmp_path / "opt"
    _write(work / "scenes/square.toml", 'name = "square"\ndescription = "my square"\n'
           f'geometry = "{REPOSITORY / "geometries/square.toml"}"\n'
           "[loading]\nmu_start = -0.01\nmu_end = -0.011\n")
    _write(work / "scenes/broken.toml", "name = \n")
    _write(extra / "scenes/plate.toml", 'name = "plate"\ndescription = "a plate"\n'
           'geometry = "../geometries/disc.toml"\n[loading]\nkind = "eigenstretch"\n'
           '[materials.pegda]\nkind = "elastic"\nE = 27.0\nnu = 0.49\n')
    _write(extra / "geometries/disc.toml",
           'name = "disc"\ndescription = "a disc with two holes"\n'
           '[[layers]]\nname = "a"\nmaterial = "ppgdma"\nthickness = 0.1\n'
           '[[layers]]\nname = "b"\nmaterial = "pegda"\nthickness = 0.1\n'
           '[[holes]]\nkind = "circle"\nname = "h"\nradius = 1.0\n'
           '[[hole_rows]]\nname = "r"\nstart = [0, 0]\nend = [1, 0]\ncount = 1\n'
           'radius = 0.1\n')
    monkeypatch.chdir(work)
    monkeypatch.setenv("HYDROFOLD_SCENES", str(extra / "scenes"))
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    folders = [line.strip() for line in out.splitlines() if line.startswith("  /")]
    assert folders == [f"{work / 'scenes'}{os.sep}", f"{extra / 'scenes'}{os.sep}",
                       f"{REPOSITORY / 'scenes'}{os.sep}", f"{extra / 'geometries'}{os.sep}",
                       f"{REPOSITORY / 'geometries'}{os.sep}"]
    scenes = _entries(out)["scenes"]
    squares = [(d, details) for name, d, details in scenes if name == "square"]
    assert squares[0] == ("my square", "loading mu; geometry square; materials gel, film, rim")
    assert squares[1][0].endswith("(hidden: a folder above has this name)")
    assert ("plate", "a plate", "loading eigenstretch; geometry disc; materials ppgdma, pegda"
            ) in scenes
    broken = [(d, details) for name, d, details in scenes if name == "broken"]
    assert broken[0][0] == "(cannot be read)" and "not valid TOML" in broken[0][1]
    disc = [e for e in _entries(out)["geometries"] if e[0] == "disc"]
    assert disc == [("disc", "a disc with two holes",
                     "layers ppgdma/pegda (bottom first); 2 holes, 0 rims, 0 regions")]


def test_list_names_resolve_as_find_scene_does(tmp_path, capsys, monkeypatch):
    from hydrofold.scene import find_scene

    _write(tmp_path / "scenes/strip.toml", "")
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("HYDROFOLD_SCENES", raising=False)
    assert main(["list"]) == 0
    out = capsys.readouterr().out.split("\nGeometries")[0]
    folder = None
    first: dict[str, Path] = {}
    for line in out.splitlines()[1:]:
        if line.startswith("  ") and not line.startswith("   "):
            folder = Path(line.strip())
        elif line.startswith("    ") and not line.startswith("     "):
            first.setdefault(line.split()[0], folder / f"{line.split()[0]}.toml")
    assert first["strip"] == tmp_path / "scenes/strip.toml"
    for name, path in first.items():
        assert find_scene(name) == path


def test_list_reads_toml_only():
    code = ("import sys; from hydrofold.cli import main; main(['list']); "
            "assert 'dolfinx' not in sys.modules and 'ufl' not in sys.modules, 'imported'")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(REPOSITORY), *filter(None, [os.environ.get("PYTHONPATH")])])}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env=env, cwd=REPOSITORY, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "square" in result.stdout


def test_check_prints_the_scene_with_every_default(capsys, monkeypatch, tmp_path):
    from hydrofold.scene import load_scene, scene_file

    monkeypatch.chdir(tmp_path)  # the source tree's scenes/
    assert main(["check", "square"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"# hydrofold check: {REPOSITORY / 'scenes/square.toml'} is a valid")
    assert f"# geometry square: {REPOSITORY / 'geometries/square.toml'}" in out
    assert "#   rims     outline: rim band 0.5 mm wide" in out
    assert "#   faces    bottom, top, y_min, x_max, y_max, x_min, outline, holes" in out
    parsed = tomllib.loads(out)  # the report is TOML: comments, then the scene
    assert parsed["loading"]["step"] == 2e-4 and parsed["loading"]["grow"] == 1.5
    assert parsed["solver"]["quadrature_degree"] == 4
    assert parsed["materials"]["gel"] == {"kind": "gel", "Nv": 0.001, "chi": 0.1,
                                          "mu0": -0.01, "kT": 4e-21, "v": 1e-28}
    scene = load_scene("square")
    settings = scene_file({**parsed, "materials": {}}, "check output")
    assert settings == dataclasses.replace(scene.settings, materials={})
    assert sorted(parsed["materials"]) == sorted(scene.materials)


def test_check_shows_mesh_overrides_and_json(tmp_path, capsys):
    scene = _write(tmp_path / "coarse.toml", 'name = "coarse"\n'
                   f'geometry = "{REPOSITORY / "geometries/strip.toml"}"\n'
                   "[loading]\nmu_start = -0.01\nmu_end = -0.011\n[mesh]\nsize = 1.0\n")
    assert main(["check", str(scene)]) == 0
    assert "#   mesh     size 1, " in capsys.readouterr().out
    assert main(["check", str(scene), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["scene"]["path"] == str(scene) and len(report["scene"]["sha256"]) == 64
    assert report["settings"]["mesh"]["size"] == 1.0
    assert report["geometry"]["mesh"]["size"] == 1.0 and report["geometry"]["name"] == "strip"
    assert report["settings"]["materials"]["film"] == {"kind": "elastic", "E": 0.03, "nu": 0.3}


def _one_line_error(capsys, argv: list[str], command: str) -> str:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"hydrofold {command}: error: ")
    assert captured.err.endswith("\n") and captured.err.count("\n") == 1
    return captured.err


@pytest.mark.parametrize("command", ["check", pytest.param("run", marks=pytest.mark.dolfinx)])
def test_unknown_scene_names_what_was_asked_and_what_exists(capsys, monkeypatch, command,
                                                            tmp_path):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("HYDROFOLD_SCENES", raising=False)
    err = _one_line_error(capsys, [command, "no-such-scene"], command)
    assert "'no-such-scene'" in err
    assert "available: " in err and "square-ci" in err and "euler-strip" in err
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("table, message", [
    ("[loading]\nmu_start = -0.01\nmu_end = -0.011\nstepp = 1e-4\n",
     ".loading: unknown key stepp; allowed: mu_start, mu_end, step"),
    ("[loading]\nmu_start = -0.01\nmu_end = -0.01\n", "does not move"),
    ("[loading]\nmu_start = -0.01\nmu_end = -0.011\n[support]\nkind = \"clamp\"\n"
     "faces = [\"left\"]\n", "[support].faces: no face named ['left']"),
])
def test_check_bad_scene_is_one_line(tmp_path, capsys, table, message):
    scene = _write(tmp_path / "bad.toml", 'name = "bad"\n'
                   f'geometry = "{REPOSITORY / "geometries/strip.toml"}"\n' + table)
    err = _one_line_error(capsys, ["check", str(scene)], "check")
    assert str(scene) in err and message in err


@pytest.mark.dolfinx
def test_run_refuses_petsc_options_petsc_refuses_before_writing(tmp_path, capsys):
    """A [solver] petsc option that PETSc's Newton solver refuses (a viewer it does not
    know, a number that is not one, an unknown type) is named in one line, exit status 2,
    and no results folder is made."""
    out = tmp_path / "out"
    err = _one_line_error(capsys, ["run", "square-ci", "--out", str(out),
                                   "--set", "solver.petsc.snes_monitor=true",
                                   "--set", "solver.petsc.snes_rtol=abc",
                                   "--set", "solver.petsc.snes_max_it=30",
                                   "--set", "solver.petsc.ksp_type=nonsense"], "run")
    assert "square-ci.toml: [solver] petsc: PETSc refuses" in err
    assert "snes_monitor = True" in err and "snes_rtol = 'abc' (a wrong value)" in err
    assert "ksp_type = 'nonsense' (an unknown type)" in err and "snes_max_it" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.dolfinx
def test_run_into_a_folder_that_cannot_be_made_is_one_line(tmp_path, capsys):
    (tmp_path / "a-file").write_text("")
    err = _one_line_error(capsys, ["run", "square-ci", "--out",
                                   str(tmp_path / "a-file" / "out")], "run")
    assert f"{tmp_path / 'a-file' / 'out'}: cannot write results there" in err
    assert [p.name for p in tmp_path.iterdir()] == ["a-file"]


@pytest.mark.dolfinx
def test_a_full_disk_mid_run_is_one_line_and_nothing_a_rerun_trusts(tmp_path, capsys,
                                                                    monkeypatch):
    """The disk fills up while the run writes (ENOSPC from its JSON writer, after the
    converged states' tables): one line naming the cause and where the states are, exit
    status 1, no results folder, and the next run into it moves the partial one aside."""
    import errno

    import hydrofold.run

    write_json = hydrofold.run._write_json

    def full_disk(path, data, comm):
        if path.name == "run.json":
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        write_json(path, data, comm)

    monkeypatch.setattr(hydrofold.run, "_write_json", full_disk)
    out = tmp_path / "out"
    argv = ["run", "euler-strip", "--out", str(out), "--quiet",
            "--set", "loading.mu_end=-0.0099"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "cannot write its results ([Errno 28] No space left on device" in err
    assert f"{out}.partial" in err
    assert not out.exists() and (tmp_path / "out.partial" / "path.csv").is_file()
    monkeypatch.setattr(hydrofold.run, "_write_json", write_json)
    assert main(argv) == 0
    assert (out / "status.json").is_file() and (tmp_path / "out.interrupted").is_dir()


def test_check_missing_file(tmp_path, capsys):
    err = _one_line_error(capsys, ["check", str(tmp_path / "none.toml")], "check")
    assert "none.toml: no such scene file" in err


def test_check_reports_holes_rims_and_regions(tmp_path, capsys):
    _write(tmp_path / "holey.toml", '''name = "holey"
outline = { kind = "rectangle", width = 10.0, height = 4.0 }
holes = [{ kind = "circle", name = "big", center = [4.0, 1.0], radius = 0.5 }]
hole_rows = [{ name = "f", start = [-2.0, 0.0], end = [2.0, 0.0], count = 3, radius = 0.3 }]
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
cells = 2
[[rims]]
curves = ["holes"]
width = 0.2
[[regions]]
name = "valley"
shape = { kind = "polygon", points = [[-5, -2], [0, -2], [0, 2], [-5, 2]] }
materials = { gel = "film", film = "gel" }
''')
    scene = _write(tmp_path / "scene.toml", 'name = "holey"\ngeometry = "holey.toml"\n'
                   "[loading]\nmu_start = -0.01\nmu_end = -0.02\n"
                   "[solver]\npetsc = { snes_rtol = 1e-9 }\n[materials.gel]\nchi = 0.2\n")
    assert main(["check", str(scene)]) == 0
    out = capsys.readouterr().out
    assert "\n".join(line for line in out.splitlines() if line.startswith("#   ")) == """\
#   outline  rectangle, width 10, height 4
#   layers   gel: gel 0.1 mm, 1 cell
#            film: film 0.1 mm, 2 cells
#            (bottom first; 0.2 mm in all)
#   holes    4: big, f0, f1, f2
#   rims     holes: rim band 0.2 mm wide
#   regions  valley (polygon, 4 points): layer gel of film, layer film of gel
#   mesh     size 0.5, rim_size default, degree 2
#            structured false, conform_regions false, symmetry none
#   points   none
#   folds    none
#   faces    bottom, top, y_min, x_max, y_max, x_min, big, f0, f1, f2, outline, holes"""
    parsed = tomllib.loads(out)
    assert parsed["solver"] == {"quadrature_degree": 4, "eigenvalues": 2,
                                "petsc": {"snes_rtol": 1e-9}}
    assert parsed["materials"]["gel"]["chi"] == 0.2 and parsed["materials"]["gel"]["Nv"] == 0.001
    assert "imperfection" not in parsed and "# imperfection: not set" in out


@pytest.mark.parametrize("name", ["s-strip", "plate-pentagon"])
def test_check_round_trips_gel_free_scenes(name, capsys, monkeypatch, tmp_path):
    """The report of a water or eigenstretch scene names its loading kind and reads back
    to the same settings."""
    from hydrofold.scene import load_scene, scene_file

    monkeypatch.chdir(tmp_path)
    assert main(["check", name]) == 0
    parsed = tomllib.loads(capsys.readouterr().out)
    scene = load_scene(name)
    assert parsed["loading"]["kind"] in ("water", "eigenstretch")
    settings = scene_file({**parsed, "materials": {}}, "check output")
    assert settings == dataclasses.replace(scene.settings, materials={})
    assert parsed["materials"]["pegda"]["kind"] == "eigenstrain"


#: A 2-rank `hydrofold run` whose rank 1 fails as its run starts (a bug's stand-in): rank 0
#: is then in the mesh's first collective, waiting for it.
_FAILING_RANK = '''
import sys
from mpi4py import MPI
import hydrofold.run
from hydrofold.cli import main
if MPI.COMM_WORLD.rank == 1:
    def broken(*args, **kwargs):
        raise RuntimeError("a bug on rank 1")
    hydrofold.run.run_scene = broken
sys.exit(main(sys.argv[1:]))
'''


@pytest.mark.dolfinx
def test_an_error_on_one_rank_stops_every_rank_with_its_traceback(tmp_path, mpirun):
    """Any exception on one rank of an MPI run ends the whole run with exit status 1 and the
    exception's traceback, instead of leaving the other ranks in a collective forever."""
    import subprocess

    script = tmp_path / "failing_rank.py"
    script.write_text(_FAILING_RANK)
    out = tmp_path / "out"
    done = subprocess.run(
        [mpirun, "-n", "2", "--bind-to", "none", sys.executable, str(script), "run",
         "euler-strip", "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode != 0
    assert "euler-strip failed on rank 1 of 2; stopping every rank" in done.stderr
    assert "RuntimeError: a bug on rank 1" in done.stderr
    assert not out.exists()
