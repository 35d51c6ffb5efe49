"""Numerically hard paths end in a true equilibrium or in a failure that says so (issue 14
§4): the rimmed square on the plate model, on 2 mm triangles (a few seconds a path), through
``hydrofold run`` as a user runs it."""

import json
import math
import re
import sys
from pathlib import Path

import pytest

from hydrofold.cli import main
from hydrofold.io.summary import run_summary
from hydrofold.io.tables import read_rows

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from domain_guard import record_energies  # noqa: E402

pytestmark = [pytest.mark.dolfinx, pytest.mark.slow]

#: square-plate on 2 mm triangles (1 mm at the rims), no pictures.
COARSE = ["--set", "mesh.size=2.0", "--set", "mesh.rim_size=1.0", "--set", "output.snapshots=[]",
          "--set", "output.animation=false", "--quiet"]


def _run(out, *settings: str) -> int:
    args = [item for setting in settings for item in ("--set", setting)]
    return main(["run", "square-plate", "--out", str(out), *COARSE, *args])


def _no_nan(rows: list[dict]) -> bool:
    return all(not math.isnan(float(v)) for row in rows for k, v in row.items()
               if k not in ("kind", "energy_before_mJ") and v != "")


def test_a_step_too_large_to_converge_jumps_to_the_ordinary_paths_end(tmp_path):
    """One step of 0.02 from -0.01 to -0.03 that may not shrink: Newton fails at once, the
    path jumps (a descent at -0.03) and ends on the state the ordinary steps reach, stable;
    the critical points it passed are one, known only by its bracket, and said so."""
    assert _run(tmp_path / "big", "loading.mu_end=-0.03", "loading.step=0.02",
                "loading.min_step=0.02", "loading.max_step=0.02") == 0
    assert _run(tmp_path / "ordinary", "loading.mu_end=-0.03", "loading.max_step=3e-3") == 0
    big, ordinary = read_rows(tmp_path / "big" / "path.csv"), read_rows(
        tmp_path / "ordinary" / "path.csv")
    assert [row["kind"] for row in big] == ["step", "jump"]
    assert float(big[-1]["mu"]) == float(ordinary[-1]["mu"]) == -0.03
    assert big[-1]["negative_eigenvalues"] == "0" and _no_nan(big)
    assert float(big[-1]["energy_mJ"]) == pytest.approx(float(ordinary[-1]["energy_mJ"]),
                                                        rel=1e-8)
    critical = json.loads((tmp_path / "big" / "critical.json").read_text())
    assert [c["bracket"] for c in critical] == [[-0.01, -0.03]]
    assert "critical mu = between -0.01 and -0.03" in run_summary(tmp_path / "big")


def test_a_strongly_swollen_gel_runs_to_mu_zero_and_says_where_it_meets_itself(tmp_path):
    """Swelling up to mu = 0 (the gel's free J six times its value at mu0): the plate curls the
    other way until it passes through itself; the run completes, with every state stable
    and finite, and run.json names the first state that crossed itself."""
    out = tmp_path / "wet"
    assert _run(out, "loading.mu_end=0", "loading.max_step=1e-3") == 0
    rows = read_rows(out / "path.csv")
    assert float(rows[-1]["mu"]) == 0.0 and _no_nan(rows)
    assert all(row["negative_eigenvalues"] == "0" for row in rows)
    contact = json.loads((out / "run.json").read_text())["self_contact"]
    assert contact is not None and -0.01 < contact["mu"] < 0.0


def test_a_near_dry_gel_fails_at_its_limit_point_with_a_message_and_finite_states(
        tmp_path, capsys, monkeypatch):
    """Drying towards mu = -1 in steps up to 0.05, no jumps: a large step's prediction asks
    the plate for a natural state its Newton does not reach (it crashed the run at -0.01025
    with a traceback); that is a failed step, so the step shrinks and the path goes on to the
    fold's limit point near -0.1016, where it fails: status failed, exit 1, one message with
    the last converged state, every written state stable and finite. Newton's steps there
    leave the energy's domain (a gel at J ≤ 1) and are halved back into it: no residual or
    tangent is ever assembled where the energy is not finite."""
    energies = record_energies(monkeypatch.setattr)  # benchmarks/domain_guard.py
    out = tmp_path / "dry"
    assert _run(out, "loading.mu_end=-1", "loading.max_step=0.05", "loading.jump=false") == 1
    assert len(energies) > 100 and all(math.isfinite(e) for e in energies)
    work = json.loads((out / "run.json").read_text())["work"]
    assert work["failed steps"]["domain_halvings"] > 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and "last converged state at mu = -0.1015" in err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "failed"
    rows = read_rows(out / "path.csv")
    assert float(rows[-1]["mu"]) < -0.1 and _no_nan(rows)
    assert all(row["negative_eigenvalues"] == "0" for row in rows)


