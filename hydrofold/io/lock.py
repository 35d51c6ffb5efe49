"""One run per results folder: an advisory lock on ``<out>.lock`` while a run writes ``<out>``.

The lock is ``flock`` on an open file, so the kernel drops it when its process ends in any
way (SIGKILL and power cuts included): a killed run never leaves a folder locked. A second
run into the same folder finds the lock held and refuses before it touches anything.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path


class ResultsBusy(RuntimeError):
    """Another live run writes the same results folder."""


class ResultsLock:
    """The lock of results folder ``out`` (the file ``<out>.lock`` beside it). :meth:`acquire`
    takes it or raises :class:`ResultsBusy`; :meth:`release` drops it and removes the file."""

    def __init__(self, out: Path) -> None:
        self.path = out.with_name(out.name + ".lock")
        self._fd: int | None = None

    def acquire(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 200).decode(errors="replace").strip() or "another run"
                os.close(fd)
                raise ResultsBusy(
                    f"{self.path.with_suffix('')}: {holder} is writing these results now; "
                    "wait for it, or name another folder with --out") from None
            # The file may have been removed by the run that held it between our open and
            # our lock: then the lock is on a file nobody else sees; take the new one.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"run of process {os.getpid()} on {os.uname().nodename}\n".encode())
        self._fd = fd

    def release(self) -> None:
        if self._fd is None:
            return
        self.path.unlink(missing_ok=True)  # before unlocking: see acquire
        os.close(self._fd)
        self._fd = None
