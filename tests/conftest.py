"""Test set-up: under `mpirun -n N` only rank 0 reports, so the log reads like a serial run."""

import os
import sys

import pytest


def _mpi_rank() -> int:
    for var in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"):
        if var in os.environ:
            return int(os.environ[var])
    return 0


def pytest_configure(config):
    if _mpi_rank() > 0:
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process


@pytest.fixture(scope="module")
def shared_tmp(tmp_path_factory):
    """A fresh directory that is the same on every MPI rank (rank 0 creates it)."""
    from mpi4py import MPI

    def make(name: str):
        path = tmp_path_factory.mktemp(name) if MPI.COMM_WORLD.rank == 0 else None
        return MPI.COMM_WORLD.bcast(path, root=0)

    return make
