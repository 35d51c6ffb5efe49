"""Material parameters: dataclasses with their validation and the papers' defaults.

NumPy/SciPy only (no FEniCSx), so scene files are checked on any Python;
:mod:`hydrofold.energy` puts these on a mesh (``fem.Constant``) and holds the UFL
free-energy densities. Units: lengths mm, stresses and energy densities MPa (= mJ/mm³),
chemical potential by kT.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hydrofold.swelling import free_swelling_stretch


@dataclass(frozen=True)
class GelParameters:
    """Hong–Liu–Suo gel: Flory–Rehner mixing + neo-Hookean network (first paper, Eq. 4).

    Defaults are the first paper's: Nv = 0.001, chi = 0.1, initial mu0 = −0.01 (free swelling
    stretch 1.87888), kT = 4e-21 J at room temperature. The paper does not print the solvent
    molecular volume; v = 1e-28 m³ is the value of Hong, Liu & Suo, Int. J. Solids Struct. 46
    (2009) 3282 (and Hong et al., JMPS 56 (2008) 1779) for water, giving kT/v = 40 MPa.
    """

    Nv: float = 0.001
    chi: float = 0.1
    mu0: float = -0.01
    kT: float = 4e-21  # J
    v: float = 1e-28  # m³

    def __post_init__(self) -> None:
        for name in ("Nv", "kT", "v"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        free_swelling_stretch(self.mu0, self.Nv, self.chi)  # raises if mu0 has no stable state

    @property
    def kT_over_v(self) -> float:
        """Energy density unit of the gel model, MPa."""
        return self.kT / self.v * 1e-6

    @property
    def reference_stretch(self) -> float:
        """λ0: free-swelling stretch at mu0 (reference configuration / dry)."""
        return float(free_swelling_stretch(self.mu0, self.Nv, self.chi))

    @property
    def shear_modulus_dry(self) -> float:
        """N kT = Nv · kT/v, MPa."""
        return self.Nv * self.kT_over_v


@dataclass(frozen=True)
class ElasticParameters:
    """Compressible neo-Hookean solid; reduces to linear elasticity (E, nu) at small strain."""

    E: float  # MPa
    nu: float

    def __post_init__(self) -> None:
        if not self.E > 0:
            raise ValueError(f"E must be > 0 (MPa), got {self.E}")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"nu must lie in (-1, 0.5), got {self.nu}")

    @property
    def shear_modulus(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def lame_lambda(self) -> float:
        return self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))


#: Inert polymer film of the first paper.
FILM = ElasticParameters(E=0.03, nu=0.3)
#: Rolled edges ("tubes") of the first paper, beams of E = 3 MPa, nu = 0.3.
RIM = ElasticParameters(E=3.0, nu=0.3)
#: Materials a scene may use without defining them.
DEFAULT_MATERIALS: dict[str, GelParameters | ElasticParameters] = {
    "gel": GelParameters(),
    "film": FILM,
    "rim": RIM,
}


# -- elastic solids swelling by a prescribed eigenstretch (PEGDA/PPGDMA bilayers) ------------
#: How an eigenstrain material's λs varies through the thickness (EigenstrainParameters).
THROUGH_THICKNESS = ("uniform", "linear")


@dataclass(frozen=True)
class EigenstrainParameters:
    """Neo-Hookean solid (E in MPa, nu) that swells by an isotropic eigenstretch λs.

    F = Fe·λs with Fe the elastic part; the energy per reference (unswollen) volume is
    λs³ ψ(Fe), ψ the compressible neo-Hookean of
    :func:`hydrofold.energy.neo_hookean_energy_density`, so a uniform λs with F = λs I is
    stress free and small strains give linear elasticity with the eigenstrain ln λs.
    ``stretch`` is the uniform λs a :class:`hydrofold.energy.EigenstrainConstants` starts with
    (e.g. the equilibrium swelling stretch); a λs(x) field is passed as a Function.

    ``through_thickness``: ``uniform`` (λs at every height) or ``linear`` (plate model only):
    the logarithmic eigenstrain linear through the stack, ln λs · 2ζ/h0 at the height ζ
    above the mid-surface (h0 the stack's thickness where it is thickest), so λs is the
    eigenstretch of the thickest section's top face and 1/λs its bottom's: a plate heated
    with a linear temperature gradient, whose natural curvature κ̄ = 2 ln λs / h0 (1/mm) is
    the same however thick the stack is locally (Mansfield's lenticular disc).
    """

    E: float  # MPa
    nu: float
    stretch: float = 1.0
    through_thickness: str = "uniform"

    def __post_init__(self) -> None:
        ElasticParameters(self.E, self.nu)  # validates E and nu
        if not self.stretch > 0:
            raise ValueError(f"stretch must be > 0, got {self.stretch}")
        if self.through_thickness not in THROUGH_THICKNESS:
            raise ValueError(f"through_thickness must be one of {', '.join(THROUGH_THICKNESS)}"
                             f", got {self.through_thickness!r}")

    @property
    def elastic(self) -> ElasticParameters:
        """The material without its eigenstretch."""
        return ElasticParameters(self.E, self.nu)


def linear_natural_curvature(stretch: float, thickness: float) -> float:
    """κ̄ = 2 ln λs / h0 (1/mm): the natural curvature of a ``through_thickness = "linear"``
    eigenstrain material at the load λs = ``stretch`` in a stack ``thickness`` (mm) thick
    where it is thickest."""
    return 2 * math.log(stretch) / thickness
