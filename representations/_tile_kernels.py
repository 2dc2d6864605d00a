"""Numba kernels of the tile coder: tile keys, the collision-free index table, modular hashing.

Layouts (built and validated by ``TileCoder``):

- ``fparams`` float64 (3, d): rows ``low``, ``scale = tiles * tilings / (high - low)`` and
  ``top = tiles * tilings``.
- ``geom`` int64 (3 + tilings, d): rows ``tiles``, ``radix`` (``tiles + 1``, or ``tiles`` when the
  dimension wraps), ``wrap`` (0/1), then one row of offsets ``(t * displacement) % tilings`` per
  tiling ``t``.
- ``table`` int64 (2 + 2 * cap,): ``[count, overfull, key_0, value_0, key_1, value_1, ...]``,
  an open addressing table (linear probing, ``cap`` a power of two, value -1 = empty slot; a
  key and its value share a cache line).

The key of a tile is its dense index ``t * prod(radix) + row-major coordinates`` in wrapping
64-bit arithmetic, so keys are exact (collision-free) while the dense count is below 2**63.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._scaling import _clip_scaled
from .config import CACHE, FASTMATH

__all__ = ["MODE_DENSE", "MODE_MODULAR", "MODE_TABLE", "_tc_encode", "_tc_encode_batch"]

MODE_DENSE = 0
MODE_TABLE = 1
MODE_MODULAR = 2

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@njit(cache=CACHE, inline="always")
def _mix(key):  # pragma: no cover - compiled
    # splitmix64 finalizer: spreads structured tile keys over all 64 bits.
    z = np.uint64(key)
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@njit(cache=CACHE, inline="always")
def _modular(key, memory):  # pragma: no cover - compiled
    return np.int64(_mix(key) % np.uint64(memory))


@njit(cache=CACHE, inline="always")
def _table_index(table, key, memory):  # pragma: no cover - compiled
    cap = (table.shape[0] - 2) // 2
    mask = cap - 1
    slot = np.int64(_mix(key) & np.uint64(mask))
    while True:
        value = table[3 + 2 * slot]
        if value < 0:
            break
        if table[2 + 2 * slot] == key:
            return value
        slot = (slot + 1) & mask
    count = table[0]
    if count >= memory:
        table[1] += 1
        return _modular(key, memory)
    table[2 + 2 * slot] = key
    table[3 + 2 * slot] = count
    table[0] = count + 1
    return count


@njit(cache=CACHE, fastmath=FASTMATH)
def _tc_encode(x, fparams, geom, table, mode, memory, out):  # pragma: no cover - compiled
    """Write the tile index of every tiling for ``x`` into ``out``; -1 NaN, -2 wrong length."""
    n = out.shape[0]
    d = x.shape[0]
    if d != fparams.shape[1]:
        return -2
    for t in range(n):
        out[t] = t
    for i in range(d):
        v = x[i]
        if v != v:
            return -1
        top = fparams[2, i]
        q = np.int64(_clip_scaled(v, fparams[0, i], fparams[1, i], top))
        qmax = np.int64(top)
        if q > qmax:
            q = qmax
        qd = q // n
        qr = q - qd * n
        tiles = geom[0, i]
        radix = geom[1, i]
        wrap = geom[2, i] != 0
        for t in range(n):
            c = qd
            if qr + geom[3 + t, i] >= n:
                c += 1
            if wrap and c >= tiles:
                c -= tiles
            out[t] = out[t] * radix + c
    if mode == MODE_TABLE:
        for t in range(n):
            out[t] = _table_index(table, out[t], memory)
    elif mode == MODE_MODULAR:
        for t in range(n):
            out[t] = _modular(out[t], memory)
    return 0


@njit(cache=CACHE, fastmath=FASTMATH)
def _tc_encode_batch(X, fparams, geom, table, mode, memory, out):  # pragma: no cover - compiled
    """Encode each row of ``X`` into the same row of ``out``; return the first NaN row or -1."""
    for r in range(X.shape[0]):
        if _tc_encode(X[r], fparams, geom, table, mode, memory, out[r]) < 0:
            return r
    return -1
