"""A snap-through on the path: scenes/snap-strip.toml, a clamped gel strip with a stiff
patch on its middle, buckled into an arch by the swelling and held there by a small dead
force, snaps to the other side when the patch's bending wins (measured 2026-12-16: at
mu = -0.0083987, from +0.54 mm to -0.99 mm at the middle, 1 min 10 s serially)."""

import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


@pytest.fixture(scope="module")
def snapped(finished_run):
    return finished_run("snap-strip")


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
