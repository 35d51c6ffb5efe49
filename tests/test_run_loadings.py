"""`hydrofold run` of gel-free scenes: the eigenstretch path of a free plate and the water
uptake of a two-halves strip, with the same outputs and status files as the gel scenes."""

import csv
import json
import time

import pytest
from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.run import run_scene
from hydrofold.scene import load_scene

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]

#: PPGDMA strip 8 × 1 mm, thin PEGDA (51 µm) under the left half, thick (102 µm) on the
#: right (the strip of tests/bilayer/test_sequential.py).
HALVES = """
name = "halves"
outline = { kind = "rectangle", width = 8.0, height = 1.0 }
[mesh]
size = 1.0
structured = true
[[layers]]
name = "bottom"
material = "ppgdma"
thickness = 0.051
[[layers]]
name = "middle"
material = "ppgdma"
thickness = 0.482
[[layers]]
name = "top"
material = "ppgdma"
thickness = 0.102
[[regions]]
name = "thin"
shape = { kind = "rectangle", center = [-2.0, 0.0], width = 4.0, height = 4.0 }
materials = { bottom = "pegda" }
[[regions]]
name = "thick"
shape = { kind = "rectangle", center = [2.0, 0.0], width = 4.0, height = 4.0 }
materials = { top = "pegda" }
"""

WATER = """
name = "halves-water"
geometry = "halves.toml"
[loading]
kind = "water"
times = [30.0, 3000.0]
[[measure]]
kind = "curvature"
name = "thin"
start = [-3.5, 0.0]
end = [-0.5, 0.0]
half_width = 0.5
[[measure]]
kind = "curvature"
name = "thick"
start = [0.5, 0.0]
end = [3.5, 0.0]
half_width = 0.5
[output]
fields = false
"""

#: The same scene on the plate model: the mid-surface on triangles, 4 points through each
#: layer (the 51 µm PEGDA's early boundary layer), the metric to second order in ζ.
WATER_ON_PLATE = WATER.replace('name = "halves-water"', 'name = "halves-water-plate"') + """
[mesh]
structured = false
[model]
kind = "plate"
[model.plate]
z_points = 4
metric_order = 2
"""

#: A 6 × 4 mm PEGDA/PPGDMA plate (51/584 µm) swollen a little: a cap, no bifurcation yet.
PLATE = """
name = "small-plate"
outline = { kind = "rectangle", width = 6.0, height = 4.0 }
[mesh]
size = 1.0
structured = true
[[layers]]
name = "passive"
material = "ppgdma"
thickness = 0.584
[[layers]]
name = "active"
material = "pegda"
thickness = 0.051
"""

EIGENSTRETCH = """
name = "small-plate-swelling"
geometry = "small-plate.toml"
[loading]
kind = "eigenstretch"
stretch_end = 1.004
step = 0.002
max_step = 0.002
pushes = "cylinders"
[support]
kind = "mirror"
[[measure]]
kind = "centre_curvature"
name = "centre"
fit_radius = 1.5
"""


def _write(folder, name: str, text: str):
    if MPI.COMM_WORLD.rank == 0:
        (folder / name).write_text(text)
    MPI.COMM_WORLD.barrier()
    return folder / name


