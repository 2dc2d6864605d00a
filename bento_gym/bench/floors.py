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


def _median_us_per_row(run: object, X: np.ndarray, chunk: int) -> float:
    """Median over calls of ``run(rows)`` on the chunks of ``chunk`` rows of ``X``, per row.

    Short calls, so that the median drops the ones the OS preempted on a shared machine.
    """
    chunks = [X[i : i + chunk] for i in range(0, len(X) - chunk + 1, chunk)]
    if not chunks:
        raise ValueError(f"X must have at least chunk={chunk} rows, got {len(X)}")
    run(chunks[0])  # compiles
    times = []
    for rows in chunks:
        t0 = time.perf_counter_ns()
        run(rows)
        times.append(time.perf_counter_ns() - t0)
    return float(np.median(times)) / 1e3 / chunk


def skc_floor_us(coder: SelectiveKanervaCoder, X: np.ndarray, chunk: int = 128) -> float:
    """Microseconds per observation of the SKC floor for ``coder`` over the rows of ``X``."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    dtype = np.float32 if coder.precision == "float32" else np.float64
    dist = np.empty(coder.n_features, dtype=dtype)
    u = np.empty(coder.n_dims, dtype=dtype)
    out = coder.out_buffer()  # one output row, reused, as an online caller would
    params = (coder._fparams, coder._protos, coder.n_features, dist, u, out)
    return _median_us_per_row(lambda rows: _skc_floor(rows, *params), X, chunk)


def tc_floor_us(coder: TileCoder, X: np.ndarray, chunk: int = 128) -> float:
    """Microseconds per observation of the TC floor for ``coder`` over the rows of ``X``."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    mode, memory = (MODE_DENSE, 0) if coder.memory is None else (MODE_MODULAR, coder.memory)
    out = coder.out_buffer()
    params = (coder._fparams, coder._geom, np.zeros(2, dtype=np.int64), mode, memory, out)
    return _median_us_per_row(lambda rows: _tc_floor(rows, *params), X, chunk)
