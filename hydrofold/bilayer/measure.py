"""What is measured on a deformed bilayer: section fits, surface fits and helix shapes.

Every function here reads a displacement Function (mm) at the nodes this rank owns
(:func:`owned_nodes`) and is collective: the fits sum over the ranks and return the same value
on every rank. Units: mm, rad, 1/mm.

**Sections.** A section is the slab of reference nodes around a point of the plane, normal to
an in-plane unit vector e (s = (X − origin)·e along it, Y = (X − origin)·n across it,
n = ẑ × e, Z from the bottom face). Its deformed nodes are fitted by a map of (s, Y, Z)
(:func:`section_frame`), whose Z column is the deformed thickness fibre f = ∂x/∂Z.

**Sign convention of a section rotation** (:func:`section_rotation`, the one used everywhere:
the strip's rotation profile, :meth:`Part.curvature`): θ = atan2(f·e, f·ẑ), the angle from
+z to the fibre, positive when the fibre tips towards +e, i.e. a right-handed rotation about
n = ẑ × e (for e = +x: about +y, the top of the section leaning towards +x). Along a band,
dθ/ds > 0 where the top face is the convex one, the sign of Eqs. (9)–(10) for PEGDA on top
(it swells, so the band curls away from it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.transform import Rotation

if TYPE_CHECKING:
    import dolfinx

#: How far (mm) outside a section's slab a node may lie and still belong to it.
NODE_TOLERANCE = 1e-9
#: Order in s of the section fits behind :meth:`Part.rates` (cubic: exact to O((κ slab)⁴)).
FRAME_FIT_ORDER = 3
#: Largest condition number of a higher-order section fit's normal matrix (in σ = 2s/slab)
#: before :func:`section_frame` falls back to a lower order in s.
MAX_FIT_CONDITION = 1e6


def owned_nodes(V: dolfinx.fem.FunctionSpace, u: dolfinx.fem.Function | None = None
                ) -> tuple[np.ndarray, np.ndarray | None]:
    """Reference coordinates (n × 3, mm) of the dof nodes of ``V`` this rank owns and, with
    ``u`` (a Function on ``V``), its values there (n × block size: for a displacement, n × 3
    in mm); None without ``u``. Ghost nodes are left out, so a sum over the ranks counts
    every node once."""
    n = V.dofmap.index_map.size_local
    X = V.tabulate_dof_coordinates()[:n]
    if u is None:
        return X, None
    return X, u.x.array.reshape(-1, V.dofmap.index_map_bs)[:n]


# -- sections ---------------------------------------------------------------------------------
def section_frame(u: dolfinx.fem.Function, origin, direction, half_width: float,
                  slab: float, order: int = 1, tolerance: float = NODE_TOLERANCE
                  ) -> np.ndarray:
    """Deformed directors (3, 3) of the section through ``origin`` (x, y in mm) normal to the
    in-plane unit vector e = ``direction``: columns ∂x/∂s, ∂x/∂Y, ∂x/∂Z at s = Y = Z = 0
    (global components, dimensionless; s, Y, Z as in the module docstring).

    The deformed nodes of the slab |s| ≤ slab/2, |Y| ≤ half_width (mm, each within
    ``tolerance``) are fitted (least squares) by an affine map of (s, Y, Z) (``order`` 1),
    or by one affine in (Y, Z) and a polynomial of degree ``order`` in s, so that bending and
    twist along the slab neither tilt nor shorten the directors (falling back to lower
    orders where the slab's nodes cannot carry it). ``slab`` = 0: the nodes of the plane
    s = 0 only, fitted affine in (Y, Z), and ∂x/∂s is not measured (NaN); ``half_width`` = 0:
    the nodes of the line Y = 0 only, and ∂x/∂Y is NaN. Collective; the same value on every
    rank."""
    V = u.function_space
    X, displacement = owned_nodes(V, u)
    e, n = _in_plane_basis(direction)
    rel = X - np.array([origin[0], origin[1], 0.0])
    chosen = ((np.abs(rel @ e) <= 0.5 * slab + tolerance)
              & (np.abs(rel @ n) <= half_width + tolerance))
    Y, Z = rel[chosen] @ n, X[chosen, 2]
    deformed = X[chosen] + displacement[chosen]
    across = np.column_stack([np.ones_like(Z), Y, Z] if half_width > 0 else
                             [np.ones_like(Z), Z])
    sigma = rel[chosen] @ e / (0.5 * slab) if slab > 0 else None
    for k in range(order, 0, -1) if slab > 0 else (0,):
        basis = _section_basis(across, sigma, k)
        normal = V.mesh.comm.allreduce(basis.T @ basis)
        if np.linalg.matrix_rank(normal) == basis.shape[1] and (
                k <= 1 or np.linalg.cond(normal) < MAX_FIT_CONDITION):
            rhs = V.mesh.comm.allreduce(basis.T @ deformed)
            return _directors(np.linalg.solve(normal, rhs), across.shape[1], k, slab)
    raise ValueError(f"too few nodes for a section at {origin} (slab {slab} mm, half width "
                     f"{half_width} mm)")


def _section_basis(across: np.ndarray, sigma: np.ndarray | None, k: int) -> np.ndarray:
    """Columns of the section fit of order ``k`` in σ: ``across`` (1, [Y,] Z), then σ (k = 1)
    or σ^j × ``across`` for j = 1 … k."""
    if k == 0:
        return across
    if k == 1:
        return np.column_stack([across, sigma])
    return np.hstack([(sigma**j)[:, None] * across for j in range(k + 1)])


def _directors(coefficients: np.ndarray, m: int, k: int, slab: float) -> np.ndarray:
    """[∂x/∂s, ∂x/∂Y, ∂x/∂Z] from the fit's coefficients (rows as in :func:`_section_basis`,
    ``m`` columns across: 1, Y, Z or 1, Z), NaN where the fit has no such column."""
    frame = np.full((3, 3), np.nan)
    frame[:, 2] = coefficients[m - 1]
    if m == 3:
        frame[:, 1] = coefficients[1]
    if k >= 1:
        frame[:, 0] = coefficients[m] / (0.5 * slab)  # ∂x/∂σ → ∂x/∂s
    return frame


def _in_plane_basis(direction) -> tuple[np.ndarray, np.ndarray]:
    """The unit vector e along ``direction`` and n = z × e (3D, in the plane z = 0)."""
    e = np.array([direction[0], direction[1], 0.0]) / np.hypot(direction[0], direction[1])
    return e, np.array([-e[1], e[0], 0.0])


def section_rotation(u: dolfinx.fem.Function, origin, direction, half_width: float,
                     slab: float, tolerance: float = NODE_TOLERANCE) -> float:
    """Rotation θ (rad) of the material's thickness fibres at the section of
    :func:`section_frame`: θ = atan2(f·e, f·ẑ) with f its fitted ∂x/∂Z, positive from +z
    towards +e, a right-handed rotation about n = ẑ × e (the convention of the module
    docstring). Collective."""
    fibre = section_frame(u, origin, direction, half_width, slab, tolerance=tolerance)[:, 2]
    e, _ = _in_plane_basis(direction)
    return float(np.arctan2(fibre @ e, fibre[2]))


# -- bands: bending, twist and the helix they make --------------------------------------------
@dataclass(frozen=True)
class HelixShape:
    """A band bent at the rate κ (about its width direction n) and twisted at the rate τ
    (about its axis e), both per unit reference length (1/mm), with no in-plane curvature: a
    line along it stretched by λ is a helix (a circle for τ = 0, a straight line for κ = 0;
    τ < 0: left-handed)."""

    bending: float  # κ, 1/mm
    twist: float  # τ, 1/mm
    stretch: float = 1.0  # λ, deformed over reference length of the line

    @property
    def radius(self) -> float:
        """Helix radius λ|κ|/(κ² + τ²) (mm)."""
        return self.stretch * abs(self.bending) / (self.bending**2 + self.twist**2)

    @property
    def pitch(self) -> float:
        """Rise per turn along the helix axis, 2πλ|τ|/(κ² + τ²) (mm)."""
        return 2 * np.pi * self.stretch * abs(self.twist) / (self.bending**2 + self.twist**2)

    @property
    def angle(self) -> float:
        """Angle (degrees) between the centre line and the helix axis, atan(|κ|/|τ|)."""
        return float(np.degrees(np.arctan2(abs(self.bending), abs(self.twist))))


@dataclass(frozen=True)
class Part:
    """A straight band of the plate (mm): from ``start`` to ``end``, ``half_width`` wide on
    each side; its curvature is the bending about the band's in-plane normal."""

    start: tuple[float, float]
    end: tuple[float, float]
    half_width: float
    spacing: float = 0.5  # mm between the sections; each fits the nodes within ±spacing

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.subtract(self.end, self.start)))

    def _sections(self, u: dolfinx.fem.Function, measure: Callable, **options) -> list:
        """``measure(u, origin, direction, half_width, slab, **options)`` at evenly spaced
        stations from start to end, at most ``spacing`` apart."""
        p0, p1 = np.asarray(self.start, float), np.asarray(self.end, float)
        count = max(2, int(np.ceil(self.length / self.spacing)) + 1)
        return [measure(u, p0 + s * (p1 - p0), p1 - p0, self.half_width, 2 * self.spacing,
                        **options) for s in np.linspace(0.0, 1.0, count)]

    def curvature(self, u: dolfinx.fem.Function) -> float:
        """Total fibre rotation (:func:`section_rotation`, e from start to end) from start to
        end per unit reference length (1/mm), unwrapped section by section (a part may curl
        past half a turn): positive where the top face is convex."""
        rotations = np.unwrap(self._sections(u, section_rotation))
        return float(rotations[-1] - rotations[0]) / self.length

    def rates(self, u: dolfinx.fem.Function) -> np.ndarray:
        """Mean rotation rates of the band's frame per unit reference length (1/mm), in the
        band's own axes: (twist about e, bending about n, in-plane curvature about the
        normal). Each section's frame is that of its fitted cross-section directors ∂x/∂Y,
        ∂x/∂Z (:func:`_director_frame`); the rates sum the rotation vectors between
        neighbouring sections, so they hold for any large rotation (a helix: :meth:`helix`).
        """
        return _rates([_director_frame(F) for F in self._directors(u)], self.length)

    def _directors(self, u: dolfinx.fem.Function) -> list[np.ndarray]:
        return self._sections(u, section_frame, order=FRAME_FIT_ORDER)

    def helix(self, u: dolfinx.fem.Function) -> HelixShape:
        """The helix of the band's mean bending and twist rates and of its centre line on the
        bottom face (Y = Z = 0), whose mean stretch λ sets the radius and pitch."""
        directors = self._directors(u)
        twist, bending, _ = _rates([_director_frame(F) for F in directors], self.length)
        stretch = np.mean([np.linalg.norm(F[:, 0]) for F in directors])
        return HelixShape(float(bending), float(twist), float(stretch))


