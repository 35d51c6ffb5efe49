"""Stop a run cleanly on SIGINT, SIGTERM or SIGUSR1: at its next converged state, with every
output.

A signal that interrupted the solver inside PETSc would surface as a PETSc error and the
run would end as ``failed``. So the first signal only asks for a stop, and the run stops at
its next converged state (:func:`check`, called collectively there), keeping all of them; a
second one stops at once. Under ``mpirun`` (Open MPI's prterun) SIGINT and SIGTERM kill the
ranks at once, before any of this: there ``kill -USR1 <pid of mpirun>``, which prterun
forwards to every rank, is the clean stop (:data:`STOP_SIGNALS`).
"""

from __future__ import annotations

import contextlib
import signal
import sys

_requested: str | None = None  # the name of the signal that asked for a stop
#: The signals that ask for a stop (SIGUSR1: the one mpirun forwards to its ranks).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1)


def requested() -> str | None:
    """The name of the signal that asked this rank to stop, or None."""
    return _requested


def check(comm) -> None:
    """Raise KeyboardInterrupt (its text the signal's name) on every rank of ``comm`` if any
    rank was asked to stop. Collective."""
    if comm.allreduce(_requested is not None):
        raise KeyboardInterrupt(f"interrupted ({_requested or 'by another rank'})")


@contextlib.contextmanager
def stop_at_next_state(announce: bool = True):
    """Inside the block the :data:`STOP_SIGNALS` ask for a stop at the next converged state (SIGINT
    too where it was ignored, as in a command started in the background); a second signal
    raises KeyboardInterrupt at once. ``announce``: say so on stderr (one rank of a
    parallel run does)."""
    global _requested

    def ask(signum, frame):
        global _requested
        name = signal.Signals(signum).name
        if _requested is not None:
            raise KeyboardInterrupt(f"interrupted ({name}, again)")
        _requested = name
        if announce:  # under mpirun every rank gets the signal: rank 0 says so, once
            print(f"hydrofold: {name}: stopping at the next converged state (send it again "
                  "to stop at once)", file=sys.stderr, flush=True)

    previous = {s: signal.signal(s, ask) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        _requested = None
