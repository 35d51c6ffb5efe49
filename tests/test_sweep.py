"""hydrofold sweep: settings, shards, resuming (the runs are euler-strip variants, 14 s each)."""

import csv
import json
import os
import subprocess
import sys

import pytest

from hydrofold.config import ConfigError
from hydrofold.overrides import parse_setting
from hydrofold.sweep import check_points, fold_summary, parse_shard, sweep_points, write_summary


def test_settings_parse_as_toml_scalars():
    assert parse_setting("loading.mu_end=-0.02") == ("loading.mu_end", [-0.02])
    assert parse_setting("a.b=1,2.5,true,film", multiple=True) == ("a.b", [1, 2.5, True, "film"])
    # a value of several may be a list (commas inside brackets or quotes do not split)
    assert parse_setting('m.s=["x=0", "y=x"],["x=0"],"a,b"', multiple=True) == (
        "m.s", [["x=0", "y=x"], ["x=0"], "a,b"])
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        parse_setting("loading.mu_end")


def test_points_are_every_combination_first_key_slowest():
    points = sweep_points([("a", [1, 2]), ("b", ["x", "y", "z"])])
    assert [p.settings for p in points][:4] == [(("a", 1), ("b", "x")), (("a", 1), ("b", "y")),
                                               (("a", 1), ("b", "z")), (("a", 2), ("b", "x"))]
    assert points[-1].arguments() == ["--set", "a=2", "--set", 'b="z"']
    with pytest.raises(ConfigError, match="given twice"):
        sweep_points([("a", [1]), ("a", [2])])


def test_zipped_points_take_the_values_in_step():
    points = sweep_points([("gel", [0.05, 0.1, 0.15]), ("film", [0.15, 0.1, 0.05])],
                          zipped=True)
    assert [p.settings for p in points] == [(("gel", 0.05), ("film", 0.15)),
                                            (("gel", 0.1), ("film", 0.1)),
                                            (("gel", 0.15), ("film", 0.05))]
    fixed = sweep_points([("a", [1, 2]), ("b", [7])], zipped=True)
    assert [p.settings for p in fixed] == [(("a", 1), ("b", 7)), (("a", 2), ("b", 7))]
    with pytest.raises(ConfigError, match="--zip: every --set needs as many values"):
        sweep_points([("a", [1, 2]), ("b", [1, 2, 3])], zipped=True)


def test_shards():
    assert parse_shard(None) == (0, 1) and parse_shard("2/8") == (1, 8)
    for bad in ("0/4", "5/4", "two/4"):
        with pytest.raises(ConfigError, match="--shard"):
            parse_shard(bad)


@pytest.mark.parametrize("setting, message", [
    ("geometry.outline.widht=8.0", r"euler-strip\.toml\.outline: unknown key widht"),
    ("geometry.outline.width=wide", r"euler-strip\.toml\.outline\.width: expected a number"),
    ("geometry.layers.film.thickness=0.1", r"layers has no element 'film'; elements are gel"),
    ("loading.mu_end=true", r"euler-strip\.toml\.loading\.mu_end: expected a number"),
])
def test_a_bad_variant_stops_the_sweep_before_it_runs(setting, message):
    with pytest.raises(ConfigError, match=message):
        check_points("euler-strip", sweep_points([parse_setting(setting, multiple=True)]))


def test_a_track_column_the_path_would_not_have_is_refused():
    points = sweep_points([("geometry.outline.width", [10.0])])
    assert check_points("euler-strip", points, ["middle_uz_mm", "middle_ux_mm"])
    with pytest.raises(ConfigError, match=r"--track corner_uz_mm: not a path.csv column of "
                                          r"euler-strip; one of .*middle_uz_mm"):
        check_points("euler-strip", points, ["corner_uz_mm"])


def test_the_fold_selected_is_the_largest_at_the_end():
    rows = [{"mu": mu, "fold": fold, "angle_deg": angle} for mu, fold, angle in [
        ("-0.01", "diagonal", "0.0"), ("-0.01", "antidiagonal", "0.0"),
        ("-0.02", "diagonal", "-10.0"), ("-0.02", "antidiagonal", "4.0"),
        ("-0.03", "diagonal", "-20.0"), ("-0.03", "antidiagonal", "30.0")]]
    summary = fold_summary(rows, "mu", [-0.015])
    assert summary["selected_fold"] == "antidiagonal"
    assert summary["diagonal_angle_deg_end"] == -20.0
    assert summary["antidiagonal_angle_deg_at_-0.015"] == pytest.approx(2.0)
    assert fold_summary([], "mu", []) == {}


def test_the_plot_takes_list_values(tmp_path):
    """A list-valued key (e.g. mesh.symmetry) once broke the plot and with it the sweep."""
    from hydrofold.sweep import _plot

    rows = [{"a": a, "b": ["x=0"], "first_mu_c": -0.0104 - 1e-5 * a} for a in (1, 2)]
    _plot(tmp_path / "sweep.png", rows, ["a", "b"], ["a", "b", "first_mu_c"])
    assert (tmp_path / "sweep.png").stat().st_size > 0


