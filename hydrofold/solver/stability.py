"""Stability of an equilibrium: inertia of the constrained tangent and its critical modes.

* Inertia (number of negative, zero, positive eigenvalues of K = d²Π/du² with Dirichlet rows
  and columns removed) from the MUMPS LDLᵀ factorisation (PETSc ``Mat.getInertia``).
  A stable equilibrium has no negative eigenvalue.
* Modes: the eigenpairs of K φ = λ M φ nearest zero (SLEPc, shift-and-invert), M the L² mass
  matrix, so λ has units of stiffness per volume (MPa/mm² after scaling back) and does not
  depend on the mesh size the way the eigenvalues of K alone would.
* Next to a critical point the eigenvalue nearest zero is estimated by subspace iteration on
  the factorisation already made for the inertia (:meth:`TangentAnalysis.
  nearest_zero_estimate`): a few triangular solves, where SLEPc would factorise again.
* Type of a critical point: a mode orthogonal to the load vector ∂R/∂mu is a bifurcation
  (a new branch crosses the path), otherwise a limit point (the path folds back).
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import scipy.linalg
import ufl
from petsc4py import PETSc
from slepc4py import SLEPc

from hydrofold import compat
from hydrofold.solver.snes import EnergyMinimiser
from hydrofold.timing import TIMINGS


@dataclass(frozen=True)
class Inertia:
    negative: int
    zero: int
    positive: int

    @property
    def stable(self) -> bool:
        return self.negative == 0 and self.zero == 0


@dataclass
class Modes:
    """Eigenpairs nearest zero; eigenvalues in the solver's scaled units (1/mm²)."""

    eigenvalues: np.ndarray
    vectors: list[PETSc.Vec]


