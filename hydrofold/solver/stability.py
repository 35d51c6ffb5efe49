"""Stability of an equilibrium: inertia of the constrained tangent and its critical modes.

* Inertia (number of negative, zero, positive eigenvalues of K = d²Π/du² with Dirichlet rows
  and columns removed) from the MUMPS LDLᵀ factorisation (PETSc ``Mat.getInertia``).
  A stable equilibrium has no negative eigenvalue.
* Modes: the eigenpairs of K φ = λ M φ nearest zero (SLEPc, shift-and-invert), M the L² mass
  matrix, so λ has units of stiffness per volume (MPa/mm² after scaling back) and does not
  depend on the mesh size the way the eigenvalues of K alone would.
* The eigenvalues nearest zero of every state on the path, and the crossing eigenvalue next
  to a critical point, come from subspace iteration on the factorisation already made for
  the inertia (:meth:`TangentAnalysis.eigenvalues_nearest_zero`): a few triangular solves,
  where SLEPc would factorise again. SLEPc computes the modes at critical points.
* Free motions: a plate held at three points (the 3-2-1 support) has near-rigid modes, a
  rigid motion undone next to the points, whose eigenvalues in the L² mass are far below
  the deformation modes' and do not tell how close the path is to a critical point. With
  the rigid motions the support holds at points (``rigid_motions``), the mass is taken of
  the part M-orthogonal to them, M̃ = M − M R (Rᵀ M R)⁻¹ Rᵀ M: the eigenvalues are then
  those of the free plate's deformation modes, whatever points hold it (its tangent
  restricted to the supported space is the free plate's, whose kernel the rigid motions
  of the current configuration are). The inertia does not change.
* Type of a critical point: a mode orthogonal to the load vector ∂R/∂mu is a bifurcation
  (a new branch crosses the path), otherwise a limit point (the path folds back).
"""

from __future__ import annotations

from collections.abc import Callable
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


