"""Numba compile flags of bento_gym's kernels, in one place, and numba's per-process start-up.

Numba's on-disk cache (``cache=True``) loads pickled index files from ``__pycache__``: only
use it where that directory is trusted. ``BENTO_GYM_NO_CACHE=1`` turns it off (every process
then compiles its kernels afresh, a second or so each). It is also off under
``NUMBA_BOUNDSCHECK=1``, because numba's cache ignores that flag and would load unchecked code.
"""

from __future__ import annotations

import os

import numba

__all__ = ["CACHE", "NO_CACHE_ENV", "load_registries"]

NO_CACHE_ENV = "BENTO_GYM_NO_CACHE"


def _cache_enabled() -> bool:
    value = os.environ.get(NO_CACHE_ENV, "").strip()
    if value not in ("", "0", "1"):
        raise ValueError(f"{NO_CACHE_ENV} must be 0 or 1 (or unset), got {value!r}")
    return value != "1" and not numba.config.BOUNDSCHECK


CACHE: bool = _cache_enabled()
"""Whether bento_gym's kernels are cached on disk (``cache=CACHE`` in every ``numba.njit``)."""


def load_registries() -> None:
    """Load numba's typing and target registries now, in this process.

    numba loads them on a process's first compile or first load from the cache (about half a
    second). Loaded before a sweep forks its workers and compiling processes, they are
    inherited instead of loaded again in each.
    """
    from numba.core.registry import cpu_target

    cpu_target.typing_context.refresh()
    cpu_target.target_context.refresh()