class TangentAnalysis:
    """Factorises the tangent of an :class:`EnergyMinimiser` at its current state.

    It shares the minimiser's matrix and linear solver (MUMPS LDLᵀ): the factorisation made
    for the inertia is the one the tangent predictor reuses. (SLEPc's shift-and-invert keeps
    its own: handing it this solver broke the solver's setup.)
    """

    def __init__(self, minimiser: EnergyMinimiser, load_form: ufl.Form,
                 prefix: str = "hydrofold_stability_") -> None:
        self.minimiser = minimiser
        self.prefix = prefix
        V = minimiser.u.function_space
        self.A = minimiser.A
        self.ksp = minimiser.snes.getKSP()
        mass = ufl.inner(ufl.TrialFunction(V), ufl.TestFunction(V)) * ufl.dx(
            metadata={"quadrature_degree": 2 * V.ufl_element().embedded_superdegree}
        )
        self.mass_form = dolfinx.fem.form(mass)
        self._M: PETSc.Mat | None = None
        self._block: list[PETSc.Vec] = []  # warm start of eigenvalues_nearest_zero
        self.load_form = dolfinx.fem.form(ufl.derivative(load_form, minimiser.u,
                                                         ufl.TestFunction(V)))

    def update(self) -> None:
        """Assemble and factorise K at the minimiser's current ``u``; everything below uses
        this factorisation until the next update."""
        with TIMINGS.measure("stability_assembly"):
            self.minimiser.assemble_tangent(self.A)
        with TIMINGS.measure("stability_factorisation"):
            self.ksp.setOperators(self.A)
            self.ksp.setUp()

    def inertia(self) -> Inertia:
        """Inertia of K as last updated."""
        negative, zero, positive = self.ksp.getPC().getFactorMatrix().getInertia()
        return Inertia(int(negative), int(zero), int(positive))

    def load_vector(self) -> PETSc.Vec:
        """∂R/∂mu at the current state, zero on Dirichlet dofs."""
        b = compat.create_vector(self.load_form)
        with b.localForm() as local:
            local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, self.load_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        dolfinx.fem.petsc.set_bc(b, self.minimiser.bcs, alpha=0.0)
        return b

    def tangent_direction(self) -> PETSc.Vec:
        """du/dmu = −K⁻¹ ∂R/∂mu with K as last updated."""
        rhs = self.load_vector()
        rhs.scale(-1.0)
        du = rhs.duplicate()
        self.ksp.solve(rhs, du)
        rhs.destroy()
        return du

    def mass_matrix(self) -> PETSc.Mat:
        if self._M is None:
            self._M = dolfinx.fem.petsc.assemble_matrix(self.mass_form, self.minimiser.bcs, 0.0)
            self._M.assemble()
        return self._M

    def modes_nearest_zero(self, count: int, tol: float = 1e-10) -> Modes:
        """The ``count`` eigenpairs of K φ = λ M φ nearest λ = 0, K as last updated."""
        eps = SLEPc.EPS().create(self.A.getComm())
        eps.setOperators(self.A, self.mass_matrix())
        eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
        eps.setDimensions(nev=count)
        eps.setTarget(0.0)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
        st = eps.getST()
        st.setType(SLEPc.ST.Type.SINVERT)
        st.setShift(0.0)
        st.getKSP().setType("preonly")
        st.getKSP().getPC().setType("cholesky")
        st.getKSP().getPC().setFactorSolverType("mumps")
        eps.setTolerances(tol=tol, max_it=500)
        eps.setOptionsPrefix(self.prefix + "eps_")
        eps.setFromOptions()
        with TIMINGS.measure("eigen"):
            eps.solve()
        n = min(eps.getConverged(), count)
        values, vectors = [], []
        for i in range(n):
            v = self.A.createVecRight()
            values.append(eps.getEigenpair(i, v).real)
            vectors.append(v)
        eps.destroy()
        order = np.argsort(values)
        return Modes(np.asarray(values)[order], [vectors[i] for i in order])

    def nearest_zero_estimate(self, sign: float, tol: float = 1e-3, max_iterations: int = 10,
                              guards: int = 2) -> float:
        """Estimate of the eigenvalue of K φ = λ M φ of the given sign nearest zero (scaled
        units), K as last updated, by subspace iteration on 1 + ``guards`` vectors
        warm-started from the previous call's: cheap (triangular solves with the
        factorisation made for the inertia, no new one), accurate when that eigenvalue is
        well separated, as next to a critical point. NaN if the Ritz value does not settle
        to ``tol`` (relative) or none has that sign."""
        M = self.mass_matrix()
        block = self._block
        while len(block) < 1 + guards:
            v = self.A.createVecRight()
            v.setRandom()
            dolfinx.fem.petsc.set_bc(v, self.minimiser.bcs, alpha=0.0)
            block.append(v)
        work = block[0].duplicate()
        previous, estimate = None, float("nan")
        for _ in range(max_iterations):
            images = []
            for v in block:
                M.mult(v, work)
                y = v.duplicate()
                self.ksp.solve(work, y)
                images.append(y)
                v.destroy()
            values, block = self._rayleigh_ritz(images, M)
            nearest = nearest_of_sign(values, sign)
            if previous is not None and abs(nearest - previous) <= tol * abs(nearest):
                estimate = nearest
                break
            previous = nearest
        work.destroy()
        self._block = block
        return estimate

    def _rayleigh_ritz(self, basis: list[PETSc.Vec], M: PETSc.Mat
                       ) -> tuple[np.ndarray, list[PETSc.Vec]]:
        """Ritz pairs of (K, M) on span(basis) (consumed): the basis is M-orthonormalised
        (Gram–Schmidt, twice), then the projected K is diagonalised."""
        work = basis[0].duplicate()
        for i, v in enumerate(basis):
            for _ in range(2):
                M.mult(v, work)
                for q in basis[:i]:
                    v.axpy(-q.dot(work), q)
            M.mult(v, work)
            v.scale(1.0 / np.sqrt(v.dot(work)))
        n = len(basis)
        Kr = np.empty((n, n))
        for j, v in enumerate(basis):
            self.A.mult(v, work)
            Kr[:, j] = [q.dot(work) for q in basis]
        values, C = scipy.linalg.eigh(0.5 * (Kr + Kr.T))
        ritz = []
        for k in range(n):
            v = basis[0].duplicate()
            v.set(0.0)
            v.maxpy(C[:, k], basis)
            ritz.append(v)
        for v in (*basis, work):
            v.destroy()
        return values, ritz

    def load_alignment(self, mode: PETSc.Vec) -> float:
        """|φ·∂R/∂mu| / (‖φ‖ ‖∂R/∂mu‖): ≈ 0 at a bifurcation, O(1) at a limit point."""
        b = self.load_vector()
        value = abs(mode.dot(b)) / max(mode.norm() * b.norm(), 1e-300)
        b.destroy()
        return value

    def destroy(self) -> None:
        for v in self._block:
            v.destroy()
        if self._M is not None:
            self._M.destroy()


def nearest_of_sign(values, sign: float) -> float:
    """Of ``values``, the one of the given sign nearest zero; NaN if there is none."""
    candidates = [float(v) for v in values if v * sign > 0]
    return min(candidates, key=abs) if candidates else float("nan")
