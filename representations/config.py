"""Compile flags and tuning constants of the representations kernels, in one place.

``FASTMATH`` stays off: the selective Kanerva ranking must equal a reference that sums squared
differences in the same order, and fast-math would let LLVM reorder those sums.
"""

from __future__ import annotations

import os

import numba

__all__ = [
    "BLOCK",
    "CACHE",
    "FASTMATH",
    "FILTER_FASTMATH",
    "INTERNAL",
    "SAMPLE_HITS",
    "SAMPLE_MIN",
    "SAMPLE_SIGMAS",
    "TABLE_LOAD",
]

FASTMATH = False
"""Never reorder floating-point sums (rankings must be reproducible bit for bit)."""

FILTER_FASTMATH = {"contract"}
"""The selective Kanerva filter pass may fuse multiply-adds (nothing else): its rounding error
is bounded either way and only widens the candidate set, never the ranking."""

CACHE = not numba.config.BOUNDSCHECK and os.environ.get("BENTO_GYM_NO_CACHE", "") != "1"
"""Cache compiled kernels on disk, except under ``NUMBA_BOUNDSCHECK=1`` (numba's cache ignores
that flag and would load the unchecked machine code) or ``BENTO_GYM_NO_CACHE=1`` (the cache
loads pickled index files, so its directory must be trusted)."""

INTERNAL = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}
"""numba options of a kernel that only other kernels call: numba builds no Python or C wrapper
for it (they cost a fraction of a second each on a cold cache); it cannot be called from
Python."""

BLOCK = 4096
"""Prototypes per storage block: long sequential runs per dimension for the prefetcher, and the
block's distances still fit in L1/L2 cache."""

SAMPLE_MIN = 512
"""Fewest prototypes in the selective Kanerva threshold sample."""

SAMPLE_HITS = 16
"""Expected number of the c nearest prototypes inside the threshold sample."""

SAMPLE_SIGMAS = 3.0
"""Safety margin of the threshold, in binomial standard deviations of the sample count."""

TABLE_LOAD = 2
"""Tile hash table slots per memory entry (open addressing stays short at load <= 1/2)."""