def _rows(path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def test_water_scene_bends_the_halves_in_sequence(shared_tmp):
    folder = shared_tmp("water")
    _write(folder, "halves.toml", HALVES)
    scene = load_scene(str(_write(folder, "water.toml", WATER)))
    out = folder / "out"
    assert run_scene(scene, out, progress=False)["state"] == "complete"
    path = _rows(out / "path.csv")
    assert [float(r["time_s"]) for r in path] == [0.0, 30.0, 3000.0]
    assert [r["kind"] for r in path] == ["start", "time", "time"]
    measures = _rows(out / "measures.csv")
    early, final = measures[1], measures[2]
    thin = float(early["thin_curvature_per_mm"]) / float(final["thin_curvature_per_mm"])
    thick = float(early["thick_curvature_per_mm"]) / float(final["thick_curvature_per_mm"])
    # The same run as tests/bilayer/test_sequential.py: opposite faces bend opposite ways,
    # the thin half first; against Eq. 9 of each half's stack (0.688, 0.394) within the
    # tolerance that test measured for this coarse mesh.
    assert float(final["thin_curvature_per_mm"]) * float(final["thick_curvature_per_mm"]) < 0
    assert 0 < thick < thin < 1
    assert thin == pytest.approx(curvature(30.0, 0.051, 0.584) / curvature(3000.0, 0.051, 0.584),
                                 abs=0.06)
    assert float(final["mean_concentration_mol_per_L"]) > float(early[
        "mean_concentration_mol_per_L"]) > 0
    status = json.loads((out / "status.json").read_text())
    assert status == {"scene": "halves-water", "state": "complete"}
    assert json.loads((out / "run.json").read_text())["materials"]["pegda"]["kind"] == \
        "eigenstrain"


@pytest.mark.slow
def test_water_scene_on_the_plate_bends_the_halves_as_the_solid(shared_tmp):
    """The halves on the plate model: the same states and outputs, and each half's
    curvature at 30 s and 3000 s within 6 % of the 3D solid's. That solid (1 mm, one Q2 cell
    through each layer) is the coarse one here: 3-4 % below the plate, converged on this
    mesh, at 3000 s (uniform swelling), its uptake 1.6 % low at 30 s; the S strip's solid
    (0.5 mm, two cells) is within 1.1 % of the plate at 600 s (benchmarks/RESULTS.md,
    "Water on the plate")."""
    folder = shared_tmp("water")
    _write(folder, "halves.toml", HALVES)
    solid_out = folder / "out"
    if not (solid_out / "measures.csv").exists():
        assert run_scene(load_scene(str(_write(folder, "water.toml", WATER))), solid_out,
                         progress=False)["state"] == "complete"
    scene = load_scene(str(_write(folder, "water-plate.toml", WATER_ON_PLATE)))
    assert scene.model[0] == "plate"
    out = folder / "plate"
    assert run_scene(scene, out, progress=False)["state"] == "complete"
    assert [float(r["time_s"]) for r in _rows(out / "path.csv")] == [0.0, 30.0, 3000.0]
    plate, solid = _rows(out / "measures.csv"), _rows(solid_out / "measures.csv")
    for p, s in zip(plate[1:], solid[1:]):
        for name in ("thin", "thick"):
            key = f"{name}_curvature_per_mm"
            assert float(p[key]) == pytest.approx(float(s[key]), rel=0.06), (p, s)
    assert float(plate[-1]["mean_concentration_mol_per_L"]) == pytest.approx(
        float(solid[-1]["mean_concentration_mol_per_L"]), rel=0.01)
    run = json.loads((out / "run.json").read_text())
    assert run["size"]["model"]["kind"] == "plate"


def test_eigenstretch_scene_follows_a_stable_cap(shared_tmp):
    folder = shared_tmp("eigenstretch")
    _write(folder, "small-plate.toml", PLATE)
    scene = load_scene(str(_write(folder, "plate.toml", EIGENSTRETCH)))
    out = folder / "out"
    assert run_scene(scene, out, progress=False)["state"] == "complete"
    path = _rows(out / "path.csv")
    assert float(path[0]["stretch"]) == 1.0
    assert float(path[-1]["stretch"]) == pytest.approx(1.004, abs=1e-12)
    assert all(int(r["negative_eigenvalues"]) == 0 for r in path)
    measures = _rows(out / "measures.csv")
    k1 = [float(r["centre_kappa1_per_mm"]) for r in measures]
    k2 = [float(r["centre_kappa2_per_mm"]) for r in measures]
    # A small mismatch: a nearly spherical cap whose curvature grows with the swelling.
    assert abs(k1[-1]) > abs(k1[1]) > 0
    assert k2[-1] == pytest.approx(k1[-1], rel=0.2)
    assert json.loads((out / "critical.json").read_text()) == []


@pytest.mark.parametrize("model", ["solid", pytest.param("plate", marks=pytest.mark.slow)])
def test_an_interrupted_water_scene_resumes_onto_the_uninterrupted_run(shared_tmp, monkeypatch,
                                                                      model):
    """Stopped (as by SIGINT) after its first time, the halves' water run keeps its states
    and checkpoint (the solid's: its water field too); --resume replays them and goes on to
    the same states, curvatures and concentrations as the run that was never stopped."""
    import hydrofold.interrupt

    folder = shared_tmp(f"water-resume-{model}")
    _write(folder, "halves.toml", HALVES)
    scene = load_scene(str(_write(folder, "water.toml",
                                  WATER if model == "solid" else WATER_ON_PLATE)))
    full = folder / "full"
    assert run_scene(scene, full, progress=False)["state"] == "complete"

    checks = []

    def stop_after_the_first_time(comm):
        checks.append(1)
        if len(checks) == 2:  # the dry state, then t = 30 s
            raise KeyboardInterrupt("interrupted (test)")

    monkeypatch.setattr(hydrofold.interrupt, "check", stop_after_the_first_time)
    out = folder / "out"
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, out, progress=False)
    monkeypatch.undo()
    if MPI.COMM_WORLD.rank == 1:  # a rank that reads the results late, as under load
        time.sleep(1.0)
    assert json.loads((out / "status.json").read_text())["state"] == "interrupted"
    assert len(_rows(out / "path.csv")) == 2
    # The resume moves out's folder on rank 0: not before every rank has read it.
    assert run_scene(scene, out, progress=False, resume=True)["state"] == "complete"
    assert json.loads((out / "run.json").read_text())["size"]["resumed"]["states"] == 2
    for name in ("path.csv", "measures.csv"):
        resumed, uninterrupted = _rows(out / name), _rows(full / name)
        assert len(resumed) == len(uninterrupted) == 3
        for a, b in zip(resumed, uninterrupted):
            assert a.keys() == b.keys()
            for key in a:
                if key == "kind":
                    assert a[key] == b[key]
                elif a[key] or b[key]:
                    assert float(a[key]) == pytest.approx(float(b[key]), rel=1e-7, abs=1e-12,
                                                          nan_ok=True), key
    assert not (out / "checkpoint").exists()
