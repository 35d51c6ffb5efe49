"""The solver-work tally of hydrofold.timing: phases charge what is counted inside them."""

from hydrofold.timing import Timings


def test_work_goes_to_the_phase_named_when_its_block_ends():
    timings = Timings()
    with timings.phase("steps"):
        timings.count("newton_iterations", 5)
        timings.count("factorisations", 6)
    with timings.phase("steps") as phase:
        timings.count("newton_iterations", 25)
        phase.name = "failed steps"
    timings.count("factorisations")
    work = timings.work_dict()
    assert work["steps"]["newton_iterations"] == 5
    assert work["steps"]["factorisations"] == 6
    assert work["failed steps"]["newton_iterations"] == 25
    assert work["other"] == {"factorisations": 1}


def test_a_nested_phase_counts_for_itself_only():
    timings = Timings()
    with timings.phase("critical points"):
        timings.count("newton_iterations", 3)
        with timings.phase("switches"):
            timings.count("descent_steps", 20)
        timings.count("factorisations", 2)
    work = timings.work_dict()
    assert work["critical points"] == {"factorisations": 2, "newton_iterations": 3,
                                       "seconds": work["critical points"]["seconds"]}
    assert work["switches"]["descent_steps"] == 20
    assert "descent_steps" not in work["critical points"]
    assert work["critical points"]["seconds"] >= 0 and work["switches"]["seconds"] >= 0


def test_reset_forgets_everything():
    timings = Timings()
    with timings.measure("mesh"), timings.phase("steps"):
        timings.count("newton_iterations", 1)
    timings.reset()
    assert timings.as_dict() == {} and timings.work_dict() == {}
