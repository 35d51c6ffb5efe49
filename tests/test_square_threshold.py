"""The buckling threshold of the square bilayer with rims (first paper, FIG. 2).

Two independent measurements on the CI mesh (scenes/square-ci.toml: 0.5 mm grid, one Q2
hexahedron per layer, 25k dofs):
* the inertia of the tangent changes at mu_c (bisected to 1e-6) on the symmetric path;
* with a tiny symmetry-breaking corner force and no stability checks
  (scenes/square-imperfect.toml) the corner displacement rises steepest at mu_c.
Both run serially and under mpirun -n 2 and must give the same mu_c.
"""

import csv
import json

import numpy as np
import pytest

from hydrofold.run import run_scene
from hydrofold.scene import load_scene

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]

#: Converged threshold from the refinement study (benchmarks/square_refinement.py, numbers
#: in benchmarks/RESULTS.md): mu_c = -0.0104023 / -0.0103858 / -0.0103833 on 0.5 / 0.25 /
#: 0.125 mm grids (observed order 2.7), Richardson-extrapolated to -0.0103828.
MU_C_CONVERGED = -0.0103828
#: Stated tolerance of the CI mesh against it: its measured error is 1.95e-5 (5% of
#: mu_c − mu0); 2.5e-5 adds the bisection tolerance and the extrapolation's uncertainty.
MU_C_TOLERANCE = 2.5e-5
#: mu_c of the CI scene as run serially on 2026-12-13 (bisection bracket 7.8e-7 wide): the
#: serial and the 2-rank run must both reproduce it within the bisection tolerance.
MU_C_CI = -0.010401953
MU_C_CI_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def ci_run(scene_run):
    out = scene_run("square-ci")
    return json.loads((out / "status.json").read_text()), out


def test_inertia_finds_a_bifurcation_at_the_converged_threshold(ci_run):
    status, out = ci_run
    assert status["state"] == "complete"
    critical = json.loads((out / "critical.json").read_text())
    first = critical[0]
    assert first["found_by"] == "inertia change" and first["kind"] == "bifurcation"
    assert abs(first["bracket"][0] - first["bracket"][1]) <= 1e-6 + 1e-12
    assert abs(first["mu_c"] - MU_C_CONVERGED) <= MU_C_TOLERANCE
    assert abs(first["mu_c"] - MU_C_CI) <= MU_C_CI_TOLERANCE  # same serially and on 2 ranks
    # After the switch the path is stable again and has left the symmetric shape.
    with open(out / "path.csv") as f:
        last = list(csv.DictReader(f))[-1]
    assert last["kind"] in ("switch", "step") and int(last["negative_eigenvalues"]) == 0
    assert first["switched"]


@pytest.mark.slow
def test_steep_rise_of_the_imperfect_path_agrees(ci_run, shared_tmp):
    _, out_ci = ci_run
    mu_c = json.loads((out_ci / "critical.json").read_text())[0]["mu_c"]
    out = shared_tmp("square-imperfect") / "square-imperfect"
    status = run_scene(load_scene("square-imperfect"), out, progress=False)
    assert status["state"] == "complete"
    data = np.genfromtxt(out / "path.csv", delimiter=",", names=True, dtype=None,
                         encoding="utf-8")
    mu, uz = data["mu"], data["corner_uz_mm"]
    slope = np.abs(np.diff(uz) / np.diff(mu))
    k = int(np.argmax(slope))
    # The steepest segment is far steeper than the pre-buckling trend, and mu_c lies in the
    # steep rise: in a segment (±1e-6) at least half as steep as the steepest. (Which of the
    # small steps next to mu_c is the very steepest depends on where the step halvings fell:
    # on 2026-12-17 the one from -0.010400 to -0.010403125, holding mu_c, had 95 % of the
    # slope of the next; the imperfection moves the steepest point a little past mu_c.)
    assert slope[k] > 3 * np.median(slope[:k])
    holding = [i for i in range(len(slope))
               if min(mu[i], mu[i + 1]) - 1e-6 <= mu_c <= max(mu[i], mu[i + 1]) + 1e-6]
    assert holding and max(slope[i] for i in holding) >= 0.5 * slope[k]
