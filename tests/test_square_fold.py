"""The square of FIG. 2 through both bifurcations and the snap: scenes/square-fold-ci.toml,
the `square` scene stopped just past its jump (serial; 10–19 min on the CI machine kind,
depending on the VM and what else runs, 2026-12-16/17). Values measured on the same
mesh by `hydrofold run square`."""

import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.slow]


@pytest.fixture(scope="module")
def folded(finished_run):
    return finished_run("square-fold-ci")


def test_every_state_is_stable_to_the_end(folded):
    status, rows, _ = folded
    assert status["state"] == "complete"
    assert float(rows[-1]["mu"]) == pytest.approx(-0.0121, abs=1e-12)
    assert all(int(r["negative_eigenvalues"]) == 0 for r in rows)


def test_both_bifurcations_are_switched_and_the_branch_end_is_a_jump(folded):
    _, rows, critical = folded
    assert [p["found_by"] for p in critical] == ["inertia change", "inertia change",
                                                 "step failure"]
    assert all(p["switched"] for p in critical)
    # The first two: simple bifurcations (modes orthogonal to the load), at the values of
    # the `square` run (bisection tolerance 1e-6).
    assert [p["kind"] for p in critical[:2]] == ["bifurcation", "bifurcation"]
    assert critical[0]["mu_c"] == pytest.approx(-0.010402, abs=2e-6)
    assert critical[1]["mu_c"] == pytest.approx(-0.011415, abs=2e-6)
    assert critical[2]["mu_c"] == pytest.approx(-0.011805, abs=1e-5)
    kinds = [r["kind"] for r in rows]
    assert kinds.count("switch") == 2 and kinds.count("jump") == 1
    jump = rows[kinds.index("jump")]
    assert float(jump["energy_mJ"]) < float(jump["energy_before_mJ"])


def test_the_square_rolls_about_an_axis_parallel_to_a_side(folded):
    """Before the snap the corners of the two diagonals differ (the asymmetric shape), after
    it the two corners of one side are at the same height (a tube about y)."""
    _, rows, _ = folded
    kinds = [r["kind"] for r in rows]
    before, after = rows[kinds.index("jump") - 1], rows[-1]
    assert abs(float(before["corner_uz_mm"]) - float(before["corner2_uz_mm"])) > 0.1
    assert float(after["corner_uz_mm"]) == pytest.approx(float(after["corner2_uz_mm"]),
                                                         abs=1e-6)
    assert float(after["corner_uz_mm"]) < -0.4
