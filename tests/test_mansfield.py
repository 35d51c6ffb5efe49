"""Mansfield's lenticular disc on the plate model (issue 13: a thickness field on the plate).

A free disc of radius R, thickness h0 (1 − r²/R²), with a natural curvature κ̄ uniform over
it (an eigenstrain linear through the thickness), against the exact uniform-curvature
solution of :mod:`hydrofold.mansfield`: the spherical cap, its double bifurcation at
κ̄_cr R²/h0 = 5.1557 (ν = 0.3) and the cylinder past it.

scenes/mansfield-disc-ci.toml runs it (1 mm triangles, h0/R = 0.01) as a user does, along
the spherical branch through its bifurcation; the cylinder is reached by the same scene
with switching on, in a run of its own (on a disc the cylinder's axis is a neutral mode, so
its orientation, unlike the curvatures, is not a result). The centre curvatures are the
runs' measures.csv (the mid-surface fitted within 2.5 mm), κ̄ = 2 ln λs / h0 of the load λs.
"""

import pytest

from hydrofold.io.tables import read_rows
from hydrofold.mansfield import (
    cap_natural_curvature,
    critical_cap_curvature,
    critical_natural_curvature,
)
from hydrofold.materials import linear_natural_curvature

pytestmark = [pytest.mark.dolfinx, pytest.mark.slow]

SCENE = "mansfield-disc-ci"
NU, H0, RADIUS = 0.3, 0.05, 5.0  # geometries/mansfield-disc.toml, the scene's material
NATURAL_CRITICAL = critical_natural_curvature(NU, H0, RADIUS)
CAP_CRITICAL = critical_cap_curvature(NU, H0, RADIUS)


def natural_curvature(stretch: float) -> float:
    """κ̄ (1/mm) of the heated layer at the load λs: its eigenstrain ±ln λs at the faces."""
    return linear_natural_curvature(stretch, H0)


def read_curvatures(out) -> list[tuple[float, float, float]]:
    """(κ̄, |κ1|, |κ2|) (1/mm) of each state of a run's measures.csv."""
    return [(natural_curvature(float(r["stretch"])), abs(float(r["centre_kappa1_per_mm"])),
             abs(float(r["centre_kappa2_per_mm"]))) for r in read_rows(out / "measures.csv")]


@pytest.fixture(scope="module")
def disc(finished_run, scene_run):
    status, rows, critical = finished_run(SCENE)
    return status, rows, critical, read_curvatures(scene_run(SCENE))


def test_the_cap_loses_stability_at_mansfields_critical_curvature(disc):
    """Within 1 % of the exact threshold (measured 0.36 % low on these 1 mm triangles,
    0.10 % on the full scene's 0.5 mm), a double bifurcation (the cylinders' pair)."""
    status, _, critical, _ = disc
    assert status["state"] == "complete"
    point = critical[0]
    assert point["kind"] == "bifurcation" and point["multiplicity"] == 2
    assert natural_curvature(point["stretch_c"]) == pytest.approx(NATURAL_CRITICAL, rel=0.01)


def test_the_spherical_branch_has_mansfields_curvature(disc):
    """Every state of the spherical branch, stable and past the threshold unstable: κ1 = κ2
    (to 1e-4; measured 3e-5) and κ̄(κ) of the uniform-curvature solution within 1 %
    (measured 0.41 % at most)."""
    _, rows, _, curvatures = disc
    assert any(r["kind"] == "unstable" for r in rows)
    assert len(curvatures) >= 8
    for natural, k1, k2 in curvatures[1:]:
        assert k1 - k2 < 1e-4 * k1
        assert cap_natural_curvature(k1, NU, H0, RADIUS) == pytest.approx(natural, rel=0.01)


def test_past_the_threshold_the_disc_is_a_cylinder_of_mansfields_curvatures(tmp_path):
    """Switched at the bifurcation (`--set loading.switch_branch=true`): every state past it
    is stable with κ1 + κ2 = (1 + ν) κ̄ within 1 % (measured 0.09 %) and κ1 κ2 = κ_cr²
    within 2 % (measured 1.3 % on this mesh, 0.2 % on 0.5 mm)."""
    import json

    from hydrofold.cli import main

    out = tmp_path / "switched"
    assert main(["run", SCENE, "--set", "loading.switch_branch=true", "--set",
                 "loading.stretch_end=1.00033", "--out", str(out), "--quiet"]) == 0
    critical = json.loads((out / "critical.json").read_text())
    assert critical[0]["switched"]
    above = [c for c in read_curvatures(out)
             if c[0] > natural_curvature(critical[0]["stretch_c"])]
    assert len(above) >= 2
    for natural, k1, k2 in above:
        assert k2 < 0.5 * k1  # no longer a cap
        assert k1 + k2 == pytest.approx((1 + NU) * natural, rel=0.01)
        assert k1 * k2 == pytest.approx(CAP_CRITICAL**2, rel=0.02)
