"""Self-penetration check (hydrofold.contact): the triangle test on hand-made triangles
(NumPy only), then strips folded and rolled by hand (a prescribed displacement), where it is
known whether the plate passes through itself."""

import re

import numpy as np
import pytest

from hydrofold.contact import crossing_pairs, quads_to_triangles, triangles_cross
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape
from tests.strips import run_strip

LAYERS = [Layer("gel", "gel", 0.1), Layer("film", "film", 0.1)]
LENGTH, WIDTH, THICKNESS = 10.0, 1.0, 0.2  # mm


# -- the triangle test ------------------------------------------------------------------------
def pair(a, b) -> tuple[np.ndarray, np.ndarray]:
    return np.array([a], dtype=float), np.array([b], dtype=float)


FLAT = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


@pytest.mark.parametrize("other, cross", [
    ([(0.2, 0.2, -0.5), (0.2, 0.2, 0.5), (0.6, 0.6, 0.5)], True),    # an edge through it
    ([(0.2, -0.5, -0.5), (0.2, 1.5, -0.5), (0.2, 0.5, 1.0)], True),  # its edges through that
    ([(0.9, 0.9, -0.5), (0.9, 0.9, 0.5), (2.0, 2.0, 0.0)], False),   # through its plane, beside it
    ([(0.2, 0.2, 0.0), (0.2, 0.2, 1.0), (0.8, 0.8, 1.0)], False),    # touching it at a corner
    ([(0.1, 0.1, 0.0), (0.5, 0.1, 0.0), (0.1, 0.5, 0.0)], False),    # in its plane (coplanar)
    ([(0.0, 0.0, 0.1), (1.0, 0.0, 0.1), (0.0, 1.0, 0.1)], False),    # parallel, above it
])
def test_two_triangles_cross_only_when_an_edge_passes_through_the_inside(other, cross):
    a, b = pair(FLAT, other)
    assert triangles_cross(a, b)[0] == cross
    assert triangles_cross(b, a)[0] == cross


def test_coplanar_triangles_do_not_cross_whatever_the_round_off():
    """Two overlapping triangles in one plane, turned 1000 random ways: the round-off of
    their orientation volumes (which without the tolerance makes about half of them cross)
    never counts. A run's surfaces have such pairs: a strip of a cylinder along its axis."""
    from scipy.spatial.transform import Rotation

    a = np.array([[0.0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]])
    b = a + [0.02, 0.02, 0.0]
    turns = Rotation.random(1000, random_state=1)
    shift = np.array([3.7, -1.3, 0.6])
    corners_a = np.stack([turn.apply(a) + shift for turn in turns])
    corners_b = np.stack([turn.apply(b) + shift for turn in turns])
    assert not np.any(triangles_cross(corners_a, corners_b))


def test_a_quadrilateral_splits_along_its_diagonal_into_two_triangles_covering_it():
    quad = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0], [2, 1, 0]])  # DOLFINx order
    triangles = quads_to_triangles(np.array([[0, 1, 2, 3]]))
    corners = quad[triangles]
    areas = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                          corners[:, 2] - corners[:, 0]), axis=1)
    np.testing.assert_allclose(areas, [1.0, 1.0])
    assert sorted(map(sorted, triangles.tolist())) == [[0, 1, 3], [0, 2, 3]]


def test_neighbours_sharing_a_vertex_are_not_compared():
    """A fan folded so sharply that its two wings cross, sharing a vertex: not counted;
    moved apart by a hair so they share none, the crossing is found."""
    points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0],
                       [0.2, 0.2, -1], [0.2, 0.2, 1], [0.0, 0, 0]])
    assert len(crossing_pairs(points, np.array([[0, 1, 2], [0, 3, 4]]))) == 0
    assert crossing_pairs(points, np.array([[0, 1, 2], [5, 3, 4]])).tolist() == [[0, 1]]


# -- strips folded and rolled by hand --------------------------------------------------------
def strip() -> PlateGeometry:
    """A 10 × 1 × 0.2 mm two-layer strip on a 0.5 mm grid, x from -5 to 5 mm."""
    return PlateGeometry(name="strip",
                         outline=Shape(kind="rectangle", width=LENGTH, height=WIDTH),
                         layers=LAYERS, mesh=MeshSize(size=0.5, structured=True))


def self_contact(position):
    """The strip's self-contact when every point x (3, n) of the flat strip moves to
    ``position(x)`` (a Q2 displacement), on every rank."""
    import dolfinx

    from hydrofold.contact import BoundarySurface
    from hydrofold.mesh import mesh_plate

    plate = mesh_plate(strip())
    V = dolfinx.fem.functionspace(plate.mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    u.interpolate(lambda x: position(x) - x)
    return BoundarySurface(plate.mesh).self_contact(u)


def folded(angle_deg: float):
    """Turns the half x > 0 by ``angle_deg`` about the line x = 0 at mid-thickness
    (positive: lifting it towards +z)."""
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))

    def position(x):
        moved = x.copy()
        right = x[0] > 0
        dx, dz = x[0][right], x[2][right] - 0.5 * THICKNESS
        moved[0][right] = c * dx - s * dz
        moved[2][right] = 0.5 * THICKNESS + s * dx + c * dz
        return moved

    return position


