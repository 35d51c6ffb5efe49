"""Water uptake on the plate model (hydrofold.bilayer.plate_water): where each PEGDA layer
is wet, and a narrow strip's curvature through time against the 1D model (Eq. 9)."""

import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, curvature, mean_relative_concentration
from hydrofold.bilayer.layers import LayerMaterials, wet_layers
from hydrofold.bilayer.plate_water import PlateActuation
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Shape, Slice

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]

H1, H2 = 0.051, 0.584


def test_each_pegda_layer_is_wet_at_its_outer_face_or_both():
    """ξ = 1 at the wet face and 0 at the dry one (or the middle when both are wet); a PEGDA
    layer inside the stack, or whose face is not wet, is refused by name."""
    gauss, _ = np.polynomial.legendre.leggauss(3)
    stack = [Slice("pegda", 0.0, 0.1), Slice("ppgdma", 0.1, 0.5), Slice("pegda", 0.5, 0.6)]
    bottom, top = wet_layers(stack, 0.6, 3, ["top", "bottom"])
    assert bottom.points.tolist() == [0, 1, 2] and top.points.tolist() == [6, 7, 8]
    np.testing.assert_allclose(bottom.xi, 0.5 * (1 - gauss))  # wet at z = 0
    np.testing.assert_allclose(top.xi, 0.5 * (1 + gauss))  # wet at z = 0.6
    assert bottom.length == pytest.approx(0.1) and top.length == pytest.approx(0.1)
    (whole,) = wet_layers([Slice("pegda", 0.0, 0.2)], 0.2, 3, ["top", "bottom"])
    np.testing.assert_allclose(whole.xi, np.abs(gauss))
    assert whole.length == pytest.approx(0.1)
    (two,) = wet_layers([Slice("ppgdma", 0.0, 0.5), Slice("pegda", 0.5, 0.55),
                         Slice("pegda", 0.55, 0.6)], 0.6, 3, ["top", "bottom"])
    assert two.points.tolist() == [3, 4, 5, 6, 7, 8]  # adjacent PEGDA slices: one layer
    np.testing.assert_allclose(two.xi, np.r_[0.25 * (1 + gauss), 0.5 + 0.25 * (1 + gauss)])
    assert two.length == pytest.approx(0.1)
    with pytest.raises(ValueError, match="touches no wet face"):
        wet_layers(stack, 0.6, 3, ["top"])
    with pytest.raises(ValueError, match="touches no wet face"):
        wet_layers([Slice("ppgdma", 0.0, 0.1), Slice("pegda", 0.1, 0.2),
                    Slice("ppgdma", 0.2, 0.3)], 0.3, 3, ["top", "bottom"])


def test_a_narrow_strip_on_the_plate_follows_eq9_through_time():
    """A 20 × 0.635 mm strip, 51 µm PEGDA on 584 µm PPGDMA, swelling 400 times less than
    the paper's (small strain: the linear model is exact): its curvature (circle fit of the
    centre line) and the PEGDA's mean water within 0.3 % of Eqs. (9) and (3) from 2 s, when
    the water is still in a 7 µm boundary layer, to 600 s."""
    from hydrofold.plate import mesh_midsurface
    from hydrofold.problem import build_plate_problem
    from hydrofold.scene import Support
    from hydrofold.solver.settings import PlateSettings

    material = TABLE1.replace(Omega=TABLE1.Omega / 400)
    geometry = PlateGeometry(
        name="strip", outline=Shape(kind="rectangle", width=20.0, height=0.635),
        layers=[Layer("passive", "ppgdma", H2), Layer("active", "pegda", H1)],
        mesh=MeshSize(size=1.0, structured=False))
    problem = build_plate_problem(mesh_midsurface(geometry, MPI.COMM_WORLD),
                                  LayerMaterials.of(TABLE1).by_name(), Support(kind="rigid"),
                                  "test_plate_water_", settings=PlateSettings(z_points=4))
    actuation = PlateActuation(problem, ["top", "bottom"], material=material)
    solid = actuation.solid
    V, dofs = solid.W.sub(0).collapse()
    X = V.tabulate_dof_coordinates()[:V.dofmap.index_map.size_local, :2]
    line = np.abs(X[:, 1]) < 1e-9
    comm = MPI.COMM_WORLD
    try:
        for t in (2.0, 20.0, 600.0):
            record = actuation.advance_to(t)
            u = solid.u.x.array[dofs].reshape(-1, 3)[:len(X)]
            x = np.concatenate(comm.allgather(X[line, 0] + u[line, 0]))
            z = np.concatenate(comm.allgather(u[line, 2]))
            c = np.linalg.lstsq(np.column_stack([x, z, np.ones_like(x)]), -(x**2 + z**2),
                                rcond=None)[0]
            kappa = 1 / np.sqrt(c[0] ** 2 / 4 + c[1] ** 2 / 4 - c[2])
            assert kappa == pytest.approx(curvature(t, H1, H2, material), rel=3e-3), t
            assert record.mean_concentration == pytest.approx(
                material.C0 * mean_relative_concentration(material.D * t / H1**2), rel=1e-12)
    finally:
        actuation.destroy()
