"""Free-energy densities in UFL and the ``fem.Constant`` material parameters they read.

Units: lengths mm, stresses and energy densities MPa (= mJ/mm³), chemical potential by kT.
Every density here is per unit volume of the *reference* configuration, which for the gel is
the state freely swollen at ``mu0`` (the dry state is singular for the mixing energy).
Parameters (the dataclasses of :mod:`hydrofold.materials`) enter the forms as
``fem.Constant`` so changing a value never recompiles a form.
"""

from __future__ import annotations

import dolfinx
import ufl

from hydrofold.materials import EigenstrainParameters, ElasticParameters, GelParameters


class GelConstants:
    """The gel's parameters as fem.Constant on a mesh; ``mu`` is the load parameter."""

    def __init__(self, mesh: dolfinx.mesh.Mesh, gel: GelParameters) -> None:
        self.parameters = gel
        self.Nv = dolfinx.fem.Constant(mesh, gel.Nv)
        self.chi = dolfinx.fem.Constant(mesh, gel.chi)
        self.kT_over_v = dolfinx.fem.Constant(mesh, gel.kT_over_v)
        self.lam0 = dolfinx.fem.Constant(mesh, gel.reference_stretch)
        self.mu = dolfinx.fem.Constant(mesh, gel.mu0)


class ChemicalPotential:
    """The ambient chemical potential mu (by kT) that every gel of ``gel_constants`` sees: a
    base of the solids (:class:`~hydrofold.model.SwellingSolid`,
    :class:`~hydrofold.plate.PlateSolid`)."""

    gel_constants: dict[str, GelConstants]

    @property
    def mu(self) -> float:
        """Ambient chemical potential (by kT) seen by every gel (nan without a gel)."""
        values = {float(c.mu.value) for c in self.gel_constants.values()}
        return values.pop() if values else float("nan")

    @mu.setter
    def mu(self, value: float) -> None:
        for constants in self.gel_constants.values():
            constants.mu.value = value


class ElasticConstants:
    """The neo-Hookean shear modulus G and Lamé λ (MPa) as fem.Constant on a mesh."""

    def __init__(self, mesh: dolfinx.mesh.Mesh, material: ElasticParameters) -> None:
        self.parameters = material
        self.G = dolfinx.fem.Constant(mesh, material.shear_modulus)
        self.lmbda = dolfinx.fem.Constant(mesh, material.lame_lambda)


def gel_dry_energy(I1: ufl.core.expr.Expr, J: ufl.core.expr.Expr, c: GelConstants,
                   mu: ufl.core.expr.Expr | None = None) -> ufl.core.expr.Expr:
    """W per *dry* volume in MPa from the invariants I1 = tr FdᵀFd and J = det Fd of the
    deformation gradient Fd from the dry state, at ``mu`` (default ``c.mu``)."""
    mu = c.mu if mu is None else mu
    network = 0.5 * c.Nv * (I1 - 3 - 2 * ufl.ln(J))
    mixing = -((J - 1) * ufl.ln(J / (J - 1)) + c.chi / J)
    chemical = -mu * (J - 1)
    return c.kT_over_v * (network + mixing + chemical)


def gel_mixing_and_network(Fd: ufl.core.expr.Expr, c: GelConstants) -> ufl.core.expr.Expr:
    """W(Fd, mu) per *dry* volume in MPa, Fd the deformation gradient from the dry state."""
    return gel_dry_energy(ufl.tr(Fd.T * Fd), ufl.det(Fd), c)


def gel_energy_invariants(I1: ufl.core.expr.Expr, J: ufl.core.expr.Expr, c: GelConstants,
                          mu: ufl.core.expr.Expr | None = None) -> ufl.core.expr.Expr:
    """Gel free energy per reference volume (MPa) from the invariants I1 = tr FᵀF and
    J = det F of F from the reference (swollen at mu0): W(λ0 F, mu) / λ0³."""
    return gel_dry_energy(c.lam0**2 * I1, c.lam0**3 * J, c, mu) / c.lam0**3


def gel_energy_density(F: ufl.core.expr.Expr, c: GelConstants) -> ufl.core.expr.Expr:
    """Gel free energy per reference (swollen at mu0) volume, MPa: W(λ0 F, mu) / λ0³."""
    return gel_mixing_and_network(c.lam0 * F, c) / c.lam0**3


def neo_hookean_invariants(I1: ufl.core.expr.Expr, J: ufl.core.expr.Expr,
                           c: ElasticConstants) -> ufl.core.expr.Expr:
    """ψ = G/2 (I1 − 3 − 2 ln J) + λ/2 (ln J)², MPa, from I1 = tr FᵀF and J = det F."""
    return 0.5 * c.G * (I1 - 3 - 2 * ufl.ln(J)) + 0.5 * c.lmbda * ufl.ln(J) ** 2


