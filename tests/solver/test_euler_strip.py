"""Analytic check of the bifurcation machinery: a clamped gel strip buckles as an Euler column.

Raising mu from mu0 swells the gel; the clamps block the axial swelling, the strip is
compressed, and buckles when the blocked swelling strain reaches π² h² / (3 L²)
(hydrofold.swelling.clamped_strip_buckling_mu, derived in docs/theory.md).
"""

import dolfinx
import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.materials import GelParameters
from hydrofold.model import SwellingSolid, clamp
from hydrofold.solver.continuation import Continuation
from hydrofold.solver.settings import ContinuationSettings
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.swelling import clamped_strip_buckling_mu, free_swelling_stretch

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]

LENGTH, WIDTH, THICKNESS = 10.0, 0.3, 0.2  # mm; L/h = 50, buckles through the thickness


@pytest.fixture(scope="module")
def buckled_strip():
    mesh = dolfinx.mesh.create_box(
        MPI.COMM_WORLD, [np.zeros(3), np.array([LENGTH, WIDTH, THICKNESS])], [50, 2, 2],
        dolfinx.mesh.CellType.hexahedron,
    )
    gel = GelParameters()
    solid = SwellingSolid(mesh, None, {"gel": []}, {"gel": gel})
    ends = dolfinx.mesh.locate_entities_boundary(
        mesh, 2, lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], LENGTH)
    )
    minimiser = EnergyMinimiser(solid.energy, solid.u, [clamp(solid.V, ends)], prefix="euler_")
    mu_c = clamped_strip_buckling_mu(LENGTH, THICKNESS, gel.mu0, gel.Nv, gel.chi)
    dmu = mu_c - gel.mu0
    settings = ContinuationSettings(
        load_start=gel.mu0, load_end=gel.mu0 + 1.5 * dmu, step=dmu / 8, max_step=dmu / 4,
        bisection_tol=1e-4 * dmu,
    )
    path = Continuation(solid, minimiser, settings, length_scale=THICKNESS)
    assert path.run().converged
    yield gel, solid, path, mu_c
    path.destroy()
    minimiser.destroy()


def test_critical_mu_matches_euler(buckled_strip):
    gel, _, path, mu_c = buckled_strip
    assert len(path.critical_points) == 1
    point = path.critical_points[0]
    assert point.kind == "bifurcation" and point.multiplicity == 1
    assert (point.load_c - gel.mu0) / (mu_c - gel.mu0) == pytest.approx(1.0, abs=0.05)


def test_branch_switch_lands_on_stable_buckled_state(buckled_strip):
    gel, solid, path, mu_c = buckled_strip
    assert path.critical_points[0].switched
    mu_c_found = path.critical_points[0].load_c
    # The switch starts at the offset past mu_c, whatever the length of the crossing step.
    switch = next(r for r in path.records if r.kind == "switch")
    settings = path.settings
    assert switch.load == pytest.approx(
        mu_c_found + settings.switch_offset * (mu_c_found - settings.load_start), abs=1e-12)
    after = [r for r in path.records if r.load > mu_c_found and r.kind != "bisection"]
    assert after and all(r.negative_eigenvalues == 0 for r in after)
    # Post-buckling of an inextensible clamped column, w = A/2 (1 − cos 2πx/L): the swelling
    # beyond ε_c is taken up by the arc length, (1/L)∫½w'² dx = (πA/2L)² = ε_s − ε_c.
    lam0 = gel.reference_stretch
    eps_s = free_swelling_stretch(path.records[-1].load, gel.Nv, gel.chi) / lam0 - 1.0
    eps_c = free_swelling_stretch(mu_c, gel.Nv, gel.chi) / lam0 - 1.0
    expected = 2 * LENGTH / np.pi * np.sqrt(eps_s - eps_c)
    uz = solid.u.x.array[2::3]
    deflection = solid.mesh.comm.allreduce(np.max(np.abs(uz)), op=MPI.MAX)
    assert deflection == pytest.approx(expected, rel=0.05)  # measured: 0.1668 vs 0.1639 mm


def test_the_same_check_as_a_scene_file(buckled_strip, shared_tmp):
    """scenes/euler-strip.toml: the gmsh strip, clamped on its named sides x_min, x_max."""
    import json

    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    gel, _, path, mu_c = buckled_strip
    out = shared_tmp("euler") / "euler-strip"
    assert run_scene(load_scene("euler-strip"), out, progress=False)["state"] == "complete"
    point = json.loads((out / "critical.json").read_text())[0]
    assert point["kind"] == "bifurcation" and point["switched"]
    assert (point["mu_c"] - gel.mu0) / (mu_c - gel.mu0) == pytest.approx(1.0, abs=0.05)
    # Same mesh as the box of the fixture: the same threshold to the bisection tolerance.
    assert point["mu_c"] == pytest.approx(path.critical_points[0].load_c, abs=2e-8)


def test_a_switch_that_finds_no_stable_state_fails_at_the_last_stable_one(shared_tmp):
    """Never silently unstable: with one descent iteration per switching start and no jump,
    the switch past the bifurcation cannot reach a stable state, so the run stops there,
    ``failed``, with the reason and the last stable mu, every row written stable."""
    import csv
    import json

    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    scene = load_scene("euler-strip", [("loading.switch_iterations", 1),
                                       ("loading.max_switch_attempts", 1),
                                       ("loading.jump", False)])
    out = shared_tmp("euler-fail") / "euler-strip"
    status = run_scene(scene, out, progress=False)
    assert status["state"] == "failed"
    assert "no stable state found past the bifurcation" in status["reason"]
    with open(out / "path.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows and all(int(r["negative_eigenvalues"]) == 0 for r in rows)
    assert rows[-1]["kind"] == "bisection"
    assert status["last_converged_mu"] == pytest.approx(float(rows[-1]["mu"]), abs=1e-9)
    assert f"last stable state at mu = {status['last_converged_mu']:.8g}" in status["reason"]
    critical = json.loads((out / "critical.json").read_text())
    assert len(critical) == 1 and not critical[0]["switched"]
