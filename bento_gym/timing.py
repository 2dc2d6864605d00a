"""Timing helpers shared by the benchmarks and the experiment: per-call samples and summaries.

Benchmarks report medians and tail percentiles of many samples, and ratios against a baseline
measured in the same process, because these machines are shared and noisy.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator

import numpy as np

__all__ = ["one_core", "pin_to_one_core", "sample_ns", "summarize_ns"]


def pin_to_one_core() -> int | None:
    """Pin this process to one CPU core and numba to one thread (the paper's single core).

    The core is the idlest one this process may run on (over a quarter-second sample of
    ``/proc/stat``), so a benchmark shares its core as little as possible on a busy machine;
    once pinned, calling this again keeps the same core.

    Returns:
        The core pinned to, or None where the platform cannot pin.
    """
    import numba

    numba.set_num_threads(1)
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    core = allowed[0]
    if len(allowed) > 1:
        before = _idle_ticks()
        time.sleep(0.25)
        after = _idle_ticks()
        core = max(allowed, key=lambda c: after.get(c, 0) - before.get(c, 0))
    os.sched_setaffinity(0, {core})
    return core


@contextlib.contextmanager
def one_core() -> Iterator[int | None]:
    """Run the ``with`` body pinned by :func:`pin_to_one_core`; restore the affinity after.

    Yields:
        The core pinned to (None where the platform cannot pin).
    """
    import numba

    threads = numba.get_num_threads()
    allowed = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    try:
        yield pin_to_one_core()
    finally:
        numba.set_num_threads(threads)
        if allowed is not None:
            os.sched_setaffinity(0, allowed)


def _idle_ticks() -> dict[int, int]:
    """Idle + iowait clock ticks of each CPU since boot (empty where /proc/stat is missing)."""
    ticks: dict[int, int] = {}
    try:
        with open("/proc/stat") as stat:
            for line in stat:
                name, *fields = line.split()
                if name.startswith("cpu") and name[3:].isdigit() and len(fields) >= 5:
                    ticks[int(name[3:])] = int(fields[3]) + int(fields[4])
    except OSError:
        pass
    return ticks


def sample_ns(fn: Callable[[], object], n: int, warmup: int = 10) -> np.ndarray:
    """Call ``fn`` ``warmup`` times untimed, then ``n`` times; return each call's duration in ns."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    for _ in range(warmup):
        fn()
    clock = time.perf_counter_ns
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        start = clock()
        fn()
        out[i] = clock() - start
    return out


def summarize_ns(samples_ns: np.ndarray) -> dict[str, float]:
    """Median, 99th percentile and maximum of duration samples, in microseconds."""
    us = np.asarray(samples_ns, dtype=np.float64) / 1e3
    return {
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "max_us": float(us.max()),
        "n": int(us.size),
    }
