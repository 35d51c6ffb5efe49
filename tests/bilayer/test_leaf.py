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
    # Each step follows the 1D model (Eq. 9) of its own stack: 0.772, 0.423, 0.238 of the
    # final curvature at 10 s. Measured on this coarse mesh (1 mm grid, one hexahedron per
    # slab): 0.717, 0.421, 0.273 (2026-12-14); the S strip's criterion, 0.06.
    for h, measured in zip(STEPS, progress):
        model = curvature(10.0, h, TOTAL - h) / curvature(3000.0, h, TOTAL - h)
        assert measured == pytest.approx(model, abs=0.06)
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
