"""Compute floors of the coders' encode, timed in the same process as the coders themselves.

A floor is the arithmetic an encode cannot avoid, run in one compiled loop over many
observations (no Python call, no selection, no table), so ``ours / floor`` says how much of
our time goes to what the floor leaves out:

- SKC: scale the observation, compute all ``K`` squared distances to the same blocked
  prototypes with the coders' own distance kernel (vectorised over prototypes), and copy ``c``
  indices into one output row; no selection.
- TC: the coordinate arithmetic of every tiling and, for hashed coders, the splitmix64 hash of
  each tile key (the coders' own kernel in ``"modular"`` mode, so no table lookups).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from representations import SelectiveKanervaCoder, TileCoder
from representations._kanerva_kernels import _scale_unit, _sqdist_block
from representations._tile_kernels import MODE_DENSE, MODE_MODULAR, _tc_encode

__all__ = ["skc_floor_us", "tc_floor_us"]

REPEATS = 5
"""Timed passes over the observations; the floor is their median per observation."""


@njit(cache=True)
def _skc_floor(X, fparams, protos, K, dist, u, out):  # pragma: no cover - compiled
    check = 0.0
    for r in range(X.shape[0]):
        _scale_unit(X[r], fparams, u)
        _sqdist_block(protos, u, 0, K, dist)
        for i in range(out.shape[0]):
            out[i] = i + r
        check += dist[r % K]  # keeps the distances live
    return check


@njit(cache=True)
def _tc_floor(X, fparams, geom, table, mode, memory, out):  # pragma: no cover - compiled
    check = 0
    for r in range(X.shape[0]):
        _tc_encode(X[r], fparams, geom, table, mode, memory, out)
        check += out[r % out.shape[0]]
    return check


def _median_us_per_row(run: object, n_rows: int) -> float:
    run()  # compiles
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter_ns()
        run()
        times.append(time.perf_counter_ns() - t0)
    return float(np.median(times)) / 1e3 / n_rows


def skc_floor_us(coder: SelectiveKanervaCoder, X: np.ndarray) -> float:
    """Microseconds per observation of the SKC floor for ``coder`` over the rows of ``X``."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    dtype = np.float32 if coder.precision == "float32" else np.float64
    dist = np.empty(coder.n_features, dtype=dtype)
    u = np.empty(coder.n_dims, dtype=dtype)
    out = coder.out_buffer()  # one output row, reused, as an online caller would
    args = (X, coder._fparams, coder._protos, coder.n_features, dist, u, out)
    return _median_us_per_row(lambda: _skc_floor(*args), X.shape[0])


def tc_floor_us(coder: TileCoder, X: np.ndarray) -> float:
    """Microseconds per observation of the TC floor for ``coder`` over the rows of ``X``."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    mode, memory = (MODE_DENSE, 0) if coder.memory is None else (MODE_MODULAR, coder.memory)
    out = coder.out_buffer()
    args = (X, coder._fparams, coder._geom, np.zeros(2, dtype=np.int64), mode, memory, out)
    return _median_us_per_row(lambda: _tc_floor(*args), X.shape[0])