def neo_hookean_energy_density(F: ufl.core.expr.Expr, c: ElasticConstants) -> ufl.core.expr.Expr:
    """ψ = G/2 (I1 − 3 − 2 ln J) + λ/2 (ln J)², MPa."""
    return neo_hookean_invariants(ufl.tr(F.T * F), ufl.det(F), c)


# -- elastic solids swelling by a prescribed eigenstretch (PEGDA/PPGDMA bilayers) ------------
class EigenstrainConstants:
    """(G, λ) as fem.Constant and the eigenstretch λs: a fem.Constant (uniform, from
    ``material.stretch`` unless given) or a dolfinx Function (a field, e.g. λs(z, t) at
    quadrature points). A Python number is refused: it would be compiled into the form."""

    def __init__(
        self,
        mesh: dolfinx.mesh.Mesh,
        material: EigenstrainParameters,
        stretch: dolfinx.fem.Constant | dolfinx.fem.Function | None = None,
    ) -> None:
        if stretch is None:
            stretch = dolfinx.fem.Constant(mesh, material.stretch)
        if not isinstance(stretch, dolfinx.fem.Constant | dolfinx.fem.Function):
            raise TypeError("the eigenstretch must be a fem.Constant or a fem.Function, got "
                            f"{type(stretch).__name__}")
        self.parameters = material
        self.elastic = ElasticConstants(mesh, material.elastic)
        self.stretch = stretch


def eigenstrain_energy_density(
    F: ufl.core.expr.Expr, c: EigenstrainConstants, stretch: ufl.core.expr.Expr | None = None
) -> ufl.core.expr.Expr:
    """λs³ ψ(F/λs) per reference volume, MPa (ψ: :func:`neo_hookean_energy_density`);
    λs is ``c.stretch`` unless ``stretch`` (e.g. a ufl.variable of it) is given."""
    stretch = c.stretch if stretch is None else stretch
    return stretch**3 * neo_hookean_energy_density(F / stretch, c.elastic)


# -- beams bonded along a face (rims with a section) -----------------------------------------
class BeamConstants:
    """A beam's section stiffnesses as fem.Constant: EA and the shear stiffness GAs (N),
    EI for bending out of the plate's plane and GJ (N mm²), and the height of its centroid
    ``z`` (mm)."""

    def __init__(self, mesh: dolfinx.mesh.Mesh, EA: float, GAs: float, EI: float, GJ: float,
                 z: float) -> None:
        self.EA = dolfinx.fem.Constant(mesh, EA)
        self.GAs = dolfinx.fem.Constant(mesh, GAs)
        self.EI = dolfinx.fem.Constant(mesh, EI)
        self.GJ = dolfinx.fem.Constant(mesh, GJ)
        self.z = dolfinx.fem.Constant(mesh, z)


def beam_energy_density(F: ufl.core.expr.Expr, tangent: ufl.core.expr.Expr,
                        z: ufl.core.expr.Expr, c: BeamConstants) -> ufl.core.expr.Expr:
    """Energy per unit length (mJ/mm = N) of a beam bonded along a vertical face, from the
    solid's deformation at a point of the face at height ``z`` (mm) with the curve's unit
    tangent ``tangent`` (reference, horizontal):

    a = F t (tangent), d = F e_z (vertical fibre: the section's orientation), g = ∂d/∂s;
    the tangent at the centroid, plane sections assumed, is a_c = a + (z_c − z) g. Axial
    strain ε = (|a_c|² − 1)/2, shear γ = a_c·d / |d|, out-of-plane curvature
    κ = a_c·g / |d|, twist τ = g·(a_c × d) / |d|²: a Timoshenko beam,
    ψ = EA ε²/2 + GAs γ²/2 + EI κ²/2 + GJ τ²/2 (γ, κ and τ exact for an inextensible
    centreline, the beam's axial strain being small). d and its derivative along the face
    are tangential derivatives on the face, so the beam is conforming on a C0 mesh. Bending
    in the plate's plane is left to the plate (whose in-plane stiffness is far larger).
    """
    i, k = ufl.indices(2)
    e_z = ufl.as_vector((0.0, 0.0, 1.0))
    a = F * tangent
    d = F * e_z
    g = ufl.as_vector(ufl.grad(F)[i, 2, k] * tangent[k], i)
    a_c = a + (c.z - z) * g
    strain = 0.5 * (ufl.dot(a_c, a_c) - 1)
    d2 = ufl.dot(d, d)
    # |a_c| = 1 and |a_c × d| = |d| to first order in the beam's (small) axial strain: no
    # square roots, so the tangent form stays small enough to compile quickly.
    shear_squared = ufl.dot(a_c, d) ** 2 / d2
    curvature_squared = ufl.dot(a_c, g) ** 2 / d2
    twist_squared = ufl.dot(g, ufl.cross(a_c, d)) ** 2 / d2**2
    return 0.5 * (c.EA * strain**2 + c.GAs * shear_squared + c.EI * curvature_squared
                  + c.GJ * twist_squared)