def test_a_load_where_the_model_has_no_state_fails_the_path_with_a_message(tmp_path, capsys,
                                                                          monkeypatch):
    """Past mu = -0.0102 the plate's stacks are made to have no natural state (LoadFailure):
    the steps there fail and shrink, the jump past the last one asks for a state there too;
    the path fails at the last state before it (it crashed in the jump with a traceback):
    exit 1, one message, every written state converged and finite."""
    from hydrofold.plate import PlateSolid
    from hydrofold.solver.snes import LoadFailure

    update = PlateSolid._update_laminates

    def no_state_past(self):
        if self.mu < -0.0102:
            self._laminate_load = None
            raise LoadFailure("made to fail past -0.0102")
        update(self)

    monkeypatch.setattr(PlateSolid, "_update_laminates", no_state_past)
    out = tmp_path / "none"
    assert _run(out, "loading.mu_end=-0.011") == 1
    err = capsys.readouterr().err
    last = re.search(r"last converged state at mu = (\S+);", err)
    assert "Traceback" not in err and last is not None
    assert json.loads((out / "status.json").read_text())["state"] == "failed"
    rows = read_rows(out / "path.csv")
    assert float(rows[-1]["mu"]) == pytest.approx(float(last.group(1)), abs=1e-9)
    assert -0.0102 <= float(rows[-1]["mu"]) < -0.0101 and _no_nan(rows)


@pytest.mark.parametrize("mu_end", [0.0, -0.05])
def test_a_poor_solvent_gel_chi_1_2_swells_and_dries_to_true_equilibria(tmp_path, mu_end):
    """chi = 1.2 (a poor solvent: the free gel's stretch only 1.085 at mu0 = -0.01 against
    1.88 at chi = 0.1, so the mismatch grows slowly): swollen to mu = 0 and dried to -0.05
    the path completes, every state stable and finite; drying, the square still folds
    suddenly, at a pitchfork later than chi = 0.1's -0.0104 (near -0.0268), and switches."""
    out = tmp_path / "chi"
    assert _run(out, "materials.gel.chi=1.2", f"loading.mu_end={mu_end}",
                "loading.max_step=0.005") == 0
    rows = read_rows(out / "path.csv")
    assert float(rows[-1]["mu"]) == mu_end and _no_nan(rows)
    assert all(row["negative_eigenvalues"] == "0" for row in rows)
    critical = json.loads((out / "critical.json").read_text())
    if mu_end < -0.01:
        assert len(critical) == 1 and critical[0]["switched"]
        assert -0.03 < critical[0]["mu_c"] < -0.02
    else:
        assert critical == []


@pytest.mark.parametrize("case, settings", [
    ("rims 1e4 times the gel", ["materials.rim.E=400"]),
    ("a 1 um film on the 0.1 mm gel", ["geometry.layers.film.thickness=0.001"]),
    ("size / thickness 100", ["geometry.layers.film.thickness=0.05",
                              "geometry.layers.gel.thickness=0.05"]),
])
def test_extreme_ratios_converge_to_true_equilibria(tmp_path, case, settings):
    """Issue 14 §4.2 on the rimmed square (the gel's shear modulus N kT = 0.04 MPa, rims
    3 MPa, a 0.1 mm film of 0.03 MPa, size / thickness 50 by default): past the first fold,
    every state converged, stable and finite (to -0.03 by hand: benchmarks/RESULTS.md,
    "Hard cases and faults")."""
    out = tmp_path / "extreme"
    assert _run(out, "loading.mu_end=-0.012", *settings) == 0, case
    rows = read_rows(out / "path.csv")
    assert float(rows[-1]["mu"]) == -0.012 and _no_nan(rows)
    assert all(row["negative_eigenvalues"] == "0" for row in rows)


def test_a_hole_smaller_than_a_cell_is_meshed_and_folds(tmp_path):
    """A corner hole of radius 0.2 mm on 2 mm triangles (and one of 1 mm, the size of a
    cell): gmsh refines around it, its rim band is exact, and the path converges."""
    for radius in (1.0, 0.2):
        out = tmp_path / f"hole{radius}"
        assert main(["run", "corner-holes-1-ci", "--out", str(out), "--set", "mesh.size=2.0",
                     "--set", "mesh.rim_size=2.0", "--set",
                     f"geometry.holes.hole_pp.radius={radius}", "--set",
                     "output.animation=false", "--quiet"]) == 0
        rows = read_rows(out / "path.csv")
        assert float(rows[-1]["mu"]) == -0.0109 and _no_nan(rows)
        assert all(row["negative_eigenvalues"] == "0" for row in rows)
