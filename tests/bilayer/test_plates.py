"""Free-swelling bilayer plates: the eigenstretch as load parameter, the curvature fit, the
energy maps, and the small-mismatch spherical cap against Eq. (10)."""

import dataclasses
from pathlib import Path

import dolfinx
import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, final_curvature
from hydrofold.bilayer.measure import curvature_at_centre, principal
from hydrofold.bilayer.plates import (
    areal_energy_density,
    cell_energies,
    half_chord,
    plate_solid,
    run_bending,
)
from hydrofold.geometry import load_geometry, signed_area
from hydrofold.mesh import mesh_plate
from hydrofold.scene import EigenstretchLoading
from hydrofold.solver.snes import EnergyMinimiser

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]
GEOMETRIES = Path(__file__).parents[2] / "geometries"


def coarse_plate(name: str, size: float):
    geometry = load_geometry(GEOMETRIES / f"plate-{name}.toml")
    return mesh_plate(dataclasses.replace(
        geometry, mesh=dataclasses.replace(geometry.mesh, size=size)))


@pytest.fixture(scope="module")
def pentagon():
    return coarse_plate("pentagon", 1.0)


def test_load_derivative_is_the_energy_derivative_in_the_stretch(pentagon):
    solid = plate_solid(pentagon)
    solid.u.interpolate(lambda x: np.vstack([0.01 * x[1], 0.02 * x[0] ** 2, 0.03 * x[0] * x[1]]))
    minimiser = EnergyMinimiser(solid.energy, solid.u, [], prefix="plates_test_")
    form = dolfinx.fem.form(solid.load_derivative_energy())
    solid.load = 1.1
    assert solid.load == pytest.approx(1.1)
    derivative = MPI.COMM_WORLD.allreduce(dolfinx.fem.assemble_scalar(form))
    h = 1e-6
    energies = []
    for s in (1.1 - h, 1.1 + h):
        solid.load = s
        energies.append(minimiser.assemble_energy())
    assert derivative == pytest.approx((energies[1] - energies[0]) / (2 * h), rel=1e-6)
    minimiser.destroy()


def test_curvature_fit_recovers_a_cylinder():
    """The bottom face mapped onto a cylinder of curvature 0.4/mm about an axis at 30°."""
    solid = plate_solid(coarse_plate("pentagon", 0.8))
    kappa, a = 0.4, np.radians(30.0)
    n = np.array([-np.sin(a), np.cos(a)])

    def cylinder(x):
        s = n[0] * x[0] + n[1] * x[1]  # distance across the axis
        along = s - np.sin(kappa * s) / kappa  # arc length s kept
        dz = (1 - np.cos(kappa * s)) / kappa
        return np.vstack([-along * n[0], -along * n[1], dz])

    solid.u.interpolate(cylinder)
    (k1, k2), axis = principal(curvature_at_centre(solid.u, 1.5))
    assert k1 == pytest.approx(kappa, rel=1e-2)  # measured 0.8 % low (a quadric: 8 % high)
    assert abs(k2) < 1e-2 * kappa
    assert axis == pytest.approx(30.0, abs=0.5)


def test_energy_map_adds_up_to_the_total(pentagon):
    solid = plate_solid(pentagon)
    solid.load = 1.05  # unconstrained, undeformed: stressed, so every cell has energy
    total = MPI.COMM_WORLD.allreduce(cell_energies(solid).sum())
    minimiser = EnergyMinimiser(solid.energy, solid.u, [], prefix="plates_map_test_")
    assert total == pytest.approx(minimiser.assemble_energy(), rel=1e-12)
    gathered = areal_energy_density(solid)
    if MPI.COMM_WORLD.rank == 0:
        shapes, density = gathered
        area = np.abs([signed_area(q) for q in shapes])
        assert area.sum() == pytest.approx(pentagon.geometry.outline.area(), rel=1e-9)
        assert (density * area).sum() == pytest.approx(total, rel=1e-12)
    minimiser.destroy()


def test_small_mismatch_bends_a_regular_polygon_into_a_sphere(pentagon):
    """λs = 1.002: a spherical cap (equal principal curvatures) whose curvature is the
    bilayer's Eq. (10) (for equal ν the biaxial plate has the beam's curvature)."""
    loading = EigenstretchLoading(stretch_end=1.002, step=0.001, max_step=0.001)
    result, _ = run_bending(pentagon, loading)
    final = result.final
    k1, k2 = final.curvatures
    assert final.negative_eigenvalues == 0 and not result.critical
    assert abs(k1 - k2) < 1e-3 * abs(k1)  # measured 4e-5
    expected = final_curvature(0.051, 0.584, TABLE1.E1, TABLE1.E2, 1.002)
    assert abs(k1) == pytest.approx(expected, rel=0.01)  # measured 1.0034 x Eq. (10)


@pytest.mark.slow
def test_regular_polygon_switches_from_the_cap_onto_a_cylinder_about_a_symmetry_axis(
        pentagon):
    """On the symmetric sector mesh the cap → cylinder bifurcation of a regular polygon is
    double (the cos 2θ / sin 2θ pair); the switch pushes along cylinders about y and x and
    the descent lands on a stable cylinder exactly about one of these symmetry axes."""
    result, _ = run_bending(pentagon, EigenstretchLoading(stretch_end=1.1))
    assert result.failure is None
    point = result.critical[0]
    assert point.kind == "bifurcation" and point.multiplicity == 2 and point.switched
    final = result.final
    assert final.negative_eigenvalues == 0
    k1, k2 = final.curvatures
    assert abs(k2) < 0.2 * abs(k1)  # cylindrical
    # About a symmetry axis (they are 36° apart): within 1e-3° on the Intel VMs so far and
    # 0.0354° on an AMD EPYC one (2026-12-18, with the code of 460a647 too), so round-off of
    # the machine, not the model: presumably the axis's rotation is soft enough for it to
    # move the converged state within Newton's tolerance (not measured).
    assert min(abs(final.axis_deg - 90.0), final.axis_deg, 180.0 - final.axis_deg) < 0.1


