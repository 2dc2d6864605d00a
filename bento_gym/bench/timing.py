"""Timing helpers shared by the benchmarks: per-call wall-clock samples and their summary.

Benchmarks report medians and tail percentiles of many samples, and ratios against a baseline
measured in the same process, because these machines are shared and noisy.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np

__all__ = ["pin_to_one_core", "sample_ns", "summarize_ns"]


def pin_to_one_core() -> None:
    """Pin this process to one CPU core and numba to one thread (the paper's single core)."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    import numba

    numba.set_num_threads(1)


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