class FactorisationError(RuntimeError):
    """MUMPS could not factorise the tangent (its error codes in the message)."""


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
                 prefix: str = "hydrofold_stability_",
                 rigid_motions: Callable[[], list[dolfinx.fem.Function]] | None = None
                 ) -> None:
        self.minimiser = minimiser
        self.rigid_motions = rigid_motions or (lambda: [])
        self.prefix = prefix
        V = minimiser.u.function_space
        self.A = minimiser.A
        self.ksp = minimiser.snes.getKSP()
        mass = ufl.inner(ufl.TrialFunction(V), ufl.TestFunction(V)) * ufl.dx(
            metadata={"quadrature_degree": 2 * V.ufl_element().embedded_superdegree}
        )
        self.mass_form = dolfinx.fem.form(mass)
        self._M: PETSc.Mat | None = None
        self._M_free: PETSc.Mat | None = None  # M̃ as a shell matrix (for SLEPc)
        self._M_unheld: PETSc.Mat | None = None  # M without the Dirichlet rows and columns
        self._rigid: list[PETSc.Vec] = []  # M R with Dirichlet rows zeroed
        self._rigid_gram = np.zeros((0, 0))  # (Rᵀ M R)⁻¹
        self._block: list[PETSc.Vec] = []  # warm start of eigenvalues_nearest_zero
        self.load_form = dolfinx.fem.form(ufl.derivative(load_form, minimiser.u,
                                                         ufl.TestFunction(V)))

    def update(self) -> None:
        """Assemble and factorise K at the minimiser's current ``u``; everything below uses
        this factorisation until the next update."""
        with TIMINGS.measure("stability_assembly"):
            self.minimiser.assemble_tangent(self.A)
        self.refactorise()
        self._set_free_mass()

    def _set_free_mass(self) -> None:
        """M R and (Rᵀ M R)⁻¹ of the rigid motions R of the current configuration."""
        for v in self._rigid:
            v.destroy()
        self._rigid = []
        motions = self.rigid_motions()
        if not motions:
            return
        if self._M_unheld is None:
            self._M_unheld = dolfinx.fem.petsc.assemble_matrix(self.mass_form)
            self._M_unheld.assemble()
        for r in motions:
            mr = self._M_unheld.createVecLeft()
            self._M_unheld.mult(r.x.petsc_vec, mr)
            self._rigid.append(mr)
        gram = np.array([[r.x.petsc_vec.dot(mr) for mr in self._rigid] for r in motions])
        self._rigid_gram = np.linalg.inv(0.5 * (gram + gram.T))
        for mr in self._rigid:
            dolfinx.fem.petsc.set_bc(mr, self.minimiser.bcs, alpha=0.0)

    def mass_mult(self, x: PETSc.Vec, y: PETSc.Vec) -> None:
        """y = M̃ x: the mass of the part of x M-orthogonal to the free motions (M itself
        without them)."""
        self.mass_matrix().mult(x, y)
        if self._rigid:
            c = self._rigid_gram @ np.array([mr.dot(x) for mr in self._rigid])
            y.maxpy(-c, self._rigid)

    def refactorise(self) -> None:
        """Factorise K again (after its matrix was changed in place, e.g. a shift added).
        PETSc does not raise when MUMPS fails here, and a failed factorisation's inertia and
        solves would be stale: :class:`FactorisationError` instead."""
        with TIMINGS.measure("stability_factorisation"):
            self.ksp.setOperators(self.A)
            self.ksp.setUp()
        TIMINGS.count("factorisations")
        pc = self.ksp.getPC()
        if pc.getFactorSolverType() != "mumps":
            return
        factor = pc.getFactorMatrix()
        if factor.getMumpsInfog(1) < 0:
            raise FactorisationError(
                f"the MUMPS factorisation of the tangent failed: INFOG(1) = "
                f"{factor.getMumpsInfog(1)}, INFO(2) = {factor.getMumpsInfo(2)} (MUMPS users' "
                "guide, 'Error diagnostics')")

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
        """M with the Dirichlet rows and columns zeroed."""
        if self._M is None:
            self._M = dolfinx.fem.petsc.assemble_matrix(self.mass_form, self.minimiser.bcs, 0.0)
            self._M.assemble()
        return self._M

    def free_mass(self) -> PETSc.Mat:
        """M̃ (see :meth:`mass_mult`): M itself without free motions, else a shell."""
        if not self._rigid:
            return self.mass_matrix()
        if self._M_free is None:
            M = self.mass_matrix()
            self._M_free = PETSc.Mat().createPython(M.getSizes(), _MassMult(self),
                                                    comm=M.getComm())
            self._M_free.setUp()
        return self._M_free

    def modes_nearest_zero(self, count: int, tol: float = 1e-10) -> Modes:
        """The ``count`` eigenpairs of K φ = λ M φ nearest λ = 0, K as last updated."""
        eps = SLEPc.EPS().create(self.A.getComm())
        eps.setOperators(self.A, self.free_mass())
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

    def eigenvalues_nearest_zero(self, count: int, tol: float = 1e-6,
                                 max_iterations: int = 30, guards: int = 2) -> np.ndarray | None:
        """The ``count`` eigenvalues of K φ = λ M φ nearest zero (scaled units, ascending),
        K as last updated, by subspace iteration on the factorisation made for the inertia
        (see :meth:`_subspace_iteration`); None if they do not settle to ``tol``."""
        def nearest(values: np.ndarray) -> np.ndarray:
            return np.sort(values[np.argsort(np.abs(values))[:count]])
        return self._subspace_iteration(count + guards, nearest, tol, max_iterations)

    def nearest_zero_estimate(self, sign: float, tol: float = 1e-3, max_iterations: int = 10,
                              guards: int = 2) -> float:
        """Estimate of the eigenvalue of K φ = λ M φ of the given sign nearest zero (scaled
        units), K as last updated (see :meth:`_subspace_iteration`); NaN if it does not
        settle to ``tol`` (relative) or none has that sign."""
        def nearest(values: np.ndarray) -> np.ndarray:
            return np.array([nearest_of_sign(values, sign)])
        found = self._subspace_iteration(1 + guards, nearest, tol, max_iterations)
        return float("nan") if found is None else float(found[0])

    def _subspace_iteration(self, size: int, watched, tol: float, max_iterations: int
                            ) -> np.ndarray | None:
        """Subspace iteration with K⁻¹M on ``size`` vectors, warm-started from the previous
        call's block (padded with random vectors): cheap, since K⁻¹ is a pair of triangular
        solves with the factorisation already made, where SLEPc would factorise again.
        Each iteration maps the block V to Y = K⁻¹ M V and takes the Ritz pairs of (K, M) on
        span Y from Yᵀ K Y = Yᵀ M V and Yᵀ M Y: one solve and one product with M per vector.
        Stops when ``watched(ritz_values)`` changes by at most ``tol`` (relative) between
        two iterations and returns it; None if that does not happen in ``max_iterations``.
        The eigenvalues nearest zero converge like (λ/λ_size+1)^k: fast when the block
        reaches past a gap, as next to a critical point."""
        M = self.mass_matrix()
        block = self._block
        rng = np.random.default_rng([len(block), self.A.getComm().rank])
        while len(block) < size:
            v = self.A.createVecRight()
            v.array[:] = rng.standard_normal(v.getLocalSize())  # distinct on every rank
            dolfinx.fem.petsc.set_bc(v, self.minimiser.bcs, alpha=0.0)
            block.append(v)
        for v in block[size:]:
            v.destroy()
        del block[size:]
        Mv = [M.createVecLeft() for _ in block]
        for v, w in zip(block, Mv):
            self.mass_mult(v, w)
        previous, found = None, None
        with TIMINGS.measure("eigen_subspace"):
            for _ in range(max_iterations):
                Y = [v.duplicate() for v in block]
                MY = [v.duplicate() for v in block]
                for y, my, w in zip(Y, MY, Mv):
                    self.ksp.solve(w, y)
                    self.mass_mult(y, my)
                Kr = np.array([[y.dot(w) for w in Mv] for y in Y])
                Mr = np.array([[y.dot(my) for my in MY] for y in Y])
                try:
                    values, C = scipy.linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
                except np.linalg.LinAlgError:  # the block collapsed: start afresh next time
                    for v in (*Y, *MY, *block):
                        v.destroy()
                    block.clear()
                    break
                for v, w, k in zip(block, Mv, range(size)):
                    v.set(0.0)
                    v.maxpy(C[:, k], Y)
                    w.set(0.0)
                    w.maxpy(C[:, k], MY)
                for v in (*Y, *MY):
                    v.destroy()
                current = watched(values)
                if (previous is not None and np.all(np.isfinite(current))
                        and np.all(np.abs(current - previous) <= tol * np.abs(current))):
                    found = current
                    break
                previous = current
        for w in Mv:
            w.destroy()
        return found

    def load_alignment(self, mode: PETSc.Vec) -> float:
        """|φ·∂R/∂mu| / (‖φ‖ ‖∂R/∂mu‖): ≈ 0 at a bifurcation, O(1) at a limit point."""
        b = self.load_vector()
        value = abs(mode.dot(b)) / max(mode.norm() * b.norm(), 1e-300)
        b.destroy()
        return value

    def destroy(self) -> None:
        for v in (*self._block, *self._rigid):
            v.destroy()
        for matrix in (self._M, self._M_free, self._M_unheld):
            if matrix is not None:
                matrix.destroy()


class _MassMult:
    """PETSc python-matrix context of :meth:`TangentAnalysis.mass_mult`."""

    def __init__(self, analysis: TangentAnalysis) -> None:
        self.analysis = analysis

    def mult(self, mat: PETSc.Mat, x: PETSc.Vec, y: PETSc.Vec) -> None:
        self.analysis.mass_mult(x, y)


def nearest_of_sign(values, sign: float) -> float:
    """Of ``values``, the one of the given sign nearest zero; NaN if there is none."""
    candidates = [float(v) for v in values if v * sign > 0]
    return min(candidates, key=abs) if candidates else float("nan")