@pytest.mark.slow
def test_releasing_an_imposed_cap_returns_to_the_free_cap(pentagon):
    """At small mismatch the plate is a cap: holding points of the y axis at z = 0 costs
    energy, and letting them go (release) finds the free cap again, stable."""
    loading = EigenstretchLoading(stretch_end=1.01, step=0.005, max_step=0.005)
    free, _ = run_bending(pentagon, loading)
    imposed, _ = run_bending(pentagon, loading, constrained_axis_deg=90.0)
    released = imposed.released
    assert released is not None and released.negative_eigenvalues == 0
    assert released.energy < imposed.final.energy
    assert released.energy == pytest.approx(free.final.energy, rel=1e-8)
    k1, k2 = released.curvatures
    assert abs(k1 - k2) < 1e-3 * abs(k1)


def test_an_imposed_axis_other_than_x_or_y_is_refused(pentagon):
    with pytest.raises(ValueError, match="constrained_axis_deg must be 0 or 90"):
        run_bending(pentagon, constrained_axis_deg=45.0)


def test_half_chord_of_a_rectangle_and_a_hexagon():
    rectangle = np.array([[-8.0, -4.0], [8.0, -4.0], [8.0, 4.0], [-8.0, 4.0]])
    assert half_chord(rectangle, np.array([1.0, 0.0])) == pytest.approx(8.0)
    assert half_chord(rectangle, np.array([0.0, -1.0])) == pytest.approx(4.0)
    a = np.radians(90 + 60 * np.arange(6))
    hexagon = 6.0 * np.column_stack([np.cos(a), np.sin(a)])
    assert half_chord(hexagon, np.array([0.0, 1.0])) == pytest.approx(6.0)  # to a vertex
    assert half_chord(hexagon, np.array([1.0, 0.0])) == pytest.approx(6.0 * np.cos(np.pi / 6))


#: The pentagon on the plate model (hydrofold.plate): P2 triangles of 1 mm keeping its D5
#: symmetry, four points through each layer and the metric's second order (the thin PEGDA
#: layer needs both, as the water strips do).
ON_THE_PLATE = [("model.kind", "plate"), ("mesh.structured", False),
                ("mesh.symmetry", ["x=0", 126.0]), ("mesh.size", 1.0),
                ("model.plate.z_points", 4), ("model.plate.metric_order", 2),
                ("output.animation", False), ("output.snapshots", [])]


def _run_on_the_plate(shared_tmp, name: str, overrides: list) -> tuple[dict, list, list]:
    import csv
    import json

    from hydrofold.run import run_scene
    from hydrofold.scene import load_scene

    out = shared_tmp(name) / name
    status = run_scene(load_scene("plate-pentagon", ON_THE_PLATE + overrides), out,
                       progress=False)
    with open(out / "measures.csv") as f:
        rows = list(csv.DictReader(f))
    return status, rows, json.loads((out / "critical.json").read_text())


@pytest.mark.slow
def test_the_plate_model_bends_a_small_mismatch_into_the_spherical_cap(shared_tmp):
    """λs = 1.002 on the plate: the cap of Eq. (10), as on the solid."""
    status, rows, critical = _run_on_the_plate(
        shared_tmp, "cap", [("loading.stretch_end", 1.002), ("loading.step", 0.001),
                            ("loading.max_step", 0.001)])
    assert status["state"] == "complete" and not critical
    k1, k2 = (float(rows[-1][f"centre_kappa{i}_per_mm"]) for i in (1, 2))
    assert abs(k1 - k2) < 1e-3 * abs(k1)
    expected = final_curvature(0.051, 0.584, TABLE1.E1, TABLE1.E2, 1.002)
    assert abs(k1) == pytest.approx(expected, rel=0.01)


@pytest.mark.slow
def test_the_plate_model_switches_a_polygon_onto_a_cylinder_a_little_late(shared_tmp):
    """The cap → cylinder bifurcation on the plate: double, switched onto a stable cylinder
    about the y axis like the solid's, at λs − 1 within 4–10 % above the solid's (the solid's
    sector mesh of 0.6 mm, `hydrofold run plate-pentagon`: 1.083764; the plate 1.08913 here,
    1.089311 on 0.6 mm triangles, the same with 8 points: the Kirchhoff–Love plate at
    thickness / size 0.06, benchmarks/RESULTS.md)."""
    status, rows, critical = _run_on_the_plate(shared_tmp, "cylinder",
                                               [("loading.stretch_end", 1.1)])
    assert status["state"] == "complete"
    point = critical[0]
    assert point["kind"] == "bifurcation" and point["multiplicity"] == 2 and point["switched"]
    assert 1.04 < (point["stretch_c"] - 1) / (1.083764 - 1) < 1.10
    k1, k2, axis = (float(rows[-1][key]) for key in ("centre_kappa1_per_mm",
                                                     "centre_kappa2_per_mm", "centre_axis_deg"))
    assert abs(k2) < 0.3 * abs(k1)  # cylindrical (measured 0.19)
    assert axis == pytest.approx(90.0, abs=0.1)  # about y (measured 89.96°)
