"""Rims with a section: a beam bonded along a face of the plate (hydrofold.energy.
beam_energy_density) against beam theory, section data and their input checks.

The beam check: a strip of a very soft solid (10 × 1 × 0.2 mm, E = 0.01 MPa) carries a
beam of the rim material (E = 3 MPa, r = 0.05 mm) along each long side, at mid-thickness or
on top, clamped at one end and loaded at the beams' tips. Tip displacements under an axial
and a transverse force match the bar and cantilever formulas δ = P L / EA (+ P e² L / EI for
a pull e off the centroid) and δ = P L³ / (3 EI) of the composite section (two beams plus
the strip; mid-thickness beams carry 96 % of EA and 82 % of EI) within 3 %.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from hydrofold.config import ConfigError, from_table
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Rim, Section, Shape

LENGTH, WIDTH, THICKNESS = 10.0, 1.0, 0.2  # mm
SOFT_E = 0.01  # MPa, nu = 0
RADIUS = 0.05  # mm


def beam_strip(section: Section, placement: str = "middle") -> PlateGeometry:
    return PlateGeometry(
        name="beam-strip",
        outline=Shape(kind="rectangle", width=LENGTH, height=WIDTH),
        layers=[Layer("strip", "soft", THICKNESS, cells=2)],
        rims=[Rim(curves=["y_min", "y_max"], section=section, placement=placement)],
        mesh=MeshSize(size=0.25, structured=True),
    )


def test_sections_have_their_textbook_properties():
    circle = Section(kind="circle", radius=0.1)
    assert circle.area == pytest.approx(math.pi * 0.01)
    assert circle.inertia_out_of_plane == pytest.approx(math.pi * 1e-4 / 4)
    assert circle.torsion_constant == pytest.approx(math.pi * 1e-4 / 2)
    square = Section(kind="rectangle", width=0.2, height=0.2)
    assert square.torsion_constant == pytest.approx(0.1406 * 0.2**4, rel=2e-3)  # Roark
    flat = Section(kind="rectangle", width=0.4, height=0.1)
    assert flat.inertia_out_of_plane == pytest.approx(0.4 * 0.1**3 / 12)
    assert flat.inertia_in_plane == pytest.approx(0.1 * 0.4**3 / 12)
    rim = Rim(curves=["outline"], section=circle, placement="top")
    assert rim.centroid_height(0.2) == pytest.approx(0.3)
    stiff = rim.stiffness(E=3.0, nu=0.3, thickness=0.2)
    assert stiff["EA_N"] == pytest.approx(3.0 * math.pi * 0.01)


@pytest.mark.parametrize("table, key", [
    ({"kind": "circle", "radius": -0.1}, "radius"),
    ({"kind": "circle", "radius": 0.0}, "radius"),
    ({"kind": "rectangle", "width": 0.2}, "height"),
    ({"kind": "tube", "radius": 0.1}, "kind"),
])
def test_bad_sections_are_refused(table, key):
    with pytest.raises(ConfigError, match=key):
        from_table(Section, table, "g.toml: rims[0].section")


def square_with(rim: dict) -> dict:
    return {"name": "s", "outline": {"kind": "rectangle", "width": 10.0, "height": 10.0},
            "holes": [{"kind": "circle", "name": "h", "center": [2.0, 0.0], "radius": 0.5}],
            "layers": [{"name": "gel", "material": "gel", "thickness": 0.1}],
            "mesh": {"size": 0.5}, "rims": [rim]}


@pytest.mark.parametrize("rim, message", [
    ({"curves": ["rim"], "section": {"kind": "circle", "radius": 0.1}}, "no curve named"),
    ({"path": [[-2.0, 0.0], [6.0, 0.0]], "section": {"kind": "circle", "radius": 0.1}},
     "leaves the plate"),
    ({"path": [[-2.0, 0.0], [4.0, 0.0]], "section": {"kind": "circle", "radius": 0.1}},
     "crosses or touches hole 'h'"),
    ({"path": [[2.0, -2.0], [2.0, -0.5]], "section": {"kind": "circle", "radius": 0.1}},
     "crosses or touches hole 'h'"),
    ({"path": [[-2.0, 0.0], [1.0, 0.0]]}, "either width .* or section"),
    ({"curves": ["outline"], "width": 0.5, "section": {"kind": "circle", "radius": 0.1}},
     "not both"),
    ({"curves": ["outline"], "section": {"kind": "circle", "radius": 0.1},
      "placement": "inside"}, "placement"),
])
def test_bad_rims_are_refused_when_read(rim, message):
    with pytest.raises(ConfigError, match=message):
        from_table(PlateGeometry, square_with(rim), "g.toml")


def test_rims_on_a_side_and_on_a_path_are_read():
    geometry = from_table(PlateGeometry, square_with(
        {"curves": ["x_max"], "section": {"kind": "circle", "radius": 0.1}}), "g.toml")
    assert geometry.rims[0].is_beam
    geometry = from_table(PlateGeometry, square_with(
        {"path": [[-4.0, -1.0], [0.0, 1.0], [1.0, 3.0]],
         "section": {"kind": "rectangle", "width": 0.1, "height": 0.2}}), "g.toml")
    assert geometry.rims[0].path[1] == (0.0, 1.0)


def beam_displacements(geometry: PlateGeometry, force: np.ndarray, z: float,
                       stations: list[float]) -> list[float]:
    """Displacements along ``force`` (the total force at the tip, N, shared by the two
    beams' tip nodes at height z) of the beams' nodes at height z at the ``stations`` x."""
    from mpi4py import MPI

    from hydrofold.materials import RIM, ElasticParameters
    from hydrofold.mesh import mesh_plate
    from hydrofold.problem import build_problem
    from hydrofold.run import PointTracker
    from hydrofold.scene import Support

    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    materials = {"soft": ElasticParameters(SOFT_E, 0.0), "rim": RIM}
    problem = build_problem(plate, materials, Support(kind="clamp", faces=["x_min"]),
                            prefix="beam_test_")
    solid = problem.solid

    def trackers(x):
        return [PointTracker(solid, (x, y, z)) for y in (-WIDTH / 2, WIDTH / 2)]

    f = solid.u.x.petsc_vec.duplicate()
    with f.localForm() as local:
        local.set(0.0)
        for tip in trackers(LENGTH / 2):
            if tip.local is not None:
                local.array[3 * tip.local: 3 * tip.local + 3] += force / 2 / solid.stress_scale
    problem.minimiser.external_force = f
    result = problem.minimiser.solve()
    assert result.converged
    direction = force / np.linalg.norm(force)
    moved = [float(np.mean([t.displacement() for t in trackers(x)], axis=0) @ direction)
             for x in stations]
    problem.destroy()
    return moved


@pytest.mark.dolfinx
@pytest.mark.mpi
@pytest.mark.parametrize("placement", [pytest.param("middle", marks=pytest.mark.slow), "top"])
def test_a_stiffened_strip_bends_and_stretches_as_beam_theory_says(placement):
    from hydrofold.materials import RIM

    section = Section(kind="circle", radius=RADIUS)
    geometry = beam_strip(section, placement)
    rim = geometry.rims[0]
    beam = rim.stiffness(RIM.E, RIM.nu, THICKNESS)
    z_c = rim.centroid_height(THICKNESS)
    strip_area = WIDTH * THICKNESS
    # The composite section about its own centroid (parallel axes for the strip).
    EA = 2 * beam["EA_N"] + SOFT_E * strip_area
    z_bar = (2 * beam["EA_N"] * z_c + SOFT_E * strip_area * THICKNESS / 2) / EA
    EI = (2 * (beam["EI_out_of_plane_N_mm2"] + beam["EA_N"] * (z_c - z_bar) ** 2)
          + SOFT_E * (WIDTH * THICKNESS**3 / 12 + strip_area * (THICKNESS / 2 - z_bar) ** 2))
    # Loads at the beams' tip nodes on their bond line, e above the composite centroid: a
    # pull P there also bends the strip (moment P e). Its stretch is measured between
    # x = -L/4 and L/4, away from the ends, where the strip takes its share of the load.
    bond_z, _ = rim.bond(geometry.cell_planes())
    e = bond_z - z_bar
    # Small enough that the bending it causes (a tip deflection of 0.6 % of e on top) does
    # not shorten the lever arm: the pull's tension stiffening P L² / EI is 1 %.
    pull = 1e-8  # N
    start, end = beam_displacements(geometry, np.array([pull, 0.0, 0.0]), bond_z,
                                    [-LENGTH / 4, LENGTH / 4])
    assert end - start == pytest.approx(pull * (LENGTH / 2) * (1 / EA + e**2 / EI), rel=0.03)
    push = 3 * EI * 0.05 / LENGTH**3  # N: 0.05 mm tip deflection by beam theory
    (deflection,) = beam_displacements(geometry, np.array([0.0, 0.0, push]), bond_z,
                                       [LENGTH / 2])
    assert deflection == pytest.approx(push * LENGTH**3 / (3 * EI), rel=0.03)


@pytest.mark.slow
@pytest.mark.dolfinx
@pytest.mark.mpi
def test_a_beam_on_an_open_path_gets_the_faces_along_it():
    """A path inside a plate with a hole becomes mesh faces (their area is the path's length
    times the thickness, counted once over the ranks), refined to rim_size along it; the
    beam's energy under a uniform stretch is EA ε²/2 times the length."""
    import dolfinx
    import ufl
    from mpi4py import MPI

    from hydrofold.geometry import path_facet_tag
    from hydrofold.materials import RIM, ElasticParameters
    from hydrofold.mesh import mesh_plate
    from hydrofold.model import SwellingSolid
    from hydrofold.problem import beam_rims

    path = [(-4.0, -1.0), (0.0, 1.0), (1.0, 3.0)]
    length = math.hypot(4.0, 2.0) + math.hypot(1.0, 2.0)
    geometry = from_table(PlateGeometry, square_with(
        {"path": [list(p) for p in path], "section": {"kind": "circle", "radius": 0.1}}),
        "g.toml")
    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    mesh = plate.mesh
    dS = ufl.Measure("dS", domain=mesh, subdomain_data=plate.facet_tags)
    one = dolfinx.fem.Constant(mesh, 1.0)
    area = mesh.comm.allreduce(dolfinx.fem.assemble_scalar(
        dolfinx.fem.form(one("+") * dS(path_facet_tag(0)))))
    assert area == pytest.approx(length * 0.1, rel=1e-9)
    # Refined along the path: faces about rim_size (size / 2 = 0.25 mm) long, not 0.5 mm.
    (beam,) = beam_rims(plate, {"gel": None, "rim": RIM})
    owned = beam.facet_tags.indices < mesh.topology.index_map(2).size_local
    faces = mesh.comm.allreduce(int(np.count_nonzero(owned)))
    assert 0.15 < length / faces < 0.3
    # Every tangent of the path stretched by eps: energy EA (eps + eps²/2)² / 2 per length.
    solid = SwellingSolid(mesh, plate.cell_tags, plate.materials,
                          {"gel": ElasticParameters(1.0, 0.3)}, beams=[beam])
    eps = 1e-3
    solid.u.interpolate(lambda x: np.vstack([eps * x[0], eps * x[1], 0.0 * x[0]]))
    energy = mesh.comm.allreduce(dolfinx.fem.assemble_scalar(
        dolfinx.fem.form(solid.beam_energy))) * solid.stress_scale
    assert energy == pytest.approx(0.5 * beam.EA * (eps + eps**2 / 2) ** 2 * length, rel=1e-9)
    # Its tangent (coupling the two cells of every face) assembles into the solver's matrix.
    from hydrofold.model import point_constraints
    from hydrofold.solver.snes import EnergyMinimiser

    solid.u.x.array[:] = 0.0
    bcs = point_constraints(solid.V, (0.0, 0.0, 0.0), (0, 1, 2))
    minimiser = EnergyMinimiser(solid.energy, solid.u, bcs, prefix="path_beam_",
                                extra_energy=solid.beam_energy)
    minimiser.assemble_tangent(minimiser.A)
    assert minimiser.A.norm() > 0
    minimiser.destroy()


def test_a_path_needs_an_unstructured_mesh():
    table = square_with({"path": [[-4.0, 0.0], [0.0, 3.0]],
                         "section": {"kind": "circle", "radius": 0.1}})
    table["holes"] = []
    table["mesh"]["structured"] = True
    with pytest.raises(ConfigError, match=r"rims\[0\].path: .*unstructured"):
        from_table(PlateGeometry, table, "g.toml")


def test_a_beam_of_gel_is_refused_when_the_scene_loads(tmp_path):
    from hydrofold.scene import load_scene

    (tmp_path / "g.toml").write_text(
        'name = "g"\noutline = { kind = "rectangle", width = 4.0, height = 4.0 }\n'
        '[mesh]\nsize = 0.5\n[[layers]]\nname = "gel"\nmaterial = "gel"\nthickness = 0.1\n'
        '[[rims]]\ncurves = ["outline"]\nsection = { kind = "circle", radius = 0.1 }\n'
        'material = "gel"\n')
    (tmp_path / "s.toml").write_text(
        'name = "s"\ngeometry = "g.toml"\n[loading]\nmu_start = -0.01\nmu_end = -0.011\n'
        'step = 1e-4\n[support]\nkind = "rigid"\n')
    with pytest.raises(ConfigError, match=r"g.toml: rims\[0\].material: a beam is made of an "
                                          r"elastic material"):
        load_scene(str(tmp_path / "s.toml"))


def test_a_region_of_an_undefined_material_is_refused_when_the_scene_loads(tmp_path):
    from hydrofold.scene import load_scene

    (tmp_path / "g.toml").write_text(
        'name = "g"\noutline = { kind = "rectangle", width = 4.0, height = 4.0 }\n'
        '[mesh]\nsize = 0.5\n[[layers]]\nname = "gel"\nmaterial = "gel"\nthickness = 0.1\n'
        '[[regions]]\nname = "patch"\n'
        'shape = { kind = "rectangle", width = 1.0, height = 1.0 }\n'
        'materials = { gel = "glue" }\n')
    (tmp_path / "s.toml").write_text(
        'name = "s"\ngeometry = "g.toml"\n[loading]\nmu_start = -0.01\nmu_end = -0.011\n'
        'step = 1e-4\n[support]\nkind = "rigid"\n')
    with pytest.raises(ConfigError, match=r"g\.toml: regions\[0\]\.materials\.gel: no material "
                                          r"named 'glue'; define \[materials\.glue\] in .*s\.toml"):
        load_scene(str(tmp_path / "s.toml"))


#: mu_c of scenes/square-beam-ci.toml (the square with beam rims, 0.5 mm grid) as run serially
#: on 2026-12-17 (benchmarks/square_refinement.py --scene square-beam-ci, bracket 5e-8 wide;
#: the refinement study is in benchmarks/RESULTS.md): serial and 2-rank runs reproduce it.
#: A regression value of this mesh: the beam model's threshold is not mesh-converged (finer
#: grids find a 4-fold point ever closer to mu0), which is why `square` keeps its band rim.
MU_C_BEAM_CI = -0.0104575
MU_C_BEAM_CI_TOLERANCE = 1e-6


@pytest.mark.slow
@pytest.mark.dolfinx
@pytest.mark.mpi
def test_the_square_with_beam_rims_buckles_and_switches(scene_run):
    import csv
    import json

    out = scene_run("square-beam-ci")
    assert json.loads((out / "status.json").read_text())["state"] == "complete"
    first = json.loads((out / "critical.json").read_text())[0]
    assert first["found_by"] == "inertia change" and first["kind"] == "bifurcation"
    assert first["multiplicity"] == 1
    assert abs(first["mu_c"] - MU_C_BEAM_CI) <= MU_C_BEAM_CI_TOLERANCE
    assert first["switched"]
    with open(out / "path.csv") as f:
        rows = list(csv.DictReader(f))
    assert all(int(row["negative_eigenvalues"]) == 0 for row in rows)
    # Past the switch the corner has left the dome's u_z (the stable end of the bracket) by
    # more than 0.1 mm: the saddle lifts one diagonal's corners and lowers the other's.
    (dome,) = [row for row in rows if row["kind"] == "bisection"][-1:]
    assert abs(float(rows[-1]["corner_uz_mm"]) - float(dome["corner_uz_mm"])) > 0.1
    (rim,) = json.loads((out / "run.json").read_text())["rims"]
    assert rim["model"] == "beam" and rim["EA_N"] == pytest.approx(3.0 * math.pi * 0.15**2)


@pytest.mark.dolfinx
def test_a_band_on_an_open_path_takes_the_cells_along_it():
    """A band rim on a path: the cells whose centre lies within its width of the path (a
    stiff strip inside the plate, e.g. the propeller's beam pairs), on a mesh refined there."""
    import dolfinx
    import ufl
    from mpi4py import MPI

    from hydrofold.geometry import RIM_TAG
    from hydrofold.mesh import mesh_plate

    geometry = from_table(PlateGeometry, square_with(
        {"path": [[-4.0, -3.0], [4.0, -3.0]], "width": 0.25}), "g.toml")
    geometry = replace(geometry, mesh=replace(geometry.mesh, rim_size=0.125))
    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    dx = ufl.Measure("dx", domain=plate.mesh, subdomain_data=plate.cell_tags)
    one = dolfinx.fem.Constant(plate.mesh, 1.0)
    volume = plate.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(
        dolfinx.fem.form(one * dx(RIM_TAG))))
    # A 0.5 mm wide strip (0.25 mm each side) along 8 mm, plus its rounded ends, 0.1 mm thick.
    exact = (8.0 * 0.5 + math.pi * 0.25**2) * 0.1
    assert volume == pytest.approx(exact, rel=0.15)