def _rates(frames: list[np.ndarray], length: float) -> np.ndarray:
    """Sum of the rotation vectors between neighbouring frames, each in the earlier one's axes,
    over ``length`` (mm): rotation per unit length (1/mm)."""
    steps = [Rotation.from_matrix(a.T @ b).as_rotvec() for a, b in zip(frames, frames[1:])]
    return np.sum(steps, axis=0) / length


def _director_frame(F: np.ndarray) -> np.ndarray:
    """Rotation (3, 3) of a section from its directors F = [∂x/∂s, ∂x/∂Y, ∂x/∂Z]: the
    rotation factor (polar decomposition) of [a × b, a, b], a, b = ∂x/∂Y, ∂x/∂Z, so the
    frame does not depend on which line along the band is taken as its axis."""
    a, b = F[:, 1], F[:, 2]
    w, _, vt = np.linalg.svd(np.column_stack([np.cross(a, b), a, b]))
    return w @ vt


# -- surfaces and lines -----------------------------------------------------------------------
def curvature_at_centre(u: dolfinx.fem.Function, radius: float) -> np.ndarray:
    """Curvature tensor (1/mm, 2 × 2, in the reference x-y frame) of the deformed bottom face
    at the centre: its nodes within ``radius`` (mm) of the centre are fitted by a quartic
    graph z(p, q) = c + g·(p, q) + ½ (p, q) κ (p, q)ᵀ + cubic + quartic terms in a frame whose
    z is the fitted normal (two passes: the first finds the normal). The higher terms keep κ
    exact to O((κ r)⁴) where a plain quadric is off by ~(κ r)²/4 (8 % at κ r = 0.6).
    Collective; the same on every rank. Needs at least 25 nodes in the disc."""
    V = u.function_space
    X, displacement = owned_nodes(V, u)
    near = (np.abs(X[:, 2]) < 1e-9) & (np.hypot(X[:, 0], X[:, 1]) <= radius)
    x = X[near] + displacement[near]
    comm = V.mesh.comm
    count = comm.allreduce(len(x))
    if count < 25:
        raise ValueError(f"curvature fit: only {count} bottom-face nodes within {radius} mm "
                         "of the centre (need 25); use a larger radius or a finer mesh")
    centre = comm.allreduce(x.sum(axis=0)) / count
    frame = np.eye(3)
    for _ in range(2):
        p, q, z = ((x - centre) @ frame.T).T  # coordinates in the current frame
        basis = np.column_stack([p**i * q**j for d in range(5) for i, j in
                                 ((d - j, j) for j in range(d + 1))])
        coef = np.linalg.solve(comm.allreduce(basis.T @ basis), comm.allreduce(basis.T @ z))
        normal = frame.T @ np.array([-coef[1], -coef[2], 1.0])
        normal /= np.linalg.norm(normal)
        t1 = frame[0] - (frame[0] @ normal) * normal
        t1 /= np.linalg.norm(t1)
        frame = np.array([t1, np.cross(normal, t1), normal])
    # basis order: 1, p, q, p², pq, q², ...: z = ... + c3 p² + c4 pq + c5 q²
    kappa = np.array([[2 * coef[3], coef[4]], [coef[4], 2 * coef[5]]])
    # Back to the reference in-plane frame (the tangent frame is nearly aligned with it).
    R = frame[:2, :2]
    return R.T @ kappa @ R


