"""Every scene at CI size gives the same results on one rank and on several (issue 14 §5).

Each CI scene (scenes/*-ci.toml and square-plate) runs as a user runs it, `hydrofold run
NAME`, through the session's :func:`~tests.conftest.scene_run`: serially in the serial half
of `make test-slow` (the runs the machine and square tests read too, some made by `make
test` before it), on two ranks in its MPI half, which compares its run with the serial one
(kept under $HYDROFOLD_TEST_RUNS between the halves; without it, run here on rank 0 alone).
The same states and kinds, the same critical points to 1e-9 in μ, every value of path.csv
and folds.csv within 1e-5 of the largest value of its unit
(:func:`hydrofold.io.compare.compare_results`; the largest seen, 3e-6, is the butterfly's
lowest eigenvalue: benchmarks/RESULTS.md), and the same files, each written once.
"""

import json
from pathlib import Path

import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi, pytest.mark.slow]

SCENES = Path(__file__).resolve().parents[1] / "scenes"
CI_SCENES = sorted([p.stem for p in SCENES.glob("*-ci.toml")] + ["square-plate"])
#: Parallel against serial: the same equilibria, solved to Newton's rtol 1e-10, on another
#: partition (round-off), as written (8 to 12 significant digits).
RTOL, LOAD_TOL = 1e-5, 1e-9


#: The xdist group (tests/conftest.py) of the tests that read a scene's plain serial run,
#: so that one worker makes the run and reads it, and no worker waits for another's; a
#: scene no other test runs as it is gets a group of its own. (Only the serial half's
#: wall time depends on this.)
READERS = {
    **dict.fromkeys(["airplane-ci", "butterfly-ci", "flower-gel-ci", "hole-row-straight-ci",
                     "hole-row-bent-ci", "corner-holes-1-ci", "corner-holes-2-opposite-ci",
                     "corner-holes-3-ci"], "test_machines"),
    **dict.fromkeys(["propeller-ci", "propeller-left-ci"], "machines-propellers"),
    "square-fold-ci": "test_square_fold", "square-ci": "test_square_threshold",
    "square-beam-ci": "test_beams", "square-plate": "test_plate",
    "mansfield-disc-ci": "test_mansfield",
}


def _params():
    return [pytest.param(name, marks=pytest.mark.xdist_group(
        READERS.get(name, f"scene-run-{name}"))) for name in CI_SCENES]


@pytest.mark.parametrize("name", _params())
def test_a_ci_scene_gives_the_same_results_on_one_rank_and_on_several(name, scene_run):
    from mpi4py import MPI

    from hydrofold.io.compare import compare_results

    out = scene_run(name)
    if MPI.COMM_WORLD.size == 1:  # the serial run the MPI half compares with
        assert json.loads((out / "status.json").read_text())["state"] == "complete"
        return
    difference = compare_results(scene_run(name, ranks=1), out)
    assert difference.states == ("complete", "complete")
    assert not difference.problems(RTOL, LOAD_TOL), difference.problems(RTOL, LOAD_TOL)
