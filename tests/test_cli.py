"""The hydrofold command line (in-process)."""

import csv

import numpy as np
import pytest

import hydrofold
from hydrofold.cli import main
from hydrofold.swelling import free_swelling_stretch


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert hydrofold.__version__ in capsys.readouterr().out


def test_swell_writes_table_csv_and_plot(tmp_path, capsys):
    plot = tmp_path / "curve.png"
    assert main(["swell", "--Nv", "0.001", "--chi", "0.1", "--mu", "-0.03:0:7",
                 "--out", str(tmp_path), "--plot", str(plot)]) == 0
    table = capsys.readouterr().out
    assert "-0.01" in table and "1.878879" in table  # mu = -0.01 row, the paper's 1.87888
    with open(tmp_path / "swelling.csv") as f:
        rows = list(csv.DictReader(f))
    mu = np.array([float(r["mu"]) for r in rows])
    lam = np.array([float(r["free_stretch"]) for r in rows])
    np.testing.assert_allclose(mu, np.linspace(-0.03, 0.0, 7))
    np.testing.assert_allclose(lam, free_swelling_stretch(mu, 0.001, 0.1), rtol=1e-11)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curve.png", "swelling.csv"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--mu", "0:0"], "does not move"),
        (["--mu", "-0.03"], "START:STOP"),
        (["--mu", "-0.03:zero"], "could not convert"),
        (["--Nv", "-1"], "Nv must be"),
        (["--mu", "0.5:1"], "mu must not exceed"),
    ],
)
def test_swell_bad_input_fails_cleanly(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    assert main(["swell", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hydrofold swell: error:") and message in err
    assert not out.exists()
