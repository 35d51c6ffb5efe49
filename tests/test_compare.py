"""hydrofold.io.compare: two results folders of one scene side by side."""

import json
import shutil

from hydrofold.io.compare import compare_results

PATH = """step,kind,mu,newton_iterations,energy_mJ,corner_uz_mm,corner_ux_mm
0,step,-0.01,0,-42.5,0.25,1e-14
1,bisection,-0.0104,5,-42.6,0.5,-2e-14
2,switch,-0.0105,7,-42.7,1.5,3e-14
"""


def _folder(path, path_csv=PATH, critical=(-0.0104,)):
    path.mkdir()
    (path / "path.csv").write_text(path_csv)
    (path / "status.json").write_text(json.dumps({"state": "complete"}))
    (path / "critical.json").write_text(json.dumps(
        [{"kind": "bifurcation", "mu_c": mu} for mu in critical]))
    (path / "mode_1_0.bp").mkdir()
    (path / "mode_1_0.bp" / "data.0").write_text("x")
    return path


def test_the_same_results_have_no_problems_whatever_round_off_and_iterations(tmp_path):
    a = _folder(tmp_path / "a")
    b = _folder(tmp_path / "b", PATH.replace("1e-14", "-3e-14").replace(",5,", ",6,")
                .replace("0.5,", "0.500000001,"))
    (b / "mode_1_0.bp" / "data.1").write_text("y")  # ADIOS2's inside of a .bp folder
    difference = compare_results(a, b)
    assert difference.problems() == []
    assert difference.tables["path.csv"].other_iterations == 1
    assert difference.files[0] == ["critical.json", "mode_1_0.bp", "path.csv", "status.json"]


def test_each_kind_of_difference_is_named(tmp_path):
    a = _folder(tmp_path / "a")
    cases = {
        "corner_uz_mm differs": dict(path_csv=PATH.replace("1.5,", "1.5001,")),
        "other kinds": dict(path_csv=PATH.replace("switch", "jump")),
        "rows 3 / 2": dict(path_csv=PATH.rsplit("2,switch", 1)[0]),
        "critical loads": dict(critical=(-0.010401,)),
        "critical points": dict(critical=()),
    }
    for i, (words, options) in enumerate(cases.items()):
        b = _folder(tmp_path / f"b{i}", **options)
        problems = compare_results(a, b).problems()
        assert len(problems) == 1 and words in problems[0], (words, problems)
    extra = tmp_path / "extra"
    shutil.copytree(a, extra)
    (extra / "run.json.1").write_text("{}")  # a file written once per rank
    assert compare_results(a, extra).problems() == [
        "files only in the first [], only in the second ['run.json.1']"]
    (extra / "status.json").write_text(json.dumps({"state": "failed"}))
    assert "states complete / failed" in compare_results(a, extra).problems()