def test_list_values_in_sweep_csv_read_as_the_set_option_gave_them(tmp_path):
    """A list-valued setting is written as TOML/JSON (``[0.0, 0.0, -1e-09]``), the form
    ``--set`` takes it in, not as Python's repr."""
    points = sweep_points([("imperfection.force", [[0.0, 0.0, -1e-9]]), ("model.kind",
                                                                         ["plate"])])
    folder = tmp_path / "points" / points[0].folder_name
    folder.mkdir(parents=True)
    (folder / "status.json").write_text(json.dumps({"state": "complete"}))
    (folder / "path.csv").write_text("step,kind,mu,corner_uz_mm\n0,step,-0.01,0.0\n")
    write_summary(tmp_path, points, [("imperfection.force", None), ("model.kind", None)], [])
    with open(tmp_path / "sweep.csv", newline="") as f:
        row = next(csv.DictReader(f))
    assert row["imperfection.force"] == "[0.0, 0.0, -1e-09]" and row["model.kind"] == "plate"
    assert parse_setting(f"imperfection.force={row['imperfection.force']}") == (
        "imperfection.force", [[0.0, 0.0, -1e-9]])


def _sweep(out, *extra):
    return subprocess.run(
        [sys.executable, "-m", "hydrofold", "sweep", "euler-strip", "--set",
         "geometry.outline.width=8.0,10.0", "--out", str(out), "--quiet", "--at", "-0.0099",
         *extra], capture_output=True, text=True, timeout=900)


@pytest.mark.slow
@pytest.mark.dolfinx
def test_a_sweep_runs_resumes_and_shards(tmp_path):
    out = tmp_path / "sweep"
    first = _sweep(out, "--shard", "2/2")  # the second point only
    assert first.returncode == 0, first.stderr
    assert sorted(os.listdir(out / "points")) == ["0001"]
    log = out / "logs" / "0001.log"
    stamp = log.stat().st_mtime_ns
    second = _sweep(out)  # all points: runs the first, skips the finished second
    assert second.returncode == 0, second.stderr
    assert sorted(os.listdir(out / "points")) == ["0000", "0001"]
    assert log.stat().st_mtime_ns == stamp
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["geometry.outline.width"] for r in rows] == ["8", "10"]
    assert all(r["state"] == "complete" for r in rows)
    # The 10 mm strip buckles in the range (Euler: mu_c - mu0 = 8.7e-5), the 8 mm one
    # (1.56 times the threshold) does not.
    assert rows[0]["first_mu_c"] == "" and float(rows[1]["first_mu_c"]) == pytest.approx(
        -0.0099136, abs=1e-6)
    # (up or down: the side of a pitchfork taken without --branch is not the point)
    assert abs(float(rows[1]["middle_uz_mm_at_-0.0099"])) > 100 * abs(
        float(rows[0]["middle_uz_mm_at_-0.0099"]))
    assert (out / "sweep.png").stat().st_size > 0
    other = subprocess.run([sys.executable, "-m", "hydrofold", "sweep", "euler-strip", "--set",
                            "geometry.outline.width=9.0", "--out", str(out), "--quiet"],
                           capture_output=True, text=True, timeout=300)
    assert other.returncode == 2 and "holds another sweep" in other.stderr
    assert json.loads((out / "sweep.json").read_text())["scene"] == "euler-strip"


@pytest.mark.slow
@pytest.mark.dolfinx
def test_an_interrupted_sweep_resumes_its_interrupted_point(tmp_path):
    """Ctrl-C (SIGINT to the sweep's process group) stops the running point at a converged
    state; the same sweep again goes on from that point's checkpoint (it was skipped as
    finished before, its folder being in place) and completes it."""
    import signal
    import time

    out = tmp_path / "sweep"
    command = [sys.executable, "-m", "hydrofold", "sweep", "euler-strip", "--set",
               "geometry.outline.width=10.0", "--out", str(out), "--quiet"]
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           start_new_session=True)
    partial = out / "points" / "0000.partial" / "path.csv"
    deadline = time.monotonic() + 300
    while not (partial.exists() and len(partial.read_text().splitlines()) >= 3):
        assert run.poll() is None and time.monotonic() < deadline, run.communicate()
        time.sleep(0.2)
    os.killpg(run.pid, signal.SIGINT)
    run.communicate(timeout=300)
    point = out / "points" / "0000"
    assert json.loads((point / "status.json").read_text())["state"] == "interrupted"
    again = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert json.loads((point / "status.json").read_text())["state"] == "complete"
    assert "resumed" in json.loads((point / "run.json").read_text())["size"]
    with open(out / "sweep.csv", newline="") as f:
        assert [r["state"] for r in csv.DictReader(f)] == ["complete"]
