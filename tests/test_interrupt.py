"""Runs that are stopped, killed or doubled keep their converged states (``hydrofold run`` in
subprocesses, signalled while they run)."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.dolfinx

REPOSITORY = Path(__file__).resolve().parent.parent
#: The rimmed square on the plate model, past its bifurcation and branch switch: the solid's
#: square-ci follows the same driver and checkpoint in five times the time
#: (tests/test_checkpoint.py reads the solid's vector space back as the plate's mixed one).
SCENE = "square-plate"


def _start(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "hydrofold", "run", SCENE, "--quiet",
                             "--out", str(out), *extra], cwd=REPOSITORY,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _rows(path: Path) -> list[dict]:
    try:
        with path.open() as f:
            return list(csv.DictReader(f))
    except FileNotFoundError:
        return []


def _wait_for_states(run: subprocess.Popen, partial: Path, count: int) -> None:
    """Until the running ``run`` has written ``count`` converged states."""
    deadline = time.monotonic() + 300
    while len(_rows(partial / "path.csv")) < count:
        assert run.poll() is None, run.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.2)


def test_sigterm_stops_at_a_converged_state_and_a_second_run_is_refused(tmp_path):
    out = tmp_path / "square"
    first = _start(out)
    _wait_for_states(first, tmp_path / "square.partial", 2)
    second = subprocess.run([sys.executable, "-m", "hydrofold", "run", SCENE, "--out",
                             str(out)], cwd=REPOSITORY, capture_output=True, text=True)
    assert second.returncode == 2
    assert second.stderr.count("\n") == 1
    assert f"{out}: run of process {first.pid}" in second.stderr and "--out" in second.stderr
    first.send_signal(signal.SIGTERM)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 143, err
    assert "interrupted (SIGTERM)" in err and str(out) in err
    status = json.loads((out / "status.json").read_text())
    rows = _rows(out / "path.csv")
    assert status["state"] == "interrupted" and len(rows) >= 2
    assert float(rows[-1]["mu"]) == pytest.approx(status["last_converged_mu"], abs=1e-12)
    assert f"after {len(rows)} converged states" in status["reason"]
    assert (out / "tracked.png").exists() and (out / "run.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["square"]  # no .partial, no .lock


def test_a_killed_runs_states_are_kept_by_the_next_run(tmp_path):
    out = tmp_path / "square"
    killed = _start(out)
    _wait_for_states(killed, tmp_path / "square.partial", 2)
    os.kill(killed.pid, signal.SIGKILL)
    killed.communicate()
    kept = _rows(tmp_path / "square.partial" / "path.csv")
    assert len(kept) >= 2
    again = subprocess.run([sys.executable, "-m", "hydrofold", "run", SCENE, "--quiet",
                            "--out", str(out), "--set", "loading.mu_end=-0.0102"],
                           cwd=REPOSITORY, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "was left by a run that was killed" in again.stderr
    assert _rows(tmp_path / "square.interrupted" / "path.csv") == kept
    assert json.loads((out / "status.json").read_text())["state"] == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["square", "square.interrupted"]


# -- resume ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> Path:
    """square-plate run to its end (past its bifurcation and branch switch) without a stop."""
    out = tmp_path_factory.mktemp("full") / "square"
    done = subprocess.run([sys.executable, "-m", "hydrofold", "run", SCENE, "--quiet",
                           "--out", str(out)], cwd=REPOSITORY, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


def _assert_same_path(resumed: Path, full: Path) -> None:
    """The same rows (kinds, loads, iterations, energies, tracked displacements) and
    critical points, to solver tolerance, and no checkpoint left behind."""
    a, b = _rows(resumed / "path.csv"), _rows(full / "path.csv")
    assert [(r["step"], r["kind"], r["newton_iterations"]) for r in a] == [
        (r["step"], r["kind"], r["newton_iterations"]) for r in b]
    for x, y in zip(a, b):
        assert float(x["mu"]) == pytest.approx(float(y["mu"]), abs=1e-10)
        for key in x:
            if key.endswith(("_mJ", "_mm")) and (x[key] or y[key]):
                assert float(x[key]) == pytest.approx(float(y[key]), rel=1e-7, abs=1e-9), key
    ca, cb = (json.loads((f / "critical.json").read_text()) for f in (resumed, full))
    assert [(p["kind"], p["switched"]) for p in ca] == [(p["kind"], p["switched"]) for p in cb]
    for p, q in zip(ca, cb):
        assert p["mu_c"] == pytest.approx(q["mu_c"], abs=1e-10)
    assert json.loads((resumed / "status.json").read_text())["state"] == "complete"
    assert not (resumed / "checkpoint").exists()


def _resume(out: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hydrofold", "run", SCENE, "--quiet",
                           "--out", str(out), "--resume"], cwd=REPOSITORY,
                          capture_output=True, text=True)


@pytest.mark.slow
@pytest.mark.parametrize("when", ["random state", "in the switch"])
def test_a_killed_run_resumes_onto_the_uninterrupted_path(tmp_path, uninterrupted, when):
    """SIGKILL after a random number of converged states, or after the critical point's
    bracket was recorded and while the branch switch runs; --resume then gives the path of
    the run that was never stopped."""
    import random

    out, partial = tmp_path / "square", tmp_path / "square.partial"
    run = _start(out)
    if when == "random state":
        count = random.randint(2, 4)
        _wait_for_states(run, partial, count)
    else:
        deadline = time.monotonic() + 300
        while not any(r["kind"] == "bisection" for r in _rows(partial / "path.csv")):
            assert run.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        count = len(_rows(partial / "path.csv"))
    os.kill(run.pid, signal.SIGKILL)
    run.communicate()
    resumed = _resume(out)
    assert resumed.returncode == 0, (when, count, resumed.stderr)
    _assert_same_path(out, uninterrupted)


#: ``hydrofold`` whose process dies as by SIGKILL (no clean-up, no message) at the first
#: trial load of a critical point's bracket: a kill in the middle of the bisection, at a
#: moment a signal from outside could not be timed to.
_KILLED_IN_THE_BRACKET = """
import os, sys
from hydrofold.cli import main
from hydrofold.solver.continuation import Continuation
Continuation._trial_point = lambda self, *args: os._exit(137)
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_a_run_killed_inside_a_critical_points_bracket_resumes_onto_the_uninterrupted_path(
        tmp_path, uninterrupted):
    out = tmp_path / "square"
    killed = subprocess.run([sys.executable, "-c", _KILLED_IN_THE_BRACKET, "run", SCENE,
                             "--quiet", "--out", str(out)], cwd=REPOSITORY,
                            capture_output=True, text=True)
    assert killed.returncode == 137, killed.stderr
    partial = tmp_path / "square.partial"
    assert not any(r["kind"] == "bisection" for r in _rows(partial / "path.csv"))
    resumed = _resume(out)
    assert resumed.returncode == 0, resumed.stderr
    _assert_same_path(out, uninterrupted)


