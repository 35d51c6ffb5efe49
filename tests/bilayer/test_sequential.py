"""Sequential actuation: water uptake feeding the eigenstrain of a layered strip."""

import math

import dolfinx
import numpy as np
import pytest
from mpi4py import MPI

from hydrofold.bilayer.analytic import curvature
from hydrofold.bilayer.measure import HelixShape, Part, section_rotation
from hydrofold.bilayer.sequential import SequentialActuation
from hydrofold.geometry import Layer, MeshSize, PlateGeometry, Region, Shape
from hydrofold.mesh import mesh_plate

pytestmark = [pytest.mark.dolfinx]


def _two_halves(length: float = 8.0, size: float = 1.0) -> PlateGeometry:
    """PEGDA under the left half (51 µm) and on the right half (102 µm) of PPGDMA."""
    half = lambda sign: Shape(kind="rectangle", center=(sign * length / 4, 0.0),  # noqa: E731
                              width=length / 2, height=4.0)
    return PlateGeometry(
        name="halves", outline=Shape(kind="rectangle", width=length, height=1.0),
        layers=[Layer("bottom", "ppgdma", 0.051), Layer("middle", "ppgdma", 0.482),
                Layer("top", "ppgdma", 0.102)],
        regions=[Region(name="thin", shape=half(-1), materials={"bottom": "pegda"}),
                 Region(name="thick", shape=half(+1), materials={"top": "pegda"})],
        mesh=MeshSize(size=size, structured=True))


def test_section_rotation_of_a_rigid_rotation():
    plate = mesh_plate(_two_halves())
    strip = SequentialActuation(plate, {"left": Part((-3.5, 0.0), (-0.5, 0.0), 0.5)})
    angle = 0.3
    u = strip.solid.u
    X = strip.solid.V.tabulate_dof_coordinates()
    R = np.array([[math.cos(angle), 0, math.sin(angle)], [0, 1, 0],
                  [-math.sin(angle), 0, math.cos(angle)]])
    u.x.array[:] = ((X @ R.T) - X).ravel()
    assert section_rotation(u, (-2.0, 0.0), (1.0, 0.0), 0.5, 1.0) == pytest.approx(angle,
                                                                                 rel=1e-12)
    # Along y the fibres of this rotation about y do not turn.
    assert section_rotation(u, (-2.0, 0.0), (0.0, 1.0), 0.5, 1.0) == pytest.approx(0.0,
                                                                                 abs=1e-12)
    assert strip.curvature("left") == pytest.approx(0.0, abs=1e-12)
    strip.destroy()


# Mesh study of the next test's run (2026-12-16): the same strip, parts and times with the
# in-plane size, the hexahedra through every layer (Layer cells) and the diffusion steps
# varied, `env/run python3 benchmarks/sequential_mesh_study.py seq SIZE CELLS [STEPS]`;
# results in benchmarks/results/sequential_mesh_study.jsonl. Progress κ(30 s)/κ(3000 s),
# wall time on one rank unless said, on the 2-core machine shared with other jobs:
#   size (mm) × hexahedra per layer, diffusion steps    thin    thick    wall
#   1.0 × 1, 40 (this test)                             0.6515  0.4366     9 s
#   1.0 × 2, 40                                         0.6479  0.4295    17 s
#   1.0 × 4, 40                                         0.6492  0.4268    29 s
#   1.0 × 4, 160                                        0.6516  0.4281    69 s
#   0.5 × 1, 40                                         0.6416  0.4350    39 s
#   0.5 × 2, 40                                         0.6460  0.4125   100 s
#   0.5 × 4, 40                                         0.6489  0.4115   338 s (2 ranks)
#   0.25 × 1, 40                                        0.6402  0.4337   134 s
#   0.25 × 2, 40                                        0.6451  0.4094   339 s
#   converged (below)                                   0.6534  0.4061
#     its uncertainty U                                 0.0100  0.0068
#   Eq. 9                                               0.6880  0.3936
# One hexahedron through the 102 µm PEGDA hides the in-plane error of the thick half
# (1 → 0.25 mm: -0.003 at one hexahedron, -0.020 at two). Converged: the 0.25 × 2 run
# plus what each refinement has left, by Richardson with order 1 (the observed in-plane
# orders at two hexahedra are 1.1 and 2.5): in-plane from the 0.5/0.25 pair, through the
# thickness from 2 → 4 hexahedra at 0.5, in time from 40 → 160 implicit Euler steps; the
# corrections are taken to add, U is the sum of their sizes. The tolerances, rounded up
# to 0.005:
#   discretisation of this mesh, |coarse − converged| + U:  0.015   0.040
#   modelling gap, |converged − Eq. 9| + U:                  0.045   0.020
# The gap is what the 1D model leaves out (free ends, the halves' junction, the strip's
# width with ν = 0.49, finite strain); not separated further. A change of the material
# (TABLE1) or of the diffusion/elasticity redoes the study.
MESH_STUDY = {"thin": (0.6534, 0.015, 0.045),  # (converged progress, discretisation, gap)
              "thick": (0.4061, 0.040, 0.020)}


