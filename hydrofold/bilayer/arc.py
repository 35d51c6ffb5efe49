"""1D finite-strain reference for the bilayer strip: the strip bent into an exact circular arc.

The same materials as :class:`hydrofold.bilayer.strip_fem.BilayerStripFEM` (PEGDA swelling by
λs with the energy λs³ ψ(Fe) per dry volume, PPGDMA neo-Hookean), solved through the thickness
only, so that the finite-strain effects that Eqs. (9)–(10) (small strain) leave out are
separated from discretisation errors. NumPy only. Units: mm, MPa.

Measured (benchmarks/bilayer_strip_fem.py; 51/584 µm, nu = 0.49, the paper's λs = 1.206):
the factor λs³ (the swollen PEGDA is λs thicker and carries ≈ λs² σ per dry area) multiplies
the curvature by 1.29 (0.973 → 1.256 × Eq. 10 without / with it); a Hencky (log-strain) law
per dry volume, i.e. Eqs. (9)–(10) taken literally at finite strain, gives 1.005 × Eq. (10);
the width conditions bracket the 3D strip (free fibres 1.256 < FEM 1.300 < plate 1.351).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hydrofold.bilayer.layers import LayerMaterials


@dataclass(frozen=True)
class ArcSolution:
    """Equilibrium of :func:`finite_strain_arc`."""

    curvature: float  # rotation per unit reference length, 1/mm
    interface_stretch: float  # hoop stretch of the interface fibre
    newton_iterations: int

    @property
    def deformed_curvature(self) -> float:
        """1/r of the interface (per unit deformed length), 1/mm."""
        return self.curvature / self.interface_stretch


def _principal_energy(l: np.ndarray, G: np.ndarray, lam: np.ndarray, law: str):
    """ψ, ∂ψ/∂l_i (3, n), ∂²ψ/∂l_i∂l_j (3, 3, n) of the principal stretches l (3, n):
    ``neo-hookean`` as :func:`hydrofold.materials.neo_hookean_energy_density`, or
    ``hencky`` = G |ln l|² + λ/2 (tr ln l)², linear in the log strain like the beam model."""
    eye = np.eye(3)[:, :, None]
    if law == "neo-hookean":
        lnJ = np.log(l.prod(0))
        psi = 0.5 * G * ((l**2).sum(0) - 3 - 2 * lnJ) + 0.5 * lam * lnJ**2
        d = G * (l - 1 / l) + lam * lnJ / l
        dd = eye * (G * (1 + 1 / l**2) - lam * lnJ / l**2)[None] + lam / (l[:, None] * l[None])
    elif law == "hencky":
        e = np.log(l)
        tr = e.sum(0)
        psi = G * (e**2).sum(0) + 0.5 * lam * tr**2
        d = (2 * G * e + lam * tr) / l
        dd = eye * ((2 * G - 2 * G * e - lam * tr) / l**2)[None] + lam / (l[:, None] * l[None])
    else:
        raise ValueError(f"law must be 'neo-hookean' or 'hencky', got {law!r}")
    return psi, d, dd


def finite_strain_arc(
    h1: float, h2: float, materials: LayerMaterials,
    stretch: float | Callable[[np.ndarray], np.ndarray],
    width: str = "free", law: str = "neo-hookean", volume_factor: bool = True,
    cells_active: int = 32, cells_passive: int = 64, initial_curvature: float = 0.1,
) -> ArcSolution:
    """A long strip bent into a circular arc at finite strain, solved through the thickness
    (``h1``, ``h2``: PEGDA, PPGDMA thicknesses in mm; ``materials``: their E and ν).

    The fibre at reference height Z ∈ [0, h1 + h2] goes to radius r(Z); its principal
    stretches are the hoop stretch k r (k: rotation per unit reference length), the width
    stretch l2 and the radial stretch r'. Energy per unit length and width ∫ vf ψ(l/λs) dZ,
    vf = λs³ (the model of :class:`~hydrofold.bilayer.strip_fem.BilayerStripFEM`) or 1
    (``volume_factor=False``: energy per dry volume, as the beam model counts the PEGDA).
    ``width``: ``free`` (l2 free in each fibre: the narrow limit, σ_yy = 0 everywhere),
    ``plate`` (l2 linear in Z: a plate's lateral stretch and anticlastic curvature,
    N_y = M_y = 0) or ``plane_strain`` (l2 = 1: the middle of a wide strip). ``stretch``: λs
    of the PEGDA, a number or a function of the height x = Z − h2 ∈ [0, h1] (mm). P1 in Z,
    two Gauss points per cell, Newton with the exact Hessian (:func:`_newton`); unknowns
    r(Z) − r(h2), the interface hoop stretch, k and the width stretches.
    """
    Z = np.concatenate([np.linspace(0, h2, cells_passive + 1),
                        np.linspace(h2, h2 + h1, cells_active + 1)[1:]])
    ne, le = len(Z) - 1, np.diff(Z)
    g = np.array([0.5 - 0.5 / math.sqrt(3), 0.5 + 0.5 / math.sqrt(3)])
    Zq = (Z[:-1, None] + le[:, None] * g[None]).ravel()
    wq = np.repeat(le / 2, 2)
    nq = len(Zq)
    active = Zq > h2
    ls = np.ones(nq)
    ls[active] = stretch(Zq[active] - h2) if callable(stretch) else stretch
    G = np.where(active, materials.active.shear_modulus, materials.passive.shear_modulus)
    lam = np.where(active, materials.active.lame_lambda, materials.passive.lame_lambda)
    weight = wq * (ls**3 if volume_factor else 1.0)
    # w = r − r(h2) at the nodes but the interface one; N w at Gauss points, B w = r'.
    N, B = np.zeros((nq, ne + 1)), np.zeros((nq, ne + 1))
    for e in range(ne):
        for a in range(2):
            N[2 * e + a, e:e + 2] = 1 - g[a], g[a]
            B[2 * e + a, e:e + 2] = -1 / le[e], 1 / le[e]
    interface = cells_passive
    N, B = np.delete(N, interface, axis=1), np.delete(B, interface, axis=1)
    widths = {"free": np.eye(nq), "plate": np.column_stack([np.ones(nq), Zq - h2]),
              "plane_strain": np.zeros((nq, 0))}
    if width not in widths:
        raise ValueError(f"width must be one of {sorted(widths)}, got {width!r}")
    W2 = widths[width]
    nw, nc = ne, W2.shape[1]
    n = nw + 2 + nc  # w, interface hoop stretch a, k, width coefficients c

    def stretches(p):
        w, a, k, c = p[:nw], p[nw], p[nw + 1], p[nw + 2:]
        l2 = W2 @ c if nc else np.ones(nq)
        return np.vstack([a + k * (N @ w), l2, B @ w])

    def energy(p) -> float:
        L = stretches(p)
        if np.any(L <= 0):
            return math.inf
        return float(np.sum(weight * _principal_energy(L / ls, G, lam, law)[0]))

    def gradient_and_hessian(p):
        w, k = p[:nw], p[nw + 1]
        _, d, dd = _principal_energy(stretches(p) / ls, G, lam, law)
        d, dd = weight * d / ls, weight * dd / ls**2
        J = [np.zeros((nq, n)) for _ in range(3)]  # J[i] = ∂l_i/∂p
        J[0][:, :nw], J[0][:, nw], J[0][:, nw + 1] = k * N, 1.0, N @ w
        J[1][:, nw + 2:] = W2
        J[2][:, :nw] = B
        grad = sum(J[i].T @ d[i] for i in range(3))
        H = sum(J[i].T @ (dd[i, j][:, None] * J[j]) for i in range(3) for j in range(3))
        cross = N.T @ d[0]  # ∂²l1/∂k∂w = N
        H[:nw, nw + 1] += cross
        H[nw + 1, :nw] += cross
        return grad, H

    c0 = {"free": np.ones(nq), "plate": np.array([1.0, 0.0]), "plane_strain": np.zeros(0)}
    p = np.concatenate([np.delete(Z - h2, interface), [1.0, initial_curvature], c0[width]])
    p, iterations = _newton(energy, gradient_and_hessian, p)
    return ArcSolution(curvature=float(p[nw + 1]), interface_stretch=float(p[nw]),
                       newton_iterations=iterations)


def _newton(energy: Callable[[np.ndarray], float],
            gradient_and_hessian: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
            p: np.ndarray, max_iterations: int = 100) -> tuple[np.ndarray, int]:
    """Minimise ``energy`` from ``p`` by Newton with the exact Hessian and a backtracking
    (Armijo) line search; converged when the largest gradient component is 1e-10 of the
    first one's (or 1e-6 of it where the line search meets the energy's round-off floor).
    Returns the minimiser and the iteration count; RuntimeError if it does not converge."""
    for iteration in range(1, max_iterations + 1):
        grad, H = gradient_and_hessian(p)
        if iteration == 1:
            scale = np.max(np.abs(grad))
        if np.max(np.abs(grad)) <= 1e-10 * scale:
            break
        dp = -np.linalg.solve(H, grad)
        t, Pi = 1.0, energy(p)
        while not energy(p + t * dp) <= Pi + 1e-4 * t * (grad @ dp):
            t /= 2
            if t < 1e-6:  # the energy's round-off floor: accept if the gradient is small
                break
        if t < 1e-6:
            if np.max(np.abs(grad)) <= 1e-6 * scale:
                break
            raise RuntimeError(f"finite_strain_arc: line search failed, |g| = "
                               f"{np.max(np.abs(grad)):.2e}")
        p = p + t * dp
    else:
        raise RuntimeError(f"finite_strain_arc: Newton did not converge in {max_iterations} "
                           "iterations")
    return p, iteration