def test_an_interrupted_run_resumes_from_its_results_folder(tmp_path, uninterrupted):
    out = tmp_path / "square"
    run = _start(out)
    _wait_for_states(run, tmp_path / "square.partial", 2)
    run.send_signal(signal.SIGINT)
    run.communicate(timeout=300)
    assert run.returncode == 130
    assert (out / "checkpoint" / "cursor.json").exists()
    resumed = _resume(out)
    assert resumed.returncode == 0, resumed.stderr
    _assert_same_path(out, uninterrupted)


def test_resume_refuses_other_settings_and_nothing_to_resume(tmp_path):
    out = tmp_path / "square"
    none = _resume(out)
    assert none.returncode == 2 and "nothing to resume" in none.stderr
    run = _start(out)
    _wait_for_states(run, tmp_path / "square.partial", 2)
    run.send_signal(signal.SIGTERM)
    run.communicate(timeout=300)
    other = subprocess.run([sys.executable, "-m", "hydrofold", "run", SCENE, "--quiet",
                            "--out", str(out), "--resume", "--set", "loading.step=1e-4"],
                           cwd=REPOSITORY, capture_output=True, text=True)
    assert other.returncode == 2 and other.stderr.count("\n") == 1
    assert "written for other settings" in other.stderr
    # the refusal changed nothing: the interrupted run is still there to resume
    assert json.loads((out / "status.json").read_text())["state"] == "interrupted"
    assert (out / "checkpoint" / "cursor.json").exists()


def _under_mpi() -> bool:
    return any(int(os.environ.get(var, "1")) > 1 for var in ("OMPI_COMM_WORLD_SIZE",
                                                             "PMI_SIZE"))


#: square-plate on 2 ranks under mpirun.
_ON_TWO_RANKS = ["mpirun", "-n", "2", sys.executable, "-m", "hydrofold", "run", SCENE,
                 "--quiet"]


@pytest.fixture(scope="module")
def stopped_on_two_ranks(tmp_path_factory):
    """square-plate on 2 ranks stopped by SIGUSR1 to mpirun after two converged states: the
    results folder, mpirun's exit status and stderr."""
    if _under_mpi():
        pytest.skip("starts mpirun itself")
    out = tmp_path_factory.mktemp("usr1") / "square"
    run = subprocess.Popen([*_ON_TWO_RANKS, "--out", str(out)], cwd=REPOSITORY,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_states(run, out.with_name("square.partial"), 2)
    run.send_signal(signal.SIGUSR1)
    _, err = run.communicate(timeout=300)
    return out, run.returncode, err


@pytest.mark.slow
def test_sigusr1_to_mpirun_stops_every_rank_at_a_converged_state(stopped_on_two_ranks):
    """Under mpirun, SIGINT and SIGTERM kill the ranks at once (Open MPI's prterun); SIGUSR1,
    which it forwards, is the clean stop: both ranks stop at the same converged state, one
    message, exit 138, the states and the checkpoint kept."""
    out, returncode, err = stopped_on_two_ranks
    assert returncode == 138, err
    assert err.count("interrupted (SIGUSR1)") == 1 and str(out) in err
    status = json.loads((out / "status.json").read_text())
    rows = _rows(out / "path.csv")
    assert status["state"] == "interrupted" and len(rows) >= 2
    assert float(rows[-1]["mu"]) == pytest.approx(status["last_converged_mu"], abs=1e-12)
    assert (out / "checkpoint" / "cursor.json").exists()


@pytest.mark.slow
def test_a_run_stopped_on_two_ranks_resumes_on_two_ranks(stopped_on_two_ranks):
    """Two runs on 2 ranks do not always distribute the mesh alike (found 2026-12-24: the
    checkpoint then refused, "another distribution of the mesh"); it is stored in an order
    of its own (tests/test_checkpoint.py)."""
    out, returncode, _ = stopped_on_two_ranks
    assert returncode == 138
    resumed = subprocess.run([*_ON_TWO_RANKS, "--out", str(out), "--resume"], cwd=REPOSITORY,
                             capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads((out / "status.json").read_text())["state"] == "complete"
