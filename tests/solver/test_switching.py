"""The switching pushes of a chosen branch sign (petsc4py only)."""

import numpy as np
import pytest
from mpi4py import MPI
from petsc4py import PETSc

from hydrofold.solver.switching import mode_sum_signed

pytestmark = pytest.mark.dolfinx


def vec(values) -> PETSc.Vec:
    return PETSc.Vec().createWithArray(np.asarray(values, dtype=PETSc.ScalarType),
                                       comm=MPI.COMM_SELF)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_first_push_moves_the_chosen_dof_in_the_chosen_direction(sign):
    modes = [vec([0.2, -1.0, 0.5]), vec([0.1, 0.3, 0.0])]  # sum: 0.3, -0.7, 0.5
    pushes = mode_sum_signed(modes, 2, sign, MPI.COMM_SELF)
    assert np.sign(pushes[0].array[2]) == sign
    np.testing.assert_allclose(pushes[0].array, sign * np.array([0.3, -0.7, 0.5]))
    np.testing.assert_allclose(pushes[1].array, -pushes[0].array)


def test_a_mode_that_leaves_the_dof_still_keeps_the_default_order():
    pushes = mode_sum_signed([vec([1.0, -1e-9, 0.5])], 1, 1.0, MPI.COMM_SELF)
    np.testing.assert_allclose(pushes[0].array, [1.0, -1e-9, 0.5])
    pushes = mode_sum_signed([vec([1.0, -1e-9, 0.5])], None, 1.0, MPI.COMM_SELF)  # not owned
    np.testing.assert_allclose(pushes[0].array, [1.0, -1e-9, 0.5])