def rolled(radius: float, pitch: float = 0.0):
    """Rolls the strip towards +z about an axis parallel to y: its mid-surface a spiral
    whose radius starts at ``radius`` at x = -5 and shrinks by ``pitch`` per turn (mm), at
    one radian per ``radius`` of length; the thickness keeps to the radius."""

    def position(x):
        angle = (x[0] + 0.5 * LENGTH) / radius
        r = radius - pitch * angle / (2 * np.pi) - (x[2] - 0.5 * THICKNESS)
        return np.stack([-0.5 * LENGTH + r * np.sin(angle), x[1], radius - r * np.cos(angle)])

    return position


CLOSING_RADIUS = LENGTH / (2 * np.pi)  # the mid-surface just closes into a tube


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("position", [lambda x: x, folded(90.0), folded(-90.0),
                                      rolled(1.1 * CLOSING_RADIUS),
                                      rolled(1.1 * CLOSING_RADIUS, pitch=0.06)],
                         ids=["flat", "valley-90", "mountain-90", "tube-open", "spiral-open"])
def test_a_flat_folded_or_rolled_strip_that_does_not_close_has_no_self_contact(position):
    assert self_contact(position) is None


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("angle", [200.0, -190.0])
def test_a_strip_folded_past_180_degrees_passes_through_itself(angle):
    """Folded about its mid-surface, the turned half enters the other half: its mid-surface
    alone would not show it (the two halves of it meet only at the hinge line)."""
    found = self_contact(folded(angle))
    assert found is not None and found.crossing_pairs > 0
    (xa, _, _), (xb, _, _) = found.where_mm
    assert xa * xb < 0  # a triangle of each half


@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_strip_rolled_past_a_full_turn_passes_through_itself():
    """A spiral whose turns are 0.06 mm apart, less than the 0.2 mm thickness: one turn
    inside the other; the crossing is between two points one turn apart along the strip."""
    # 0.87: the overlap ends inside a cell of the first turn (0.85 would put the end wall
    # exactly on a plane of its vertices: touching, not crossing, in exact arithmetic)
    found = self_contact(rolled(0.87 * CLOSING_RADIUS, pitch=0.06))
    assert found is not None
    (xa, _, _), (xb, _, _) = found.where_mm
    assert abs(abs(xa - xb) - 2 * np.pi * 0.87 * CLOSING_RADIUS) < 1.0


# -- a run that stops there ------------------------------------------------------------------
RING_SCENE = """
name = "ring-strip"
geometry = "ring-strip.toml"
[loading]
mu_start = -0.01
mu_end = -0.04
step = 1e-3
max_step = 2e-3
[support]
kind = "rigid"
[output]
track = ["tip"]
fields = false
stop_at_self_contact = true
"""


@pytest.mark.slow
@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_run_stops_where_the_strip_closes_into_a_ring(shared_tmp, capsys):
    """A rimless 10 mm strip bends into a ring as mu falls; where its ends pass through each
    other (about mu = -0.0195 on this coarse grid, the tip moved 4 mm) the run stops,
    complete, with the state kept and reported in status.json, run.json and on the
    screen."""
    import csv
    import json

    from mpi4py import MPI

    status, out = run_strip(shared_tmp("ring"), "ring-strip", RING_SCENE,
                            'points = { tip = [5.0, 0.0] }')
    with open(out / "path.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    found = json.loads((out / "run.json").read_text())["self_contact"]
    assert status == json.loads((out / "status.json").read_text())
    assert status["state"] == "complete"
    # status.json's mu is the state's, to 6 digits; path.csv's is rounded on its own (a
    # tie such as -0.01940625 may round either way between the two).
    stopped = re.fullmatch(r"self-contact at mu = (\S+) \(step (\d+)\)", status["stopped"])
    assert stopped and int(stopped[2]) == int(last["step"])
    assert float(stopped[1]) == pytest.approx(float(last["mu"]), rel=1e-5)
    at = f"mu = {stopped[1]} (step {last['step']})"
    assert found["mu"] == pytest.approx(float(last["mu"]), rel=1e-9) and found["mu"] > -0.04
    assert found["step"] == int(last["step"]) and found["crossing_pairs"] > 0
    (xa, _, _), (xb, _, _) = found["where_mm"]
    assert abs(xa) > 4 and abs(xb) > 4 and xa * xb < 0  # the two ends
    assert float(last["tip_ux_mm"]) < -3.0  # the tip has come round under the centre
    if MPI.COMM_WORLD.rank == 0:
        lines = [line for line in capsys.readouterr().out.splitlines() if "warning" in line]
        assert len(lines) == 1
        assert lines[0].startswith(f"warning: the plate passes through itself at {at}")


@pytest.mark.dolfinx
def test_a_water_path_stops_at_the_state_its_callback_stops():
    """The water path's own loop (no Continuation) ends where on_state raises StopPath,
    with no failure and the states before it kept (stand-ins for the plate, no mesh)."""
    from types import SimpleNamespace

    from hydrofold.run import _follow_water
    from hydrofold.solver.continuation import StopPath

    actuation = SimpleNamespace(
        solid=SimpleNamespace(stress_scale=1.0),
        newton=SimpleNamespace(assemble_energy=lambda: 0.0),
        advance_to=lambda t: SimpleNamespace(newton_iterations=3))
    seen = []

    def on_state(record, solid):
        seen.append(record.load)
        if record.load == 20.0:
            raise StopPath("self-contact at time_s = 20")

    failure, iterations = _follow_water(actuation, SimpleNamespace(times=[10.0, 20.0, 30.0]),
                                        on_state)
    assert failure is None and iterations == 6 and seen == [0.0, 10.0, 20.0]
