"""3D eigenstrain FEM of a PEGDA/PPGDMA strip against the analytic bilayer model (Eqs. 9, 10).

Eqs. (9)–(10) are small-strain beam formulas. With swelling small enough for them to hold
(Ω reduced so that λs − 1 < 1e-3) the FEM must match them within 3 %: the equilibrium and two
times of the transient (λs(z, t) of Eq. 3 put on the quadrature points). At the paper's
swelling (λs = 1.206) the FEM curvature is 30 % above Eq. (10) (25–35 % above Eq. 9 in the
transient), the finite-strain gap of hydrofold/bilayer/strip_fem.py: the 1D finite-strain arc
of the same materials (hydrofold/bilayer/arc.py) brackets it, and the ratio FEM / Eq. (10) is
asserted at its measured 1.300, within the mesh study's spread.
"""

import dolfinx
import numpy as np
import pytest
import ufl
from mpi4py import MPI

from hydrofold.bilayer.analytic import TABLE1, curvature, final_curvature, swelling_stretch_profile
from hydrofold.bilayer.arc import finite_strain_arc
from hydrofold.bilayer.layers import LayerMaterials
from hydrofold.bilayer.strip_fem import BilayerStripFEM, StripGeometry
from hydrofold.energy import EigenstrainConstants, eigenstrain_energy_density
from hydrofold.materials import EigenstrainParameters

pytestmark = [pytest.mark.dolfinx]

H1, H2 = 0.051, 0.584  # mm: the paper's 51 µm PEGDA on 0.635 mm in total
#: Table 1 with Ω/400: λs − 1 = 6.3e-4 at equilibrium, the small-strain regime of Eqs. 9–10.
SMALL = TABLE1.replace(Omega=TABLE1.Omega / 400)
TIMES = (5.0, 20.0, 60.0)  # s: κ(t)/κ(∞) = 0.27, 0.53 and 0.83
#: CI meshes. At the paper's swelling the interior curvature of size 0.25 with 2 / 4 cells
#: through the layers is within 0.3 % of size 0.125 (+0.12 %) and 4 / 8 cells (−0.22 %).
NARROW = StripGeometry(length=10.0, size=0.25)
SHORT = StripGeometry(length=5.0, size=0.25)


def _rel(a: float, b: float) -> float:
    return abs(a / b - 1.0)


# -- the eigenstrain material ---------------------------------------------------------------
@pytest.mark.mpi
@pytest.mark.parametrize("as_field", [False, True])
def test_free_swelling_is_stress_free(as_field):
    """F = λs I with λs uniform is stationary (residual ~ 0) and has zero energy."""
    mesh = dolfinx.mesh.create_box(MPI.COMM_WORLD, [np.zeros(3), np.ones(3)], [2, 2, 2],
                                   dolfinx.mesh.CellType.hexahedron)
    lam = 1.2
    if as_field:
        import basix.ufl

        Q = dolfinx.fem.functionspace(mesh, basix.ufl.quadrature_element(
            mesh.basix_cell(), value_shape=(), scheme="default", degree=4))
        stretch = dolfinx.fem.Function(Q)
        stretch.x.array[:] = lam
    else:
        stretch = dolfinx.fem.Constant(mesh, lam)
    c = EigenstrainConstants(mesh, EigenstrainParameters(E=27.0, nu=0.49), stretch)
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    u.interpolate(lambda x: (lam - 1.0) * x)
    dx = ufl.dx(metadata={"quadrature_degree": 4})
    energy = eigenstrain_energy_density(ufl.Identity(3) + ufl.grad(u), c) * dx
    residual = dolfinx.fem.assemble_vector(
        dolfinx.fem.form(ufl.derivative(energy, u, ufl.TestFunction(V))))
    residual.scatter_reverse(dolfinx.la.InsertMode.add)
    norm = np.sqrt(mesh.comm.allreduce(np.sum(residual.array[:V.dofmap.index_map.size_local
                                                              * 3] ** 2)))
    assert norm < 1e-12 * 27.0
    total = mesh.comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(energy)))
    assert abs(total) < 1e-12
    # The residual is not zero for a stretch other than the eigenstretch.
    u.interpolate(lambda x: 0.9 * (lam - 1.0) * x)
    residual = dolfinx.fem.assemble_vector(
        dolfinx.fem.form(ufl.derivative(energy, u, ufl.TestFunction(V))))
    assert mesh.comm.allreduce(np.abs(residual.array).max(), op=MPI.MAX) > 1e-3


