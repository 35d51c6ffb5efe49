"""Wall-clock totals per named task (mesh, jit, assembly, factorisation, eigen, output), and the
solver work per phase of a path (its steps, failed steps, critical points, switches, jumps):
Newton, chord and descent iterations, factorisations and seconds."""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class Phase:
    """The phase a :meth:`Timings.phase` block charges its work to; ``name`` may change
    before the block ends (a step that failed)."""

    name: str


class Timings:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        #: phase → counter (newton_iterations, chord_iterations, descent_steps,
        #: factorisations, seconds) → total
        self.work: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        self._tally: dict[str, float] | None = None
        self._nested_seconds = 0.0

    def reset(self) -> None:
        self.__init__()

    @contextmanager
    def measure(self, task: str):
        start = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[task] += time.perf_counter() - start
            self.calls[task] += 1

    def count(self, counter: str, n: float = 1) -> None:
        """Add ``n`` to ``counter`` of the current phase (``other`` outside any)."""
        if self._tally is None:
            self.work["other"][counter] += n
        else:
            self._tally[counter] += n

    @contextmanager
    def phase(self, name: str):
        """Charge the work counted inside the block, and its seconds (less those of nested
        phases, which count for themselves), to the phase the yielded :class:`Phase` names
        when the block ends."""
        handle = Phase(name)
        outer, outer_nested = self._tally, self._nested_seconds
        self._tally, self._nested_seconds = defaultdict(float), 0.0
        start = time.perf_counter()
        try:
            yield handle
        finally:
            elapsed = time.perf_counter() - start
            tally, nested = self._tally, self._nested_seconds
            self._tally, self._nested_seconds = outer, outer_nested + elapsed
            tally["seconds"] += elapsed - nested
            for counter, value in tally.items():
                self.work[handle.name][counter] += value

    def as_dict(self) -> dict[str, dict[str, float]]:
        return {k: {"seconds": round(v, 4), "calls": self.calls[k]}
                for k, v in self.seconds.items()}

    def work_dict(self) -> dict[str, dict[str, float]]:
        """The work per phase, seconds rounded to ms, counts as integers."""
        return {phase: {k: round(v, 3) if k == "seconds" else int(v)
                        for k, v in sorted(counters.items())}
                for phase, counters in self.work.items()}


#: Process-wide totals; runs reset them at start.
TIMINGS = Timings()
