"""Jitted scaling of one observation component into coder units, shared by every kernel.

``_clip_scaled(v, low, scale, top) = min(max((v - low) * scale, 0), top)``: out-of-range and
infinite values land on the bounds. NaN must be rejected by the caller before this is used.
"""

from __future__ import annotations

from numba import njit

from .config import CACHE, FASTMATH

__all__ = ["_clip_scaled"]


@njit(cache=CACHE, inline="always", fastmath=FASTMATH)
def _clip_scaled(v, low, scale, top):  # pragma: no cover - compiled
    s = (v - low) * scale
    if s < 0.0:
        return 0.0
    if s > top:
        return top
    return s
