"""Load parameters that a path can step besides a solid's own mu or uniform λs.

A :class:`~hydrofold.model.SwellingSolid` is itself a load parameter (``solid.load``: the gels'
chemical potential, or the uniform eigenstretch of a gel-free solid). :class:`StretchBlend`
steps eigenstretch *fields* instead: s ∈ [0, 1] takes every blended material's λs from its
value at the last :meth:`~StretchBlend.retarget` to a target, λs = a + s (b − a), the same
rule for a uniform λs (a fem.Constant) and for a field (a dolfinx Function: λs(z) at
quadrature points, or the water uptake's λs(x, t)). It covers the strips swelling from dry
and the water-driven plates between two times.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import dolfinx
import numpy as np
import ufl

from hydrofold.energy import eigenstrain_energy_density
from hydrofold.model import SwellingSolid


class StretchBlend:
    """The blend s ∈ [0, 1] of the eigenstretch of ``materials`` (default: every
    eigenstrain material of ``solid``) from a start to a target (see the module docstring).
    Starts at s = 0 with the target equal to the current values."""

    def __init__(self, solid: SwellingSolid, materials: Sequence[str] | None = None) -> None:
        names = list(materials) if materials is not None else list(solid.eigenstrain_constants)
        unknown = sorted(set(names) - set(solid.eigenstrain_constants))
        if unknown or not names:
            raise ValueError(f"StretchBlend: no eigenstrain material {unknown or names}; the "
                             f"solid has {sorted(solid.eigenstrain_constants)}")
        self.solid = solid
        self.stretches = {n: solid.eigenstrain_constants[n].stretch for n in names}
        self.increments = {n: _like(stretch, solid.mesh) for n, stretch in self.stretches.items()}
        self.starts = {n: _values(stretch) for n, stretch in self.stretches.items()}
        self._s = 0.0

    @property
    def load(self) -> float:
        """The blend s (0: the start, 1: the target)."""
        return self._s

    @load.setter
    def load(self, s: float) -> None:
        self._s = float(s)
        for name, stretch in self.stretches.items():
            _assign(stretch, self.starts[name] + self._s * _values(self.increments[name]))

    def retarget(self, targets: Mapping[str, float | np.ndarray]) -> None:
        """Start a new blend at the current λs (s = 0) towards ``targets``: material name →
        a number or the local array of the field's values (ghosts included)."""
        missing = sorted(set(self.stretches) - set(targets))
        if missing:
            raise ValueError(f"StretchBlend.retarget: no target for {missing}")
        for name, stretch in self.stretches.items():
            self.starts[name] = _values(stretch)
            _assign(self.increments[name], np.asarray(targets[name], dtype=float)
                    - self.starts[name])
        self._s = 0.0

    def load_derivative_energy(self) -> ufl.Form:
        """∂(Π/S)/∂s = Σ ∫ ∂(λs³ ψ(F/λs))/∂λs · (b − a) dX / S over the blended materials."""
        solid = self.solid
        F = solid.deformation_gradient()
        total = 0
        for name, stretch in self.stretches.items():
            variable = ufl.variable(stretch)
            density = eigenstrain_energy_density(F, solid.eigenstrain_constants[name], variable)
            total += ufl.diff(density, variable) * self.increments[name] * solid.measures[name]
        return dolfinx.fem.Constant(solid.mesh, 1.0 / solid.stress_scale) * total


def _like(stretch: dolfinx.fem.Constant | dolfinx.fem.Function, mesh: dolfinx.mesh.Mesh):
    """A zero of the same kind (a Constant on ``mesh``, or a Function on the same space)."""
    if isinstance(stretch, dolfinx.fem.Constant):
        return dolfinx.fem.Constant(mesh, 0.0)
    return dolfinx.fem.Function(stretch.function_space)


def _values(stretch: dolfinx.fem.Constant | dolfinx.fem.Function) -> np.ndarray:
    """A copy of the values: a 0-d array (Constant) or the local array (ghosts included)."""
    if isinstance(stretch, dolfinx.fem.Constant):
        return np.array(float(stretch.value))
    return stretch.x.array.copy()


def _assign(stretch: dolfinx.fem.Constant | dolfinx.fem.Function, values: np.ndarray) -> None:
    if isinstance(stretch, dolfinx.fem.Constant):
        stretch.value = float(values)
    else:
        stretch.x.array[:] = values
