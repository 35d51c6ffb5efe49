"""How many of a path's residual and tangent assemblies are at states outside the energy's
domain (a gel at J ≤ 1, an inverted quadrature point: the energy is not finite there).

    env/run python3 benchmarks/domain_guard.py OUT

The path: the near-dry square plate of benchmarks/RESULTS.md's hard cases (`square-plate` on
2 mm triangles, to μ = −1 in steps up to 0.05, no jumps; it fails at its limit point near
−0.1016), run into OUT as `hydrofold run` runs it, with every assembly's energy recorded.
Prints the count of assemblies and of those at a non-finite energy.
"""

import math
import sys

from hydrofold.cli import main
from hydrofold.solver.snes import EnergyMinimiser

NEAR_DRY = ["--set", "mesh.size=2.0", "--set", "mesh.rim_size=1.0",
            "--set", "output.snapshots=[]", "--set", "output.animation=false", "--quiet",
            "--set", "loading.mu_end=-1", "--set", "loading.max_step=0.05",
            "--set", "loading.jump=false"]


def record_energies(patch=setattr) -> list[float]:
    """Π at every state whose residual or tangent a solver assembles from now on (``patch``
    replaces the two methods: ``setattr``, or a test's ``monkeypatch.setattr``)."""
    energies: list[float] = []
    residual, tangent = EnergyMinimiser.residual, EnergyMinimiser.assemble_tangent

    def recording_residual(self, x, b):
        residual(self, x, b)  # sets u to x
        energies.append(self.assemble_energy())

    def recording_tangent(self, A):
        energies.append(self.assemble_energy())
        tangent(self, A)

    patch(EnergyMinimiser, "residual", recording_residual)
    patch(EnergyMinimiser, "assemble_tangent", recording_tangent)
    return energies


if __name__ == "__main__":
    energies = record_energies()
    main(["run", "square-plate", "--out", sys.argv[1], *NEAR_DRY])
    print(f"assemblies {len(energies)}, at a non-finite energy "
          f"{sum(not math.isfinite(e) for e in energies)}")
