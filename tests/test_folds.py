"""Designed folds: the data checks (NumPy only) and the measured fold angle and hinge line on
plates folded by hand (a rigid rotation of one side about a line), where the answer is known.
"""

import numpy as np
import pytest

from hydrofold.geometry import Fold, Layer, MeshSize, PlateGeometry, Shape, signed_side
from tests.strips import run_strip

LAYERS = [Layer("gel", "gel", 0.1), Layer("film", "film", 0.1)]


def strip(folds=(), holes=(), structured=True) -> PlateGeometry:
    """A 10 × 4 mm two-layer strip on a 0.5 mm grid."""
    return PlateGeometry(name="strip", outline=Shape(kind="rectangle", width=10.0, height=4.0),
                         layers=LAYERS, mesh=MeshSize(size=0.5, structured=structured),
                         holes=list(holes), folds=list(folds))


def across(name="hinge", x=0.0, sides=((-3.0, 0.0), (3.0, 0.0))) -> Fold:
    return Fold(name=name, line=[(x, -2.0), (x, 2.0)], sides=sides)


# -- data -------------------------------------------------------------------------------------
def test_signed_side_is_positive_on_the_left_of_the_line():
    line = np.array([[0.0, -2.0], [0.0, 2.0]])  # pointing +y: its left is -x
    d = signed_side(line, np.array([[-1.0, 0.0], [0.5, 1.0], [-1.0, 5.0]]))
    np.testing.assert_allclose(d, [1.0, -0.5, np.sqrt(10.0)])  # the last from the end point


@pytest.mark.parametrize("fold, message", [
    (dict(line=[(0.0, 0.0)]), "two or more distinct"),
    (dict(line=[(0.0, 0.0), (0.0, 0.0)]), "two or more distinct"),
    (dict(sides=((-3.0, 0.0), (-1.0, 1.0))), "opposite sides"),
])
def test_a_fold_needs_a_line_and_a_side_on_each_side_of_it(fold, message):
    table = dict(name="f", line=[(0.0, -2.0), (0.0, 2.0)], sides=((-3.0, 0.0), (3.0, 0.0)))
    with pytest.raises(ValueError, match=message):
        Fold(**{**table, **fold})


def test_folds_must_cross_the_plate_and_have_their_sides_on_it():
    strip([across()])  # fine
    with pytest.raises(ValueError, match="does not cross the plate"):
        strip([Fold("f", [(-4.0, 3.0), (4.0, 3.0)], ((0.0, 2.5), (0.0, 3.5)))])
    with pytest.raises(ValueError, match="not on the plate"):
        strip([across(sides=((-3.0, 0.0), (6.0, 0.0)))])
    with pytest.raises(ValueError, match="not on the plate"):
        strip([across(sides=((-3.0, 0.0), (3.0, 0.0)))],
              holes=[Shape(kind="circle", name="h", center=(3.0, 0.0), radius=0.5)],
              structured=False)
    with pytest.raises(ValueError, match="unique"):
        strip([across(), across()])


