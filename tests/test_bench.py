"""benchmarks/bench.py (`make bench`): its case file's checks, its options' refusals and the
Pareto front of its report (no FEniCSx: the cases are not run)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import bench  # noqa: E402


def test_the_committed_cases_load_and_every_baseline_names_a_case():
    cases = bench.load_cases()
    names = {c.name for c in cases}
    assert {c.study for c in cases} == set(bench.STUDIES)
    assert all(c.baseline_of in names for c in cases if c.baseline_of)


@pytest.mark.parametrize(("text", "message"), [
    ('[[case]]\nname = "a"\nstudy = "square"\nsize_mm = 1.0\n', "case a: unknown key(s) size_mm"),
    ('[[case]]\nname = "a"\nstudy = "cube"\n', "study must be one of square, airplane, strip"),
    ('[[case]]\nname = "a"\nstudy = "strip"\n[[case]]\nname = "a"\nstudy = "strip"\n',
     "case names used twice: a"),
])
def test_a_bad_case_file_names_the_file_the_case_and_the_key(tmp_path, text, message):
    path = tmp_path / "bench.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=re.escape(message)) as err:
        bench.load_cases(path)
    assert str(path) in str(err.value)


def test_an_unknown_case_is_refused_with_exit_status_2_and_nothing_run():
    done = subprocess.run([sys.executable, str(BENCHMARKS / "bench.py"), "run", "--case",
                           "no-such-case"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "no case no-such-case; cases: " in done.stderr
    assert "bench: no-such-case" not in done.stdout


def test_the_pareto_front_is_the_cases_nothing_beats_in_both_time_and_error():
    rows = [bench.Row({"case": name, "wall_s": wall}, error, "")
            for name, wall, error in [("fast-rough", 1, 0.1), ("slow-fine", 10, 0.01),
                                      ("slow-rough", 10, 0.1), ("fast-fine", 2, 0.01)]]
    assert bench.pareto(rows) == {"fast-rough", "fast-fine"}
