"""Snaps on the path. scenes/snap-strip.toml: a clamped gel strip with a stiff patch on its
middle, buckled into an arch by the swelling and held there by a small dead force, snaps to
the other side when the patch's bending wins, through an antisymmetric mode (a subcritical
bifurcation; measured 2026-12-16: at mu = -0.0083987, from +0.54 mm to -0.99 mm at the
middle, 1 min 10 s serially). scenes/snap-fold.toml: the same with the patch 1 mm off the
middle, where the arch's path folds back at a limit point (2026-12-21: mu = -0.0089650,
from +0.15 mm to -0.73 mm, 32 s serially)."""

import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


@pytest.fixture(scope="module")
def snapped(finished_run):
    return finished_run("snap-strip")


@pytest.fixture(scope="module")
def folded(finished_run):
    return finished_run("snap-fold")


def test_the_path_reaches_its_end_on_stable_states_only(snapped):
    status, rows, _ = snapped
    assert status["state"] == "complete"
    assert rows[-1]["mu"] == "-0.008"
    assert all(int(r["negative_eigenvalues"]) == 0 for r in rows)
    assert {r["kind"] for r in rows} <= {"step", "bisection", "jump"}


def test_the_snap_is_located_and_recorded_as_a_jump(snapped):
    _, rows, critical = snapped
    assert len(critical) == 1 and critical[0]["switched"]
    low, high = critical[0]["bracket"]  # the path's side first
    assert abs(high - low) <= 1e-7
    jumps = [i for i, r in enumerate(rows) if r["kind"] == "jump"]
    assert len(jumps) == 1
    before, jump = rows[jumps[0] - 1], rows[jumps[0]]
    assert before["kind"] == "bisection"
    assert float(before["mu"]) == pytest.approx(low, abs=1e-10)  # path.csv: 10 digits
    # The arch is up before and down after (the middle's uz changes sign, by over 1 mm) ...
    assert float(before["middle_uz_mm"]) > 0.3 and float(jump["middle_uz_mm"]) < -0.5
    # ... and the snap releases energy at the jump's load.
    assert float(jump["energy_mJ"]) < float(jump["energy_before_mJ"])
    # Both sides go on: states on the arch before the snap, on the snapped side after it.
    assert any(float(r["middle_uz_mm"]) > 0.3 for r in rows[:jumps[0] - 1])
    assert len(rows) > jumps[0] + 1


def test_a_limit_point_is_located_and_passed_by_a_jump(folded):
    status, rows, critical = folded
    assert status["state"] == "complete" and rows[-1]["mu"] == "-0.0085"
    assert all(int(r["negative_eigenvalues"]) == 0 for r in rows)
    assert [r["kind"] for r in rows].count("jump") == 1
    assert len(critical) == 1
    fold = critical[0]
    # A limit point (the lowest eigenvalue goes as the square root of the distance), though
    # the mode's overlap with dR/dmu is small in the Euclidean norm.
    assert fold["kind"] == "limit point" and fold["found_by"] == "step failure"
    assert fold["switched"] and fold["load_alignment"][0] < 1e-3
    j = next(i for i, r in enumerate(rows) if r["kind"] == "jump")
    before, jump = rows[j - 1], rows[j]
    last, jumped_at = fold["bracket"]
    assert float(before["mu"]) == pytest.approx(last, abs=1e-10)
    assert float(jump["mu"]) == pytest.approx(jumped_at, abs=1e-10)
    # Located: the fold lies between the last state and the jump, and the last state is next
    # to it (its lowest eigenvalue below 5 % of the branch's largest: lambda^2 goes as the
    # distance, so the state is within 0.25 % of the branch's length of the fold).
    assert last < fold["mu_c"] < jumped_at
    start = max((i for i, r in enumerate(rows[:j]) if r["kind"] != "step"), default=0)
    branch = [float(r["lowest_eigenvalue_MPa_per_mm2"]) for r in rows[start:j]]
    assert float(before["lowest_eigenvalue_MPa_per_mm2"]) < 0.05 * max(branch)
    # The arch is up before and down after, and the snap releases energy at the jump's load.
    assert float(before["middle_uz_mm"]) > 0.1 and float(jump["middle_uz_mm"]) < -0.5
    assert float(jump["energy_mJ"]) < float(jump["energy_before_mJ"])
    assert sum(r["kind"] == "step" for r in rows[:j]) >= 5 and len(rows) > j + 3