# -- measured on plates folded by hand -------------------------------------------------------
def folded(geometry: PlateGeometry, angle_deg: float, point=(0.0, 0.0), direction=(0.0, 1.0)):
    """u of ``geometry``'s mesh that turns the part right of the line through ``point``
    along ``direction`` by ``angle_deg`` about that line (at mid-thickness): positive lifts
    it towards +z (a valley seen from the top face)."""
    import dolfinx
    from scipy.spatial.transform import Rotation

    from hydrofold.mesh import mesh_plate

    plate = mesh_plate(geometry)
    V = dolfinx.fem.functionspace(plate.mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    d = np.array([*direction, 0.0]) / np.hypot(*direction)
    pivot = np.array([*point, 0.5 * geometry.thickness])
    turn = Rotation.from_rotvec(-np.radians(angle_deg) * d)  # lifts the right side

    def displacement(x):
        X = x.T - pivot
        right = (d[0] * X[:, 1] - d[1] * X[:, 0]) < 0
        moved = X.copy()
        moved[right] = turn.apply(X[right])
        return (moved - X).T

    u.interpolate(displacement)
    return u


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("angle", [30.0, -60.0, 150.0])
def test_fold_angle_of_a_hand_folded_strip_and_its_sign(angle):
    from hydrofold.folds import measure_fold

    geometry = strip([across()])
    state = measure_fold(folded(geometry, angle), geometry.folds[0], patch=0.5)
    assert state.angle_deg == pytest.approx(angle, abs=1e-6)
    assert state.hinge_offset_mm == pytest.approx(0.0, abs=0.13)  # half a sample spacing
    assert state.hinge_angle_deg == pytest.approx(0.0, abs=1.0)


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_hinge_line_off_the_designed_one_is_measured():
    from hydrofold.folds import measure_fold

    geometry = strip([across(sides=((-4.0, 0.0), (4.0, 0.0)))])
    # the real hinge 1 mm to the right of the designed line (x = 0): offset -1 (left = -x)
    state = measure_fold(folded(geometry, 40.0, point=(1.0, 0.0)), geometry.folds[0], 0.5)
    assert state.angle_deg == pytest.approx(40.0, abs=1e-6)
    assert state.hinge_offset_mm == pytest.approx(-1.0, abs=0.13)
    # the real hinge turned 10° counter-clockwise about the designed line's middle
    turned = (-np.sin(np.radians(10.0)), np.cos(np.radians(10.0)))
    state = measure_fold(folded(geometry, 40.0, direction=turned), geometry.folds[0], 0.5)
    assert state.hinge_angle_deg == pytest.approx(10.0, abs=2.0)
    assert state.hinge_offset_mm == pytest.approx(0.0, abs=0.13)


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_flat_plate_has_a_zero_fold_angle_and_no_hinge():
    from hydrofold.folds import measure_fold

    geometry = strip([across()])
    state = measure_fold(folded(geometry, 0.0), geometry.folds[0], patch=0.5)
    assert state.angle_deg == pytest.approx(0.0, abs=1e-9)
    assert np.isnan(state.hinge_angle_deg) and np.isnan(state.hinge_offset_mm)


#: The strip's designed fold, across its middle.
STRIP_FOLD = ('folds = [{ name = "middle", line = [[0.0, -0.5], [0.0, 0.5]], '
              'sides = [[-3.0, 0.0], [3.0, 0.0]] }]')
STRIP_POINTS = 'points = { tip = [5.0, 0.0] }'

SCENE = """
name = "folded-strip"
geometry = "folded-strip.toml"
[loading]
mu_start = -0.01
mu_end = -0.0104
step = 2e-4
max_step = 2e-4
[support]
kind = "rigid"
[output]
track = ["tip"]
fields = false
"""


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_run_writes_the_fold_angles_of_its_designed_folds(shared_tmp):
    """A rimless strip bends from the start, its gel (bottom) shrinking: a mountain seen from
    the top, growing; folds.csv has a row per state and fold, folds.png is written."""
    import csv
    import json

    status, out = run_strip(shared_tmp("folds"), "folded-strip", SCENE,
                            f"{STRIP_POINTS}\n{STRIP_FOLD}")
    assert status["state"] == "complete"
    with open(out / "path.csv", newline="") as f:
        states = list(csv.DictReader(f))
    with open(out / "folds.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["fold"] for r in rows] == ["middle"] * len(states) and len(states) == 3
    angles = [float(r["angle_deg"]) for r in rows]
    assert angles[0] == pytest.approx(0.0, abs=1e-9)
    assert 0 > angles[1] > angles[2]
    assert (out / "folds.png").stat().st_size > 0
    run = json.loads((out / "run.json").read_text())
    assert run["self_contact"] is None  # bent a little: far from closing on itself
