"""Process inspection through ``/proc`` (Linux), for the tests that check no worker survives."""

import os
import signal
import time
from pathlib import Path

__all__ = ["children", "gone", "survivors"]


def children(pid):
    """The pids of ``pid``'s child processes (empty once it is gone)."""
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except FileNotFoundError:
        return []
    return [int(c) for c in text.split()]


def gone(pid):
    """Whether ``pid`` has exited (no such process, or a zombie waiting to be reaped)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state in ("Z", "X")


def survivors(pids, seconds=5.0):
    """The ``pids`` still running after ``seconds`` (killed, so a failing test cleans up)."""
    deadline = time.monotonic() + seconds
    while not all(gone(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    alive = [pid for pid in pids if not gone(pid)]
    for pid in alive:
        os.kill(pid, signal.SIGKILL)
    return alive
