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


def _start(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "hydrofold", "run", "square-ci", "--quiet",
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
    second = subprocess.run([sys.executable, "-m", "hydrofold", "run", "square-ci", "--out",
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
    again = subprocess.run([sys.executable, "-m", "hydrofold", "run", "square-ci", "--quiet",
                            "--out", str(out), "--set", "loading.mu_end=-0.0102"],
                           cwd=REPOSITORY, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "was left by a run that was killed" in again.stderr
    assert _rows(tmp_path / "square.interrupted" / "path.csv") == kept
    assert json.loads((out / "status.json").read_text())["state"] == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["square", "square.interrupted"]
