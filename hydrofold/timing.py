"""Wall-clock totals per named phase (mesh, jit, assembly, factorisation, eigen, output)."""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager


class Timings:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)

    @contextmanager
    def measure(self, phase: str):
        start = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[phase] += time.perf_counter() - start
            self.calls[phase] += 1

    def as_dict(self) -> dict[str, dict[str, float]]:
        return {k: {"seconds": round(v, 4), "calls": self.calls[k]}
                for k, v in self.seconds.items()}


#: Process-wide totals; runs reset them at start.
TIMINGS = Timings()
