"""The first paper's machines fold as designed: their CI scenes (scenes/*-ci.toml, the full
scenes' mesh sizes and paths stopped early, most on the plate model), serially. What each
checks is what the paper says the design does; where the model makes a choice the paper
leaves open (which diagonal), the test holds the result benchmarks/RESULTS.md reports."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.slow]


@dataclass
class Finished:
    """A finished run: status.json, path.csv rows, critical.json and each fold's angles (°)
    per state, in path order."""

    out: Path
    status: dict
    rows: list[dict[str, str]]
    critical: list[dict]
    folds: dict[str, list[float]]

    def column(self, name: str) -> list[float]:
        return [float(r[name]) for r in self.rows]

    def final_angle(self, fold: str) -> float:
        return self.folds[fold][-1]


@pytest.fixture(scope="module")
def machine(shared_tmp, scene_run):
    """Run a scene (by name, with --set style overrides) into a fresh folder; once per
    (name, overrides) in a module; without overrides, the session's run (``scene_run``)."""
    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    done: dict = {}

    def run(name: str, **overrides) -> Finished:
        key = (name, repr(sorted(overrides.items())))  # values may be lists
        if key not in done:
            if overrides:
                out = shared_tmp(name) / name
                run_scene(load_scene(name, list(overrides.items())), out, progress=False)
            else:
                out = scene_run(name)
            with open(out / "path.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            folds: dict[str, list[float]] = {}
            with open(out / "folds.csv", newline="") as f:
                for r in csv.DictReader(f):
                    folds.setdefault(r["fold"], []).append(float(r["angle_deg"]))
            done[key] = Finished(out, json.loads((out / "status.json").read_text()), rows,
                                 json.loads((out / "critical.json").read_text()), folds)
        return done[key]

    return run


def assert_complete_and_stable(run: Finished) -> None:
    assert run.status["state"] == "complete", run.status
    assert all(int(r["negative_eigenvalues"]) == 0 for r in run.rows)


def folded_diagonal(run: Finished) -> str:
    """The diagonal with the larger final dihedral angle."""
    return max(("diagonal", "antidiagonal"), key=lambda f: abs(run.final_angle(f)))


def assert_mirror_image_diagonals(plus: Finished, minus: Finished, least_angle: float,
                                  angle_tol: float) -> None:
    """The two sides of a pitchfork (--branch + and -) are mirror images: the same critical
    point and energy, the corner one raises the other lowers, and the folded diagonals swap,
    the larger fold beyond ``least_angle`` (°) and equal within ``angle_tol``."""
    assert plus.critical[0]["mu_c"] == pytest.approx(minus.critical[0]["mu_c"], abs=1e-9)
    assert plus.column("energy_mJ")[-1] == pytest.approx(minus.column("energy_mJ")[-1],
                                                         rel=1e-8)
    assert plus.column("corner_pp_uz_mm")[-1] > 0 > minus.column("corner_pp_uz_mm")[-1]
    assert folded_diagonal(plus) != folded_diagonal(minus)
    big = abs(plus.final_angle(folded_diagonal(plus)))
    assert big > least_angle
    assert abs(minus.final_angle(folded_diagonal(minus))) == pytest.approx(big, abs=angle_tol)


# -- corner holes (FIG. 3) ----------------------------------------------------------------
@pytest.mark.xdist_group("machines-corner-holes-4")  # the longest: its own worker
@pytest.mark.parametrize("name", ["corner-holes-4-ci"])
def test_symmetric_corner_holes_pitchfork_into_either_diagonal_with_equal_energy(machine,
                                                                                  name):
    """Two diagonals "with equal probability", on a mesh with the pattern's mirrors. The
    first critical point is a simple pitchfork into a roll parallel to a side, which folds
    both diagonals alike (on the plate, and on the solid's finer meshes, the roll's
    threshold lies 3e-5 before the diagonal mode's: benchmarks/RESULTS.md); from the roll a
    second pitchfork folds one diagonal. Its two sides (--branch + and -) fold the two
    diagonals, mirror images of each other with equal energies."""
    plus, minus = machine(name, **{"loading.branch": "+"}), machine(
        name, **{"loading.branch": "-"})
    for run in (plus, minus):
        assert_complete_and_stable(run)
        first, *later = run.critical
        assert first["kind"] == "bifurcation" and first["multiplicity"] == 1
        assert first["switched"] and later
        roll = next(i for i, r in enumerate(run.rows) if r["kind"] == "switch")
        assert run.folds["diagonal"][roll] == pytest.approx(run.folds["antidiagonal"][roll],
                                                            abs=0.01)
        assert run.folds["diagonal"][roll] < -1.0
    assert_mirror_image_diagonals(plus, minus, least_angle=20.0, angle_tol=0.05)


@pytest.mark.xdist_group("machines-corner-holes-2-adjacent")  # the longest: its own worker
def test_two_adjacent_corner_holes_pitchfork_into_mirror_image_diagonals(machine):
    """Holes at the two corners of one side, on a mesh with their mirror x = 0: the first
    critical point is a simple pitchfork near mu = -0.010416 (the plate's threshold on
    finer meshes: -0.010414, benchmarks/RESULTS.md) straight into a diagonal fold. Its two
    sides (--branch + and -) fold the two diagonals, mirror images of each other with equal
    energies: the paper's "two folding diagonals of equal probability"."""
    plus, minus = machine("corner-holes-2-adjacent-ci", **{"loading.branch": "+"}), machine(
        "corner-holes-2-adjacent-ci", **{"loading.branch": "-"})
    for run in (plus, minus):
        assert_complete_and_stable(run)
        [first] = run.critical
        assert first["kind"] == "bifurcation" and first["multiplicity"] == 1
        assert first["switched"]
        assert first["mu_c"] == pytest.approx(-0.010416, abs=5e-6)
        assert abs(first["bracket"][0] - first["bracket"][1]) <= 1e-6
    assert_mirror_image_diagonals(plus, minus, least_angle=10.0, angle_tol=1e-4)


@pytest.mark.parametrize("name", ["corner-holes-1-ci", "corner-holes-2-opposite-ci",
                                  "corner-holes-3-ci"])
def test_asymmetric_corner_holes_fold_along_one_diagonal_whatever_the_imperfection(
        machine, name):
    """One "predetermined" folding line: the same diagonal folds, by nearly the same angle,
    whichever way the small imperfection pushes. Which one is the model's answer (the paper
    does not say; benchmarks/RESULTS.md): in all three the antidiagonal, the diagonal with
    fewer holes on it (one hole at (3.5, 3.5): none; two opposite on y = x: none; three:
    one against two), as a mountain."""
    diagonal = "antidiagonal"
    up = machine(name)
    down = machine(name, **{"imperfection.force": [0.0, 0.0, -1e-9]})
    for run in (up, down):
        assert_complete_and_stable(run)
        assert folded_diagonal(run) == diagonal
        assert run.final_angle(diagonal) < -5.0
    assert down.final_angle(diagonal) == pytest.approx(up.final_angle(diagonal), abs=1.0)


@pytest.mark.xdist_group("machines-corner-holes-1-solid")  # the longest: its own worker
def test_a_corner_hole_on_the_solid_folds_the_same_diagonal(machine):
    """corner-holes-1-ci on the 3D solid (`--set model.kind=solid`; the CI scene runs on the
    plate): the antidiagonal folds as a mountain, as on the plate (the solid's CI mesh gave
    −16.1° at −0.0109, the plate −15.7°: benchmarks/RESULTS.md, "The plate model against
    the solid")."""
    run = machine("corner-holes-1-ci", **{"model.kind": "solid"})
    assert_complete_and_stable(run)
    assert folded_diagonal(run) == "antidiagonal"
    assert run.final_angle("antidiagonal") < -5.0


# -- hole rows ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["hole-row-straight-ci", "hole-row-bent-ci"])
def test_a_row_of_holes_sets_the_axis_the_square_folds_about(machine, name):
    """"Only folding along line is permitted": the square (which without holes buckles into
    a saddle whose diagonals fold, demos/square.py) bends mostly about the row's direction:
    the dihedral across the row (between points 3 mm to each side) grows to tens of degrees,
    the bending about the other axis (across the line along x) stays well below it. That
    the bending does not concentrate at the row (the panels' control lines turn by more
    per mm than the row's) is the rim model's answer, reported in benchmarks/RESULTS.md."""
    run = machine(name)
    assert_complete_and_stable(run)
    row = run.final_angle("row")
    assert row < -15.0  # a mountain seen from the film side: the gel below shrinks
    assert abs(run.final_angle("across")) < 0.5 * abs(row)
    if name == "hole-row-straight-ci":  # the mesh keeps the mirror x = 0
        assert run.final_angle("panel_left") == pytest.approx(
            run.final_angle("panel_right"), abs=1e-6)


# -- paper airplane (FIG. 5) ----------------------------------------------------------------
def test_the_airplane_folds_a_valley_keel_and_two_mountain_wings(machine):
    """Mountain and valley from the material alone: the keel's crease (gel on top) is a
    valley, the wing creases (gel below) are mountains, both wings by the same angle (the
    mesh keeps the mirror y = 0)."""
    run = machine("airplane-ci")
    assert_complete_and_stable(run)
    keel, left, right = (run.final_angle(f) for f in ("keel", "wing_left", "wing_right"))
    assert keel > 5.0 and left < -5.0
    assert right == pytest.approx(left, abs=1e-6)
    # Every state folds the same ways: the signs are set from the first step on.
    assert all(k > 0 for k in run.folds["keel"][1:])
    assert all(w < 0 for w in run.folds["wing_left"][1:])


# -- propeller (FIG. 7) ---------------------------------------------------------------------
def handedness(run: Finished, geometry_name: str) -> list[int]:
    """Per blade, +1 or -1: the fold's sign (mountain or valley) times the side to which its
    line leans off the blade's axis (counter-clockwise from the outward axis: +1). A blade
    folding its tip flap down along a line leaning one way turns its tip one way round."""
    import numpy as np

    from hydrofold.geometry import load_geometry

    hands = []
    for fold in load_geometry(geometry_name).folds:
        a, b = np.asarray(fold.line[0]), np.asarray(fold.line[-1])
        axis = (a + b) / np.linalg.norm(a + b)  # outward through the line's middle
        direction = (b - a) * np.sign(np.dot(b - a, axis))  # the line, pointing outward
        lean = np.sign(axis[0] * direction[1] - axis[1] * direction[0])
        hands.append(int(np.sign(run.final_angle(fold.name)) * lean))
    return hands


@pytest.mark.xdist_group("machines-propellers")  # the longest: its own worker
def test_every_blade_folds_with_one_handedness_and_the_mirror_image_with_the_other(machine):
    """"Blades are folded in right-handed direction": the three blades fold the same way,
    by the same angle, along their inclined hinges (the fitted hinge on the designed line),
    and the mirrored
    design (geometries/propeller-left.toml) with the other handedness."""
    hands = {}
    for name in ("propeller", "propeller-left"):
        run = machine(f"{name}-ci")
        assert_complete_and_stable(run)
        with open(run.out / "folds.csv", newline="") as f:
            last = {r["fold"]: r for r in csv.DictReader(f)}  # the last state's rows
        for k in range(3):  # alike: the mesh keeps the design's three-fold rotation
            assert abs(run.final_angle(f"blade{k}")) > 5.0
            assert run.final_angle(f"blade{k}") == pytest.approx(run.final_angle("blade0"),
                                                                 abs=1e-4)
            assert abs(float(last[f"blade{k}"]["hinge_angle_deg"])) < 10.0
            assert abs(float(last[f"blade{k}"]["hinge_offset_mm"])) < 0.3
        hands[name] = handedness(run, name)
        assert len(set(hands[name])) == 1, hands
    assert hands["propeller"][0] == -hands["propeller-left"][0]


# -- butterfly (FIG. 4) ---------------------------------------------------------------------
def test_both_butterfly_wings_fold_by_the_same_angle(machine):
    """The wings fold along their rows of holes, both by the same angle (the mesh keeps the
    butterfly's mirror), as mountains seen from the film side."""
    run = machine("butterfly-ci")
    assert_complete_and_stable(run)
    right, left = run.final_angle("wing_right"), run.final_angle("wing_left")
    assert right < -5.0
    assert left == pytest.approx(right, abs=1e-6)


# -- hydrogel flower (FIG. 6) ---------------------------------------------------------------
def test_the_flower_closes_every_petal_by_the_same_angle(machine):
    """The petals rise along their hinges (gel on top: valleys seen from the top), every one
    alike on the six-fold symmetric mesh, and keep rising as mu goes down."""
    run = machine("flower-gel-ci")
    assert_complete_and_stable(run)
    petal0, petal1 = run.folds["petal0"], run.folds["petal1"]
    assert petal0[-1] > 5.0
    assert petal1[-1] == pytest.approx(petal0[-1], abs=1e-6)
    assert all(b > a for a, b in zip(petal0[1:], petal0[2:]))
