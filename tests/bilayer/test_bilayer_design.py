"""Inverse design of bilayer strips and the ``hydrofold bilayer`` commands."""

import json

import pytest

from hydrofold.bilayer.analytic import TABLE1, actuation_time, final_curvature
from hydrofold.bilayer.design import DesignError, design_modulus, design_thicknesses
from hydrofold.cli import main


def _targets(h1, h2, material=TABLE1):
    kappa = final_curvature(h1, h2, material.E1, material.E2, material.equilibrium_stretch)
    return kappa, actuation_time(h1, h2, material)


@pytest.mark.parametrize("h1, h2", [(0.038, 0.597), (0.025, 1.2), (0.1, 2.0)])
def test_thickness_design_recovers_a_strip(h1, h2):
    kappa, t85 = _targets(h1, h2)
    design = design_thicknesses(kappa, t85)
    assert design.h1 == pytest.approx(h1, rel=1e-6)
    assert design.h2 == pytest.approx(h2, rel=1e-6)
    assert design.final_curvature == pytest.approx(kappa, rel=1e-9)


@pytest.mark.parametrize("h1, E2", [(0.051, 10.0), (0.03, 3.0)])
def test_modulus_design_at_fixed_total_thickness(h1, E2):
    material = TABLE1.replace(E2=E2)
    kappa, t85 = _targets(h1, 0.635 - h1, material)
    design = design_modulus(kappa, t85, total_thickness=0.635)
    assert design.h1 == pytest.approx(h1, rel=1e-6)
    assert design.E2 == pytest.approx(E2, rel=1e-5)
    assert design.h1 + design.h2 == pytest.approx(0.635)


@pytest.mark.parametrize("call, name", [
    (lambda: design_thicknesses(5.0, 30.0), "target_time"),  # that bent, only thin and fast
    (lambda: design_thicknesses(-0.1, 30.0), "target_curvature"),
    (lambda: design_thicknesses(0.1, 0.0), "target_time"),
    (lambda: design_modulus(50.0, 56.0, 0.635), "target_curvature"),
    (lambda: design_modulus(0.2, 56.0, -1.0), "total_thickness"),
])
def test_unreachable_or_bad_targets_are_refused(call, name):
    with pytest.raises(DesignError, match=name):
        call()


def test_cli_curvature_design_and_errors(capsys):
    assert main(["bilayer", "curvature", "--h1", "0.025", "--h2", "0.61", "--t", "10,100"]) == 0
    out = capsys.readouterr().out
    assert "final curvature 0.144598 1/mm; t85 = 13.68" in out
    assert main(["bilayer", "design", "--curvature", "0.196", "--time", "31.5"]) == 0
    assert "h1 = 0.0380" in capsys.readouterr().out
    assert main(["bilayer", "curvature", "--h1", "-0.02", "--h2", "0.6"]) == 2
    assert "h1 must be > 0" in capsys.readouterr().err
    assert main(["bilayer", "curvature", "--h1", "0.02", "--h2", "0.6", "--E2", "0"]) == 2
    assert "E2 must be > 0" in capsys.readouterr().err
    assert main(["bilayer", "curvature", "--h1", "0.02", "--h2", "0.6", "--t", "-5"]) == 2
    assert "time" in capsys.readouterr().err
    assert main(["bilayer", "design", "--curvature", "9", "--time", "30"]) == 2
    assert "target_time" in capsys.readouterr().err
    assert main(["bilayer", "figure", "3z", "--out", "unused"]) == 2
    assert "unknown figure ['3z']" in capsys.readouterr().err


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_cli_huge_numbers_give_limits_or_one_error_and_no_warning(capsys):
    """Found by tests/test_fuzz_cli.py: NumPy's overflow warnings reached the screen."""
    base = ["bilayer", "curvature", "--h1", "0.025", "--h2", "0.61"]
    assert main([*base, "--t", "1e308"]) == 0  # the final curvature: the exact limit
    assert "κ = 0.144598 1/mm" in capsys.readouterr().out
    assert main([*base, "--E1", "1e308"]) == 2
    assert "overflow or are undefined" in capsys.readouterr().err
    assert main(["bilayer", "design", "--curvature", "0.196", "--time", "31.5",
                 "--E1", "1e308"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_cli_figures(tmp_path, capsys):
    assert main(["bilayer", "figure", "all", "--out", str(tmp_path)]) == 0
    for name in ("3ab", "3c", "3d", "4", "5"):
        assert (tmp_path / f"fig{name}.png").stat().st_size > 10_000
        assert (tmp_path / f"fig{name}.csv").read_text().count("\n") > 100
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["3ab"]["strips"]["25um"]["t85_s"] == pytest.approx(
        actuation_time(0.025, 0.61))
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind
