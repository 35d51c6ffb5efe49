"""The step control of a load path (hydrofold.solver.settings.StepControl.next_step): easy
solves grow the step, hard ones shorten it (Ramm's rule), chord iterations never count as
hard; bad settings are refused."""

import math

import pytest

from hydrofold.solver.settings import BlendControl, StepControl

CONTROL = StepControl(step=1e-4, min_step=1e-6, max_step=1e-3, grow=1.5, easy_iterations=4,
                      hard_iterations=6)


def test_an_easy_solve_grows_the_step_up_to_max_step():
    assert CONTROL.next_step(2e-4, 4, 0, False) == pytest.approx(3e-4)
    assert CONTROL.next_step(8e-4, 3, 0, False) == 1e-3


def test_a_solve_between_easy_and_hard_keeps_the_step():
    assert CONTROL.next_step(2e-4, 5, 0, False) == 2e-4
    assert CONTROL.next_step(2e-4, 6, 0, False) == 2e-4


def test_a_hard_solve_shortens_the_step_by_ramms_rule_at_most_halved():
    assert CONTROL.next_step(2e-4, 9, 0, False) == pytest.approx(2e-4 * math.sqrt(4 / 9))
    assert CONTROL.next_step(2e-4, 25, 0, False) == pytest.approx(1e-4)
    assert CONTROL.next_step(1.5e-6, 25, 0, False) == 1e-6  # never below min_step


def test_a_chord_attempt_that_gave_up_does_not_count_as_newton_iterations():
    assert CONTROL.next_step(2e-4, 12 + 4, 12, False) == pytest.approx(3e-4)
    assert CONTROL.next_step(2e-4, 12 + 9, 12, False) < 2e-4


def test_chord_iterations_alone_are_never_hard():
    assert CONTROL.next_step(2e-4, 12, 12, True) == pytest.approx(3e-4)
    assert CONTROL.next_step(2e-4, 13, 13, True) == 2e-4


def test_only_failures_shorten_a_blend_step():
    assert BlendControl().next_step(0.25, 20, 0, False) == 0.25


def test_hard_iterations_below_easy_iterations_are_refused():
    with pytest.raises(ValueError, match="hard_iterations must be >= easy_iterations"):
        StepControl(easy_iterations=4, hard_iterations=3)
