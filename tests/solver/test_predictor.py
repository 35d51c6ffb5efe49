"""The bent predictions of a load path (Continuation._bent_prediction): the polynomial with
the tangent's value and slope at the last state that passes through the earlier states
reproduces a quadratic path from one earlier state and a cubic one from two, exactly."""

import numpy as np
import pytest

PETSc = pytest.importorskip("petsc4py.PETSc")

from hydrofold.solver.continuation import Continuation  # noqa: E402

LOAD = -0.012  # the last state's load


def _vector(values) -> PETSc.Vec:
    return PETSc.Vec().createWithArray(np.asarray(values, dtype=float), comm=PETSc.COMM_SELF)


def _path(load: float, coefficients: np.ndarray) -> np.ndarray:
    """u(load) = Σ_k c_k (load − LOAD)^k, per component (rows of ``coefficients``)."""
    delta = load - LOAD
    return coefficients @ np.array([delta**k for k in range(coefficients.shape[1])])


def _predict(coefficients: np.ndarray, earlier_loads: list[float], load: float) -> np.ndarray:
    start = _vector(_path(LOAD, coefficients))
    direction = _vector(coefficients[:, 1])  # du/dload at LOAD
    delta = load - LOAD
    straight = start.copy()
    straight.axpy(delta, direction)
    earlier = [(b, _vector(_path(b, coefficients))) for b in earlier_loads]
    bent = Continuation._bent_prediction(straight, start, direction, LOAD, delta, earlier)
    return bent.getArray().copy()


def test_one_earlier_state_gives_a_quadratic_path_exactly():
    coefficients = np.array([[0.3, 2.0, -40.0], [-1.0, 0.5, 900.0]])
    load = LOAD - 3e-4
    predicted = _predict(coefficients, [LOAD + 2e-4], load)
    assert predicted == pytest.approx(_path(load, coefficients), rel=1e-12, abs=1e-14)


def test_two_earlier_states_give_a_cubic_path_exactly():
    coefficients = np.array([[0.3, 2.0, -40.0, 5e4], [-1.0, 0.5, 900.0, -2e5]])
    load = LOAD - 5e-4
    predicted = _predict(coefficients, [LOAD + 1e-4, LOAD + 3e-4], load)
    assert predicted == pytest.approx(_path(load, coefficients), rel=1e-12, abs=1e-14)


def test_a_quadratic_bend_misses_a_cubic_path():
    coefficients = np.array([[0.3, 2.0, -40.0, 5e4]])
    load = LOAD - 5e-4
    predicted = _predict(coefficients, [LOAD + 1e-4], load)
    assert abs(predicted[0] - _path(load, coefficients)[0]) > 1e-6