def principal(kappa: np.ndarray) -> tuple[tuple[float, float], float]:
    """Principal curvatures (1/mm, |κ1| ≥ |κ2|) of a curvature tensor and the bending-axis
    angle: the direction of κ2 (the generator of a cylinder), degrees in [0, 180)."""
    values, vectors = np.linalg.eigh(kappa)
    order = np.argsort(-np.abs(values))
    k1, k2 = values[order]
    generator = vectors[:, order[1]]
    return (float(k1), float(k2)), float(np.degrees(np.arctan2(generator[1], generator[0])) % 180)


def fit_circle(points: np.ndarray, iterations: int = 20) -> tuple[float, float, float]:
    """Centre (a, b) and radius R (mm) of the circle nearest (least squares of the distances)
    to the points (m, 2): algebraic (Kåsa) start, then Gauss–Newton on the distances."""
    x, y = points[:, 0], points[:, 1]
    A = np.column_stack([2 * x, 2 * y, np.ones_like(x)])
    (a, b, c), *_ = np.linalg.lstsq(A, x**2 + y**2, rcond=None)
    R = math.sqrt(c + a * a + b * b)
    for _ in range(iterations):
        dx, dy = x - a, y - b
        r = np.hypot(dx, dy)
        J = np.column_stack([-dx / r, -dy / r, -np.ones_like(r)])
        step, *_ = np.linalg.lstsq(J, -(r - R), rcond=None)
        a, b, R = a + step[0], b + step[1], R + step[2]
        if np.max(np.abs(step)) < 1e-14 * R:
            break
    return float(a), float(b), float(R)