@pytest.mark.mpi
def test_eigenstretch_must_be_a_constant_or_a_function():
    mesh = dolfinx.mesh.create_unit_cube(MPI.COMM_WORLD, 1, 1, 1)
    with pytest.raises(TypeError, match="fem.Constant or a fem.Function"):
        EigenstrainConstants(mesh, EigenstrainParameters(E=27.0, nu=0.49), 1.2)
    with pytest.raises(ValueError, match="stretch"):
        EigenstrainParameters(E=27.0, nu=0.49, stretch=0.0)


# -- small swelling: the FEM against Eqs. 10 and 9 ------------------------------------------
@pytest.fixture(scope="module")
def small_swelling():
    """The narrow strip at SMALL's equilibrium, then from dry through the transient."""
    materials = LayerMaterials.of(SMALL)
    uniform = BilayerStripFEM(NARROW, materials, prefix="stripfem_small_eq_")
    assert uniform.solve_to(SMALL.equilibrium_stretch, steps=1).converged
    equilibrium = uniform.measure()
    uniform.destroy()
    transient = BilayerStripFEM(NARROW, materials, field=True, prefix="stripfem_small_t_")
    history = {}
    for t in TIMES:
        values = transient.profile_values(lambda x, t=t: swelling_stretch_profile(x, t, H1, SMALL))
        assert transient.solve_to(values, steps=1).converged
        history[t] = transient.measure()
    transient.destroy()
    return equilibrium, history


@pytest.mark.mpi
def test_small_swelling_equilibrium_matches_eq10(small_swelling):
    equilibrium, _ = small_swelling
    expected = final_curvature(H1, H2, SMALL.E1, SMALL.E2, SMALL.equilibrium_stretch)
    # Measured: end +0.95 % (the free ends' boundary layers, ∝ 1/length), interior +0.10 %,
    # circle fit +0.07 %.
    for key in ("end", "interior", "circle_fit"):
        assert _rel(equilibrium[key], expected) < 0.03, (key, equilibrium[key] / expected)


@pytest.mark.mpi
@pytest.mark.parametrize("t", TIMES)
def test_small_swelling_transient_matches_eq9(small_swelling, t):
    _, history = small_swelling
    expected = curvature(t, H1, H2, SMALL)
    # Measured at 5 / 20 / 60 s: end +1.5 % / +1.1 % / +1.0 %, interior +0.10 % / +0.07 %
    # / +0.08 %.
    for key in ("end", "interior"):
        assert _rel(history[t][key], expected) < 0.03, (key, history[t][key] / expected)


# -- the paper's swelling: finite strain ----------------------------------------------------
@pytest.fixture(scope="module")
def paper_swelling():
    model = BilayerStripFEM(SHORT, LayerMaterials.of(TABLE1), prefix="stripfem_paper_")
    assert model.solve_to(TABLE1.equilibrium_stretch, steps=4).converged
    result = model.measure()
    model.destroy()
    return result


def test_paper_swelling_lies_between_the_finite_strain_arc_limits(paper_swelling):
    """The 1D arc of the same materials with the width stretch free in each fibre (narrow
    limit) and linear through the thickness (plate limit) bracket the 3D strip's curvature."""
    materials = LayerMaterials.of(TABLE1)
    lam = TABLE1.equilibrium_stretch
    free = finite_strain_arc(H1, H2, materials, lam, width="free").curvature
    plate = finite_strain_arc(H1, H2, materials, lam, width="plate").curvature
    # Measured, × Eq. 10: free 1.256 < FEM 1.300 < plate 1.351.
    assert free < paper_swelling["interior"] < plate


def test_paper_swelling_is_1_300_times_eq10(paper_swelling):
    """Finite strain: the swollen PEGDA carries λs³ ψ(Fe) (thicker by λs, stress per dry area
    ≈ λs² σ), which Eq. (10) ignores, so at λs = 1.206 the FEM bends 1.300 × Eq. (10), not
    within the 3 % of the small-strain regime. Measured on SHORT, one rank: 1.30015
    (2026-12-16; the 20 mm strip of benchmarks/bilayer_strip_fem.py: 1.300). Tolerance
    ±0.005: by the mesh study quoted at the CI meshes above, this mesh's interior curvature
    is within 0.3 % (0.004 in the ratio) of those of size 0.125 and of 4 / 8 cells, so the
    assertion holds for the converged ratio, not just this mesh's; losing a finite-strain
    effect moves it by ≥ 0.04 (1.256 for free fibres, 0.973 without λs³:
    hydrofold/bilayer/arc.py)."""
    expected = final_curvature(H1, H2, TABLE1.E1, TABLE1.E2, TABLE1.equilibrium_stretch)
    assert paper_swelling["interior"] / expected == pytest.approx(1.300, abs=0.005)
