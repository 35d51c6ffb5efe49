"""The one-line run summary, from the files a run writes (no FEniCSx)."""

import json

from hydrofold.io.summary import run_summary

PATH = """step,kind,mu,dmu,newton_iterations,energy_mJ,negative_eigenvalues,\
lowest_eigenvalue_MPa_per_mm2,energy_before_mJ
0,step,-0.01,0,0,-30.9,0,2.1e-07,
1,step,-0.0102,-0.0002,6,-30.8,0,2.2e-07,
2,switch,-0.0105,-0.0003,20,-30.7,0,1.0e-08,-30.6
"""
FOLDS = """step,kind,mu,fold,angle_deg,hinge_angle_deg,hinge_offset_mm
0,step,-0.01,diagonal,0.0,nan,nan
0,step,-0.01,antidiagonal,0.0,nan,nan
2,switch,-0.0105,diagonal,-12.34,44.0,0.01
2,switch,-0.0105,antidiagonal,1.5,nan,nan
"""


def write_run(folder, state="complete", path=PATH, folds=FOLDS, reason=None):
    folder.mkdir()
    status = {"scene": "demo", "state": state} | ({"reason": reason} if reason else {})
    (folder / "status.json").write_text(json.dumps(status))
    (folder / "path.csv").write_text(path)
    (folder / "folds.csv").write_text(folds)
    (folder / "critical.json").write_text(json.dumps(
        [{"mu_c": -0.01040731, "kind": "bifurcation", "multiplicity": 1}]))
    (folder / "run.json").write_text(json.dumps({"size": {"wall_seconds": 127.4}}))
    return folder


def test_summary_names_the_path_critical_points_final_folds_and_time(tmp_path):
    line = run_summary(write_run(tmp_path / "run"))
    assert line == ("demo complete: mu -0.01 → -0.0105, 3 states, all stable; "
                    "critical mu = -0.01040731 (bifurcation); "
                    "folds at the end: diagonal -12.3°, antidiagonal +1.5°; 127 s")


def test_summary_says_when_states_are_unstable_or_unchecked_and_why_a_run_failed(tmp_path):
    unstable = PATH.replace("-30.7,0,", "-30.7,1,")
    line = run_summary(write_run(tmp_path / "a", "failed", unstable, reason="no equilibrium"))
    assert "3 states, 1 unstable" in line and line.endswith("reason: no equilibrium")
    unchecked = PATH.replace("2.1e-07", "nan").replace("2.2e-07", "nan").replace("1.0e-08", "nan")
    assert "stability not checked" in run_summary(write_run(tmp_path / "b", path=unchecked))
    assert "folds" not in run_summary(write_run(tmp_path / "c", folds=""))


def test_a_critical_point_known_only_by_its_bracket_is_given_as_the_bracket(tmp_path):
    """A step as large as min_step fails and a jump passes the point: the run knows it lies
    between the two loads, and says so (its mu_c is the bracket's end, not an estimate)."""
    folder = write_run(tmp_path / "run")
    (folder / "critical.json").write_text(json.dumps(
        [{"mu_c": -0.01, "bracket": [-0.01, -0.03], "kind": "bifurcation", "multiplicity": 1},
         {"mu_c": -0.0104, "bracket": [-0.0103999, -0.0104001], "kind": "bifurcation"}]))
    assert ("critical mu = between -0.01 and -0.03 (bifurcation), -0.0104 (bifurcation)"
            in run_summary(folder))
