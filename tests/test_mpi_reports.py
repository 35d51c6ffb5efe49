"""The test harness under mpirun (tests/conftest.py): a failure on a rank other than 0, the
one that reports, fails the test on every rank and rank 0 reports it; the ranks then go on
with the same tests."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.dolfinx  # mpi4py, mpirun

CONFTEST = Path(__file__).with_name("conftest.py")

#: Tests that fail on rank 1 only: in the call, in a fixture's setup; then one that passes
#: only if the ranks still meet (a collective in each).
RANK_ONE_FAILS = '''
import pytest
from mpi4py import MPI

RANK = MPI.COMM_WORLD.rank


def test_fails_on_rank_one_in_its_call():
    MPI.COMM_WORLD.barrier()
    assert RANK == 0, "rank one's own failure"


@pytest.fixture
def fails_on_rank_one():
    MPI.COMM_WORLD.barrier()
    if RANK == 1:
        raise RuntimeError("rank one's fixture failed")


def test_with_a_fixture_that_fails_on_rank_one(fails_on_rank_one):
    MPI.COMM_WORLD.barrier()  # not reached: rank 1 failed in setup


def test_the_ranks_still_meet():
    assert MPI.COMM_WORLD.allreduce(1) == 2
'''


def test_a_failure_on_rank_one_alone_fails_the_test_and_is_reported_by_rank_zero(tmp_path,
                                                                                  mpirun):
    shutil.copy(CONFTEST, tmp_path / "conftest.py")
    (tmp_path / "test_ranks.py").write_text(RANK_ONE_FAILS)
    run = subprocess.run([mpirun, "-n", "2", "--bind-to", "none", sys.executable, "-m",
                          "pytest", "-p", "no:cacheprovider", "--color=no", "-rfE",
                          "test_ranks.py"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=300)
    out = run.stdout
    assert run.returncode == 1, out + run.stderr
    assert "1 failed, 1 passed, 1 error" in out, out  # a failed setup is an error
    assert "failed on rank 1 of 2 (call)" in out and "rank one's own failure" in out, out
    assert "failed on rank 1 of 2 (setup)" in out and "rank one's fixture failed" in out, out
    assert "rank 1: test_ranks.py::test_fails_on_rank_one_in_its_call failed" in run.stderr
