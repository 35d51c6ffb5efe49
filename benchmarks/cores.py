"""Whether the machine's cores are independent: three single-threaded kernels (a 600 × 600
matmul loop, a pure Python loop, a 400 MB streaming sum), timed in one process alone and
in two processes at once. Equal times mean no shared core (SMT) or memory bandwidth caps a
2-rank speed-up.

    env/run python3 benchmarks/cores.py
"""

import multiprocessing
import time

import numpy as np


def kernels(_=None) -> tuple[float, float, float]:
    """Seconds of the matmul loop, the Python loop and the streaming sum."""
    times = []
    a = np.random.default_rng(0).random((600, 600))
    start = time.perf_counter()
    for _ in range(60):
        a @ a
    times.append(time.perf_counter() - start)
    start, total = time.perf_counter(), 0
    for i in range(6_000_000):
        total += i * i
    times.append(time.perf_counter() - start)
    b = np.ones(50_000_000)
    start = time.perf_counter()
    for _ in range(10):
        b.sum()
    times.append(time.perf_counter() - start)
    return tuple(times)


if __name__ == "__main__":
    def line(times: tuple[float, float, float]) -> str:
        return "matmul {:.2f} s, loop {:.2f} s, stream {:.2f} s".format(*times)

    print(f"alone:       {line(kernels())}")
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        for result in pool.map(kernels, range(2)):
            print(f"two at once: {line(result)}")
