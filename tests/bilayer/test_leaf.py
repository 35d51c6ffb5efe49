"""Graded PEGDA (the leaf of Fig. 6C): the thin end curls first, the thick end furthest."""

from pathlib import Path

import dolfinx
import pytest
import ufl

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import Part
from hydrofold.bilayer.sequential import SequentialActuation
from hydrofold.geometry import (
    Layer,
    MeshSize,
    PlateGeometry,
    Region,
    Shape,
    load_geometry,
)
from hydrofold.mesh import mesh_plate

pytestmark = [pytest.mark.dolfinx]

LEAF = Path(__file__).parents[2] / "geometries" / "leaf.toml"
STEPS = (0.025, 0.051, 0.102)  # PEGDA (mm), thin end first
TOTAL = 0.635  # mm


def _graded_strip(step: float = 4.0) -> PlateGeometry:
    """A 1 mm wide PPGDMA strip with PEGDA 25, 51, 102 µm on top, in steps of ``step`` mm
    along x (slabs of 25, 26 and 51 µm turned to PEGDA from the top down)."""
    slabs = [Layer("support", "ppgdma", TOTAL - STEPS[-1]), Layer("s3", "ppgdma", 0.051),
             Layer("s2", "ppgdma", 0.026), Layer("s1", "ppgdma", 0.025)]
    regions = [Region(name=f"step{k}", shape=Shape(kind="rectangle", center=((k - 1) * step, 0.0),
                                                   width=step, height=2.0),
                      materials={f"s{j}": "pegda" for j in range(1, k + 2)})
               for k in range(3)]
    return PlateGeometry(name="graded", outline=Shape(kind="rectangle", width=3 * step,
                                                      height=1.0),
                         layers=slabs, regions=regions, mesh=MeshSize(size=1.0, structured=True))


# Mesh study of the next test's run (2026-12-16): the same strip, parts and times with the
# in-plane size, the hexahedra through every slab (Layer cells) and the diffusion steps
# varied, `env/run python3 benchmarks/sequential_mesh_study.py leaf SIZE CELLS [STEPS]`;
# results in benchmarks/results/sequential_mesh_study.jsonl. Progress κ(10 s)/κ(3000 s),
# wall time on one rank unless said, on the 2-core machine shared with other jobs:
#   size (mm) × hexahedra per slab, diffusion steps    25 µm   51 µm   102 µm   wall
#   1.0 × 1, 40 (this test)                             0.7168  0.4208  0.2734    25 s
#   1.0 × 2, 40                                         0.7220  0.4215  0.2755    56 s
#   1.0 × 4, 40                                         0.7226  0.4208  0.2753   102 s
#   1.0 × 4, 160                                        0.7264  0.4222  0.2762   112 s
#   0.5 × 1, 40                                         0.7158  0.4162  0.2674   100 s
#   0.5 × 2, 40                                         0.7207  0.4178  0.2701   217 s
#   0.25 × 1, 40                                        0.7146  0.4131  0.2648   675 s
#   converged (below)                                   0.7246  0.4121  0.2656
#     its uncertainty U                                 0.0086  0.0094  0.0070
#   Eq. 9                                               0.7716  0.4233  0.2382
# Converged: the 0.5 × 2 run plus what each refinement has left, by Richardson with order
# 1 (the observed in-plane orders are -0.3 to 1.2: not yet asymptotic): in-plane from the
# 0.5/0.25 pair at one hexahedron (the 1 → 0.5 change is the same within 0.001 at two),
# through the thickness from 2 → 4 hexahedra, in time from 40 → 160 implicit Euler steps;
# the corrections are taken to add, U is the sum of their sizes. The tolerances, rounded
# up to 0.005:
#   discretisation of this mesh, |coarse − converged| + U:  0.020   0.020   0.015
#   modelling gap, |converged − Eq. 9| + U:                  0.060   0.025   0.035
# The gap is what the 1D model leaves out (the strip's free ends and width with ν = 0.49,
# finite strain); not separated further. A change of the material (TABLE1) or of the
# diffusion/elasticity redoes the study.
MESH_STUDY = {  # PEGDA thickness: (converged progress, discretisation, modelling gap)
    0.025: (0.7246, 0.020, 0.060), 0.051: (0.4121, 0.020, 0.025),
    0.102: (0.2656, 0.015, 0.035)}


@pytest.mark.slow
def test_thin_end_curls_first_and_the_thick_end_furthest():
    plate = mesh_plate(_graded_strip())
    parts = {h: Part((4.0 * k - 5.5, 0.0), (4.0 * k - 2.5, 0.0), 0.5)
             for k, h in enumerate(STEPS)}
    strip = SequentialActuation(plate, parts)
    early = strip.advance_to(10.0).curvatures
    final = strip.advance_to(3000.0).curvatures
    progress = [early[h] / final[h] for h in STEPS]
    bending = [final[h] for h in STEPS]
    # All on the same side; the thinner the PEGDA, the nearer its final shape at 10 s, and
    # the less it finally bends (Eq. 10: 0.145, 0.238, 0.347 1/mm).
    assert all(k > 0 for k in early.values()) and all(k > 0 for k in bending)
    assert progress[0] > progress[1] > progress[2]
    assert bending[0] < bending[1] < bending[2]
    # At 10 s the thin end also leads in curvature itself: it curls first.
    assert early[STEPS[0]] > early[STEPS[1]] > early[STEPS[2]]
    # Each step against the converged FEM of this run, to this mesh's discretisation error,
    # and the converged FEM against the 1D model (Eq. 9) of the step's own stack, to the
    # modelling gap (see MESH_STUDY).
    for h, measured in zip(STEPS, progress):
        converged, discretisation, gap = MESH_STUDY[h]
        assert measured == pytest.approx(converged, abs=discretisation)
        model = curvature(10.0, h, TOTAL - h) / curvature(3000.0, h, TOTAL - h)
        assert model == pytest.approx(converged, abs=gap)
    strip.destroy()


def test_leaf_file_grades_the_pegda_in_four_steps():
    """geometries/leaf.toml: PEGDA 25, 51, 76, 102 µm over four 5 mm steps of the ellipse."""
    plate = mesh_plate(load_geometry(LEAF))
    dx = ufl.Measure("dx", domain=plate.mesh, subdomain_data=plate.cell_tags)
    one = dolfinx.fem.Constant(plate.mesh, 1.0)
    volume = plate.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(
        one * dx(tuple(plate.materials["pegda"])))))
    # Area of the ellipse (a = 10, b = 2 mm) between x0 and x1, times that step's PEGDA.
    area = lambda x0, x1: 2 * 2.0 / 10.0 * (_segment(x1) - _segment(x0))  # noqa: E731
    expected = sum(area(x0, x0 + 5.0) * h
                   for x0, h in zip((-10.0, -5.0, 0.0, 5.0), (0.025, 0.051, 0.076, 0.102)))
    # The mesh's ellipse is a polygon: measured −0.17 % at the 0.5 mm default (2026-12-14).
    assert volume == pytest.approx(expected, rel=3e-3)


def _segment(x: float, a: float = 10.0) -> float:
    """∫_{-a}^{x} sqrt(a² − s²) ds."""
    import math

    return 0.5 * (x * math.sqrt(a * a - x * x) + a * a * math.asin(x / a)) + math.pi * a * a / 4