def test_thin_half_bends_first_and_the_halves_bend_apart():
    plate = mesh_plate(_two_halves(), MPI.COMM_WORLD)
    strip = SequentialActuation(plate, {"thin": Part((-3.5, 0.0), (-0.5, 0.0), 0.5),
                                        "thick": Part((0.5, 0.0), (3.5, 0.0), 0.5)})
    early = strip.advance_to(30.0).curvatures
    final = strip.advance_to(3000.0).curvatures
    # Opposite faces: opposite signs; at 30 s the thin half is much nearer its final shape.
    assert early["thin"] * early["thick"] < 0 and final["thin"] * final["thick"] < 0
    progress = {k: early[k] / final[k] for k in early}
    assert 0 < progress["thick"] < progress["thin"] < 1
    # Each half against the converged FEM of this run, to this mesh's discretisation error,
    # and the converged FEM against the 1D model (Eq. 9) of the half's stack, to the
    # modelling gap (see MESH_STUDY).
    model = {"thin": curvature(30.0, 0.051, 0.584) / curvature(3000.0, 0.051, 0.584),
             "thick": curvature(30.0, 0.102, 0.533) / curvature(3000.0, 0.102, 0.533)}
    for half in ("thin", "thick"):
        converged, discretisation, gap = MESH_STUDY[half]
        assert progress[half] == pytest.approx(converged, abs=discretisation)
        assert model[half] == pytest.approx(converged, abs=gap)
    strip.destroy()


def _wrap_onto_helix(X: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Positions of reference points X (n, 3) of a strip along x wrapped without strain
    onto the rod whose frame turns at the constant rate k = (twist, bending, in-plane) per
    mm in its own axes: x = r(X) + D(X) (0, Y, Z), D(s) = exp(s K), r' = D e_x."""
    w = np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    K2 = K @ K
    s = X[:, 0][:, None, None]
    D = np.eye(3) + np.sin(w * s) / w * K + (1 - np.cos(w * s)) / w**2 * K2  # Rodrigues
    integral = s * np.eye(3) + (1 - np.cos(w * s)) / w**2 * K + (s - np.sin(w * s) / w) / w**2 * K2
    local = np.column_stack([np.zeros(len(X)), X[:, 1], X[:, 2]])
    return integral[:, :, 0] + np.einsum("nij,nj->ni", D, local)


def test_bending_and_twist_of_a_strip_wrapped_onto_a_helix():
    geometry = PlateGeometry(name="ribbon", outline=Shape(kind="rectangle", width=14.0,
                                                          height=2.0),
                             layers=[Layer("a", "ppgdma", 0.2), Layer("b", "ppgdma", 0.1)],
                             mesh=MeshSize(size=0.5, structured=True))
    plate = mesh_plate(geometry, MPI.COMM_WORLD)
    V = dolfinx.fem.functionspace(plate.mesh, ("Lagrange", 2, (3,)))
    u = dolfinx.fem.Function(V)
    X = V.tabulate_dof_coordinates()
    k = np.array([0.3, 0.4, 0.0])  # twist, bending (1/mm): 6 rad over the part
    u.x.array[:] = (_wrap_onto_helix(X, k) - X).ravel()
    part = Part((-6.0, 0.0), (6.0, 0.0), half_width=1.0)
    # The fit's remainder is O((|k| slab)^4): measured 4.0e-6 (2026-12-14).
    assert part.rates(u) == pytest.approx(k, abs=1e-5)
    helix = part.helix(u)
    exact = HelixShape(bending=0.4, twist=0.3)
    assert helix.stretch == pytest.approx(1.0, abs=1e-5)  # measured 5.2e-6
    for name in ("radius", "pitch", "angle"):
        assert getattr(helix, name) == pytest.approx(getattr(exact, name), rel=5e-5)
    # The formulas, independently: one turn of the centre line (y = 0, z = 0) rises by the
    # pitch along the Darboux vector and stays at the radius from the helix axis.
    w = np.linalg.norm(k)
    s = np.linspace(0.0, 2 * np.pi / w, 401)
    line = _wrap_onto_helix(np.column_stack([s, 0 * s, 0 * s]), k)
    axis = k / w  # D(s) k = k: the axis in the frame at s = 0, the identity
    assert np.dot(line[-1] - line[0], axis) == pytest.approx(exact.pitch, rel=1e-12)
    across = line[:-1] - np.outer(line[:-1] @ axis, axis)
    radii = np.linalg.norm(across - across.mean(axis=0), axis=1)
    assert radii == pytest.approx(exact.radius, rel=1e-9)
    assert exact.angle == pytest.approx(math.degrees(math.atan2(0.4, 0.3)), rel=1e-12)
    # The fibre-rotation curvature of a part misses the twist (and is then not the bending).
    assert abs(part.curvature(u) - k[1]) > 0.05
