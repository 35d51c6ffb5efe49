"""The plate study's report layer on synthetic results: no FEM, no FEniCSx (NumPy only).

The energy comparison of :class:`AxisComparison`, the edge ratios of an energy map, the
summary and its round trip through JSON, and the table over plates, checked against numbers
worked out by hand from the made-up energies below.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from hydrofold.bilayer.plate_records import BendingResult, PlateState
from hydrofold.bilayer.plate_study import (
    AxisComparison,
    comparison_summary,
    comparison_table,
    edge_energy_ratios,
    read_comparison,
    run_file_tag,
    run_label,
)
from hydrofold.solver.settings import CriticalPoint

Y, X = 90.0, 0.0  # the candidate axes, degrees from +x
CRITICAL = CriticalPoint(load_c=1.0412, bracket=(1.041, 1.0413), found_by="bisection",
                         kind="bifurcation", multiplicity=2, eigenvalues=[-1e-3, -2e-3],
                         load_alignment=[0.0, 0.0], switched=True)


def state(energy: float, stretch: float = 1.2, negative: int = 0, kind: str = "step",
          curvatures=(0.31, 0.02), axis: float = 90.0) -> PlateState:
    return PlateState(stretch, kind, negative, curvatures, axis, energy)


def comparison(e_free=1.0, e_y=1.01, e_x=1.02, released_y=0.995, released_x=0.999,
               y_failure=None, name="plate") -> AxisComparison:
    """A free run (critical point at λs = 1.0412) and the runs imposed about y and x, with
    the energies (mJ) given; ``released_*`` None: that release did not converge."""
    free = BendingResult([state(0.5 * e_free, 1.05), state(e_free, axis=89.99)], [CRITICAL])
    y = BendingResult([state(0.6 * e_y, 1.1), state(e_y, 1.2 if y_failure is None else 1.15)],
                      constrained_axis_deg=Y, failure=y_failure,
                      released=None if released_y is None
                      else state(released_y, negative=1, kind="released"))
    x = BendingResult([state(e_x, axis=0.0)], constrained_axis_deg=X,
                      released=None if released_x is None
                      else state(released_x, kind="released"))
    ratios = {None: [0.8, 1.1, 0.9], Y: [0.7, 1.2, 1.0], X: [0.95, 0.85, 1.3]}
    return AxisComparison(name, free, {Y: y, X: x}, ratios)


def test_the_plate_study_imports_no_fe_module():
    code = ("import sys, hydrofold.bilayer.plate_study; "
            "print(sorted({'dolfinx', 'ufl', 'petsc4py', 'mpi4py'} & set(sys.modules)))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.strip()
    assert loaded == "[]"


def test_run_labels_and_file_tags():
    assert [run_label(r) for r in (None, 90.0, 0.0, 22.5)] == \
        ["free", "axis 90°", "axis 0°", "axis 22.5°"]
    assert [run_file_tag(r) for r in (None, 90.0, 0.0)] == ["free", "axis90", "axis0"]


def test_imposed_and_released_comparison():
    c = comparison()
    assert list(c.runs()) == [None, Y, X] and c.runs()[None] is c.free
    assert c.imposed_axis == Y
    assert c.imposed_saving == pytest.approx((1.02 - 1.01) / 1.02, rel=1e-12)
    assert c.constraint_cost == pytest.approx(0.01, rel=1e-12)  # (1.01 − 1) / 1
    assert c.released_axis == Y
    assert c.released_saving == pytest.approx((0.999 - 0.995) / 0.999, rel=1e-12)
    # The lower candidate may be either: about x here.
    turned = comparison(e_y=1.03, released_y=1.0, released_x=0.99)
    assert turned.imposed_axis == X and turned.released_axis == X
    assert turned.constraint_cost == pytest.approx(0.02, rel=1e-12)


def test_unfinished_runs_give_nan_not_a_winner():
    stopped = comparison(y_failure="step below min_step", released_y=None)
    assert stopped.imposed_axis == X  # the only imposed run that finished
    assert math.isnan(stopped.imposed_saving)  # needs both candidates
    assert stopped.constraint_cost == pytest.approx(0.02, rel=1e-12)
    assert math.isnan(stopped.released_axis) and math.isnan(stopped.released_saving)
    neither = comparison(y_failure="stopped")
    neither.imposed[X].failure = "stopped"
    assert math.isnan(neither.imposed_axis) and math.isnan(neither.constraint_cost)


def test_relaxing_edges_are_those_below_the_plate_mean():
    c = comparison()
    ratios = [0.8, 1.1, 0.9, 0.7, 1.2, 1.0, 0.95, 0.85, 1.3]
    assert c.edge_threshold == pytest.approx(np.mean(ratios), rel=1e-12)  # 0.9778
    assert [c.relaxing_edges(run) for run in (None, Y, X)] == [2, 1, 2]


def test_edge_energy_ratios_find_the_relaxed_edge():
    """A 10 × 6 mm rectangle of 1 mm columns with half the energy density along the bottom
    edge: that edge's ratio is 0.5, the others 1 (the bottom row lies outside their middle
    60 %, the interior is the 6 × 2 columns farther than 2 mm from every edge)."""
    outline = np.array([[-5.0, -3.0], [5.0, -3.0], [5.0, 3.0], [-5.0, 3.0]])
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    shapes = np.array([corners + (x, y) for x in range(-5, 5) for y in range(-3, 3)])
    density = np.where(shapes.mean(axis=1)[:, 1] < -2.0, 0.5, 1.0)
    ratios = edge_energy_ratios(outline, shapes, density, band=1.0)
    assert ratios == pytest.approx([0.5, 1.0, 1.0, 1.0], rel=1e-12)


def test_summary_keys_and_its_round_trip_through_json():
    c = comparison()
    summary = comparison_summary(c)
    assert list(summary["runs"]) == ["free", "axis 90°", "axis 0°"]
    assert summary["runs"]["axis 90°"]["imposed_axis_deg"] == Y
    assert summary["runs"]["axis 90°"]["released"]["energy_mJ"] == 0.995
    assert "released" not in summary["runs"]["free"]
    assert summary["edges_with_edge_effect"] == {"free": 2, "axis 90°": 1, "axis 0°": 2}
    back = read_comparison(json.loads(json.dumps(summary)))
    assert back.name == c.name and back.edge_ratios == c.edge_ratios
    assert back.free.critical[0].load_c == CRITICAL.load_c
    for run, result in c.runs().items():
        assert back.runs()[run].final.energy == result.final.energy
        assert back.runs()[run].failure == result.failure
    for name in ("imposed_axis", "imposed_saving", "constraint_cost", "released_axis",
                 "released_saving", "edge_threshold"):
        assert getattr(back, name) == getattr(c, name), name
    assert comparison_table([back]) == comparison_table([c])


def test_comparison_table_rows():
    rows = comparison_table([
        comparison(name="p0"),
        comparison(e_free=2.0, e_y=2.05, e_x=2.05, released_y=1.999, released_x=1.999,
                   name="p1"),
        comparison(e_free=3.0, e_y=3.1, e_x=3.05, y_failure="stopped", released_y=None,
                   released_x=3.01, name="p2"),
    ]).splitlines()
    assert len(rows) == 5 and rows[1].count("---") == 11
    cells = [[cell.strip() for cell in row.strip("|").split("|")] for row in rows[2:]]
    assert cells[0] == ["p0", "1.0412 (bifurcation ×2, switched)", "89.99, 0",
                        "+0.310, +0.020", "1.000000 (0)", "1.010000 (0) / 1.020000 (0)",
                        "y, 0.9804 %", "1.0000 %", "0.995000 (1) / 0.999000 (0)",
                        "y, 0.4004 %", "2 / 1 / 2"]
    # Equal energies about y and x: "equal" with the round-off gap.
    assert cells[1][6] == "equal (0e+00)" and cells[1][9] == "equal (0e+00)"
    assert cells[1][7] == "2.5000 %"
    # A run that stopped, a release that did not converge: no winner, no cost.
    assert cells[2][5] == "stopped at λs = 1.1500 / 3.050000 (0)"
    assert cells[2][6:10] == ["—", "—", "not converged / 3.010000 (0)", "—"]
