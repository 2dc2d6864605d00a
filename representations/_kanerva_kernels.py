"""Numba kernels of Kanerva and selective Kanerva coding.

Prototypes are stored as float32 in a (d, K) structure-of-arrays layout and streamed once per
observation in blocks of ``BLOCK``. A squared distance is accumulated in float64 over the
dimensions in order 0, 1, ..., d-1 (``acc = 0; acc += (float64(p_j) - u_j) ** 2``), so any
reference that sums the same float32 values in the same order ranks identically.

Selection of the ``c`` nearest (ties broken by the lower prototype index) is exact and
allocation-free:

1. A threshold is estimated from the first ``S`` prototypes (uniform random, so a fair sample):
   the ``r``-th smallest sample distance, ``r`` a few standard deviations above the expected
   number of sample prototypes among the ``c`` nearest.
2. One fused pass collects every prototype with distance <= threshold as a candidate.
3. If at least ``c`` and at most ``cap`` prototypes qualified, quickselect on the candidates
   finds the ``c``-th distance; otherwise (rare) an exact pass over all ``K`` distances does.
   Either way the result is identical; only the speed differs.

Scratch layouts (allocated once by the coder):

- ``fparams`` float64 (2, d): rows ``low`` and ``1 / (high - low)``.
- ``fbuf`` float64: ``[u (d) | block (n_block) | sample (S) | work (max(S, cap)) | cand (cap) |
  dist (c) | tmp (c)]``; ``ibuf`` int64: ``[cand_index (cap) | tmp (c)]``;
  ``full`` float64 (K,) for the exact path.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._scaling import _clip_scaled
from .config import FASTMATH

__all__ = [
    "_kanerva_batch",
    "_kanerva_encode",
    "_quickselect",
    "_skc_batch",
    "_skc_encode",
    "_sqdist_block",
    "_stable_sort_pairs",
]

_INSERTION_RUN = 16


@njit(cache=True, fastmath=FASTMATH)
def _scale_unit(x, fparams, u):  # pragma: no cover - compiled
    for j in range(x.shape[0]):
        v = x[j]
        if v != v:
            return -1
        u[j] = _clip_scaled(v, fparams[0, j], fparams[1, j], 1.0)
    return 0


@njit(cache=True, fastmath=FASTMATH)
def _sqdist_block(protos, u, start, stop, out):  # pragma: no cover - compiled
    """``out[i - start]`` = squared distance from ``u`` to prototype ``i`` in [start, stop)."""
    n = stop - start
    for i in range(n):
        out[i] = 0.0
    for j in range(u.shape[0]):
        uj = u[j]
        row = protos[j, start:stop]
        for i in range(n):
            diff = np.float64(row[i]) - uj
            out[i] += diff * diff


@njit(cache=True)
def _quickselect(a, n, k):  # pragma: no cover - compiled
    """Return the k-th smallest (0-based) of ``a[:n]``, reordering ``a[:n]`` in place.

    Hoare's FIND (Wirth's formulation) with a median-of-three pivot value: the scans stop at
    elements equal to the pivot, so they never leave ``[lo, hi]``.
    """
    lo = 0
    hi = n - 1
    while lo < hi:
        mid = (lo + hi) // 2
        p, q, r = a[lo], a[mid], a[hi]
        if p > q:
            p, q = q, p
        if q > r:
            q = r
            if p > q:
                q = p
        pivot = q
        i = lo
        j = hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while pivot < a[j]:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if j < k:
            lo = i
        if k < i:
            hi = j
    return a[k]


@njit(cache=True)
def _stable_sort_pairs(v, ix, n, tv, ti):  # pragma: no cover - compiled
    """Sort ``v[:n]`` ascending, carrying ``ix``, stably (ties keep their order); tv/ti scratch."""
    for lo in range(0, n, _INSERTION_RUN):
        hi = min(lo + _INSERTION_RUN, n)
        for i in range(lo + 1, hi):
            key = v[i]
            kix = ix[i]
            j = i - 1
            while j >= lo and v[j] > key:
                v[j + 1] = v[j]
                ix[j + 1] = ix[j]
                j -= 1
            v[j + 1] = key
            ix[j + 1] = kix
    width = _INSERTION_RUN
    sv, si, dv, di = v, ix, tv, ti
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i = lo
            j = mid
            k = lo
            while i < mid and j < hi:
                if sv[j] < sv[i]:
                    dv[k] = sv[j]
                    di[k] = si[j]
                    j += 1
                else:
                    dv[k] = sv[i]
                    di[k] = si[i]
                    i += 1
                k += 1
            while i < mid:
                dv[k] = sv[i]
                di[k] = si[i]
                i += 1
                k += 1
            while j < hi:
                dv[k] = sv[j]
                di[k] = si[j]
                j += 1
                k += 1
        sv, si, dv, di = dv, di, sv, si
        width *= 2
    if sv is not v:
        v[:n] = sv[:n]
        ix[:n] = si[:n]


@njit(cache=True, fastmath=FASTMATH)
def _kanerva_encode(x, fparams, protos, r2, fbuf, out):  # pragma: no cover - compiled
    """Write the indices of prototypes with squared distance < r2 into ``out``; count, -1 NaN."""
    d = x.shape[0]
    u = fbuf[:d]
    block = fbuf[d:]
    if _scale_unit(x, fparams, u) < 0:
        return -1
    K = protos.shape[1]
    B = block.shape[0]
    count = 0
    for start in range(0, K, B):
        stop = min(start + B, K)
        _sqdist_block(protos, u, start, stop, block)
        for i in range(stop - start):
            if block[i] < r2:
                out[count] = start + i
                count += 1
    return count


@njit(cache=True, fastmath=FASTMATH)
def _kanerva_batch(X, fparams, protos, r2, fbuf, row):  # pragma: no cover - compiled
    """Ragged Kanerva features of every row of ``X``: (flat indices, offsets of length T+1)."""
    T = X.shape[0]
    offsets = np.zeros(T + 1, dtype=np.int64)
    flat = np.empty(max(16, T), dtype=np.int64)
    total = 0
    for r in range(T):
        n = _kanerva_encode(X[r], fparams, protos, r2, fbuf, row)
        if n < 0:
            return flat[:0], offsets[:0]
        if total + n > flat.shape[0]:
            grown = np.empty(max(2 * flat.shape[0], total + n), dtype=np.int64)
            grown[:total] = flat[:total]
            flat = grown
        flat[total : total + n] = row[:n]
        total += n
        offsets[r + 1] = total
    return flat[:total].copy(), offsets


@njit(cache=True, fastmath=FASTMATH)
def _emit(dist, index, m, c, kth, out_idx, out_d):  # pragma: no cover - compiled
    """Copy the c entries with (dist, index) <= (kth, largest tied index) into the outputs.

    ``dist[:m]`` are in ascending index order; ``index`` is None for positions = indices.
    """
    below = 0
    for i in range(m):
        if dist[i] < kth:
            below += 1
    ties = c - below
    k = 0
    for i in range(m):
        di = dist[i]
        if di < kth or (di == kth and ties > 0):
            if di == kth:
                ties -= 1
            out_idx[k] = i if index is None else index[i]
            out_d[k] = di
            k += 1


@njit(cache=True, fastmath=FASTMATH)
def _skc_encode(
    x, fparams, protos, c, n_block, n_sample, rank, cap, real, fbuf, ibuf, full, out
):  # pragma: no cover - compiled
    """Write the c nearest prototypes into ``out`` (index order; (distance, index) if real).

    Returns 0, 1 when the exact fallback pass was needed, or -1 for a NaN in ``x``.
    """
    d = x.shape[0]
    K = protos.shape[1]
    n_work = max(n_sample, cap)
    u = fbuf[:d]
    o = d
    block = fbuf[o : o + n_block]
    o += n_block
    sample = fbuf[o : o + n_sample]
    o += n_sample
    work = fbuf[o : o + n_work]
    o += n_work
    cand = fbuf[o : o + cap]
    o += cap
    dist = fbuf[o : o + c]
    tmp = fbuf[o + c : o + 2 * c]
    cand_ix = ibuf[:cap]
    tmp_ix = ibuf[cap : cap + c]
    if _scale_unit(x, fparams, u) < 0:
        return -1
    status = 0
    done = False
    if n_sample < K:
        _sqdist_block(protos, u, 0, n_sample, sample)
        work[:n_sample] = sample
        thr = _quickselect(work, n_sample, rank - 1)
        m = 0
        for i in range(n_sample):
            if sample[i] <= thr:
                cand[m] = sample[i]
                cand_ix[m] = i
                m += 1
        overflow = False
        for start in range(n_sample, K, n_block):
            stop = min(start + n_block, K)
            _sqdist_block(protos, u, start, stop, block)
            for i in range(stop - start):
                if block[i] <= thr:
                    if m == cap:
                        overflow = True
                        break
                    cand[m] = block[i]
                    cand_ix[m] = start + i
                    m += 1
            if overflow:
                break
        if not overflow and m >= c:
            work[:m] = cand[:m]
            kth = _quickselect(work, m, c - 1)
            _emit(cand, cand_ix, m, c, kth, out, dist)
            done = True
        else:
            status = 1
    if not done:
        for start in range(0, K, n_block):
            stop = min(start + n_block, K)
            _sqdist_block(protos, u, start, stop, full[start:stop])
        kth = _quickselect(full, K, c - 1)
        # The selection reordered ``full``: recompute the distances in index order.
        for start in range(0, K, n_block):
            stop = min(start + n_block, K)
            _sqdist_block(protos, u, start, stop, full[start:stop])
        _emit(full, None, K, c, kth, out, dist)
    if real:
        _stable_sort_pairs(dist, out, c, tmp, tmp_ix)
    return status


@njit(cache=True, fastmath=FASTMATH)
def _skc_batch(
    X, fparams, protos, c, n_block, n_sample, rank, cap, real, fbuf, ibuf, full, out
):  # pragma: no cover - compiled
    """Encode each row of ``X`` into ``out[r]``; return the number of exact fallback passes."""
    fallbacks = 0
    for r in range(X.shape[0]):
        status = _skc_encode(
            X[r], fparams, protos, c, n_block, n_sample, rank, cap, real, fbuf, ibuf, full, out[r]
        )
        if status < 0:
            return -1
        fallbacks += status
    return fallbacks
