"""Numba kernels of Kanerva and selective Kanerva coding.

Prototypes are stored as float32 in a blocked structure-of-arrays layout (n_blocks, d, B):
block ``b`` holds prototypes ``b * B ... b * B + B - 1`` one dimension after the other, so one
observation streams through the whole array once, sequentially. A squared distance is
accumulated over the dimensions in order 0, 1, ..., d-1 (``acc = 0; acc += (p_j - u_j) ** 2``)
in the floating type of the scratch buffers: float64 (``p_j`` converted exactly) or float32
(``u`` rounded to float32 first). A reference doing the same operations in the same order
ranks identically.

Selection of the ``c`` nearest (ties broken by the lower prototype index) is exact and
allocation-free:

1. A cheap filter value ``g_i = ||p_i||^2 + ||u||^2 - 2 p_i . u`` is computed for every
   prototype in float32 (vectorised over prototypes, fused multiply-adds allowed), with a
   proven bound ``|g_i - D_i| <= E`` against the reference distance ``D_i``
   (``_filter_margin``).
2. A threshold is estimated from the first ``S`` filter values (uniform random prototypes, so
   a fair sample): a value at or a little above the ``r``-th smallest (a few bisection
   steps), ``r`` a few standard deviations above the expected number of sample prototypes
   among the ``c`` nearest; every prototype under it is collected as a candidate.
3. With ``gamma`` the c-th smallest candidate filter value, every prototype among the c
   nearest has ``g_i <= gamma + 2 E`` (at least c prototypes have ``D <= gamma + E``), so
   only those are kept. If exactly c remain (the usual case) they are the c nearest with no
   tie at the c-th; otherwise their exact distances are computed in the reference order and
   the ``c``-th is selected exactly among them. If the sample's threshold admitted fewer than
   c candidates (rare), every prototype becomes a candidate and step 3 runs again. Either
   way the result is identical; only the speed differs. Ties at the ``c``-th distance go to
   the lower indices. A small K takes the same path, its sample being every prototype.

Scratch layouts (allocated once by the coder):

- ``protos`` float32 (n_blocks, 2 d + 1, B), B = ``BLOCK``: per block, one row per dimension,
  the squared norms, then the block's prototypes one after the other (for gathering
  candidates). Kanerva coding takes it so; selective Kanerva coding takes its flat view.
- ``fparams`` float64 (2, d): rows ``low`` and ``1 / (high - low)``.
- ``ibuf`` int64: ``[K, c, S, r, real | tmp_index (c) | cand_index (K)]``.
- ``fbuf`` float64 or float32: ``[u (d) | dist (c) | tmp (c) | work (K) | cand (K)]``.
- ``gbuf`` float32: ``[q (d) | g (K)]``; ``flags`` uint8: ``max(S, B)`` bytes rounded up to
  64, for the candidate search, and ``words`` its uint64 view.

Separate typed buffers rather than views of one: each kind of ``ndarray.view`` costs numba a
quarter of a second to compile, against a few tens of nanoseconds per extra argument. The
candidate buffers hold every prototype but are touched only as far as the candidates reach
(all K only when the threshold failed).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.cpython.unsafe.numbers import trailing_zeros

from ._scaling import _clip_scaled
from .config import BLOCK, CACHE, FASTMATH, FILTER_FASTMATH, INTERNAL

__all__ = ["HEADER", "_kanerva_batch", "_kanerva_encode", "_skc_encode", "_skc_encode_real"]

_INSERTION_RUN = 16
_BISECTIONS = 10
_BISECTIONS_EXACT = 16
# Kernels called from one place only are inlined into it (``inline="always"``): one compiled
# function fewer in the chain, each of which re-optimizes everything under it on a cold cache.
# A large one is written into its caller instead: numba copies an inlined function's IR twice
# per call site, block by block with its whole scope. Inlined code takes the caller's
# fast-math flags; here both sides compile without them (``_filter_rows``, with its own,
# stays apart).
# Constants passed to a kernel go through ``np.int64``: numba types a bare literal as
# ``Literal[int]`` and compiles the callee once more for it (seconds on a cold cache).


@njit(cache=CACHE, fastmath=FASTMATH, **INTERNAL)
def _scale_unit(x, fparams, u):  # pragma: no cover - compiled
    if x.shape[0] != fparams.shape[1]:
        return -2
    for j in range(x.shape[0]):
        v = x[j]
        if v != v:
            return -1
        u[j] = _clip_scaled(v, fparams[0, j], fparams[1, j], 1.0)
    return 0


@njit(cache=CACHE, fastmath=FASTMATH, **INTERNAL)
def _sqdist_rows(rows, u, start, stop, out):  # pragma: no cover - compiled
    """``out[i - start]`` = squared distance from ``u`` to column ``i`` of ``rows`` (d, B).

    The arithmetic type is that of ``u`` and ``out`` (float64, or float32 for speed); the
    dimensions are summed in order, four per pass over the block to save loads and stores.
    """
    n = stop - start
    d = u.shape[0]
    for i in range(n):
        out[i] = 0.0
    j = 0
    while j + 4 <= d:
        u0, u1, u2, u3 = u[j], u[j + 1], u[j + 2], u[j + 3]
        r0 = rows[j, start:stop]
        r1 = rows[j + 1, start:stop]
        r2 = rows[j + 2, start:stop]
        r3 = rows[j + 3, start:stop]
        for i in range(n):
            acc = out[i]
            a = r0[i] - u0
            acc += a * a
            a = r1[i] - u1
            acc += a * a
            a = r2[i] - u2
            acc += a * a
            a = r3[i] - u3
            acc += a * a
            out[i] = acc
        j += 4
    while j < d:
        uj = u[j]
        r0 = rows[j, start:stop]
        for i in range(n):
            a = r0[i] - uj
            out[i] += a * a
        j += 1


@njit(cache=CACHE, fastmath=FASTMATH, **INTERNAL)
def _sqdist_block(protos, u, start, stop, out):  # pragma: no cover - compiled
    """``out[i - start]`` = squared distance from ``u`` to prototype ``i`` in [start, stop)."""
    B = protos.shape[2]
    pos = start
    while pos < stop:
        b = pos // B
        lo = pos - b * B
        hi = min(B, lo + stop - pos)
        _sqdist_rows(protos[b], u, lo, hi, out[pos - start :])
        pos += hi - lo


@njit(cache=CACHE, inline="always")
def _heapsort(a, lo, hi):  # pragma: no cover - compiled
    """Sort ``a[lo:hi]`` ascending in place (heapsort: O(n log n), no allocation).

    Written out rather than ``ndarray.sort``, whose generic implementation takes a second to
    compile on a cold cache for a path that almost never runs.
    """
    n = hi - lo
    for start in range(n // 2 - 1, -1, -1):
        _sift_down(a, lo, np.int64(start), n)
    for end in range(n - 1, 0, -1):
        a[lo], a[lo + end] = a[lo + end], a[lo]
        _sift_down(a, lo, np.int64(0), end)


@njit(cache=CACHE, **INTERNAL)
def _sift_down(a, lo, root, n):  # pragma: no cover - compiled
    """Restore the max-heap ``a[lo:lo + n]`` below ``root``."""
    while 2 * root + 1 < n:
        child = 2 * root + 1
        if child + 1 < n and a[lo + child] < a[lo + child + 1]:
            child += 1
        if a[lo + root] >= a[lo + child]:
            return
        a[lo + root], a[lo + child] = a[lo + child], a[lo + root]
        root = child


@njit(cache=CACHE, inline="always")
def _quickselect(a, n, k):  # pragma: no cover - compiled
    """Return the k-th smallest (0-based) of ``a[:n]``, reordering ``a[:n]`` in place.

    Quickselect with a median-of-three pivot and a branchless Lomuto partition (random
    distances would mispredict about every other branch of a classic partition). Ranges of
    at most 16 are insertion-sorted; after too many rounds (many equal values) the remaining
    range is heap-sorted, which bounds the worst case by O(n log n).
    """
    lo = np.int64(0)
    hi = n - 1
    rounds = 0
    limit = 8
    size = n
    while size > 0:
        limit += 2
        size >>= 1
    while hi - lo >= _INSERTION_RUN:
        rounds += 1
        if rounds > limit:
            _heapsort(a, lo, hi + 1)
            return a[k]
        mid = (lo + hi) // 2
        if a[mid] < a[lo]:
            a[mid], a[lo] = a[lo], a[mid]
        if a[hi] < a[lo]:
            a[hi], a[lo] = a[lo], a[hi]
        if a[hi] < a[mid]:
            a[hi], a[mid] = a[mid], a[hi]
        a[mid], a[hi] = a[hi], a[mid]
        pivot = a[hi]
        m = lo
        for i in range(lo, hi):
            t = a[i]
            a[i] = a[m]
            a[m] = t
            m += t < pivot
        a[hi] = a[m]
        a[m] = pivot
        if k == m:
            return pivot
        if k < m:
            hi = m - 1
        else:
            lo = m + 1
    for i in range(lo + 1, hi + 1):
        key = a[i]
        j = i - 1
        while j >= lo and a[j] > key:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = key
    return a[k]


@njit(cache=CACHE, inline="always")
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
        for i in range(n):
            v[i] = sv[i]
            ix[i] = si[i]


@njit(cache=CACHE, fastmath=FASTMATH)
def _kanerva_encode(x, fparams, protos, r2, fbuf, out):  # pragma: no cover - compiled
    """Write the indices of prototypes with squared distance < r2 into ``out``.

    Returns their count, or -1 for a NaN and -2 for a wrong length of ``x``.
    """
    d = fparams.shape[1]
    u = fbuf[:d]
    block = fbuf[d:]
    status = _scale_unit(x, fparams, u)
    if status < 0:
        return status
    K = out.shape[0]
    B = protos.shape[2]
    count = 0
    for start in range(0, K, B):
        stop = min(start + B, K)
        _sqdist_block(protos, u, start, stop, block)
        for i in range(stop - start):
            if block[i] < r2:
                out[count] = start + i
                count += 1
    return count


@njit(cache=CACHE, fastmath=FASTMATH)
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


@njit(cache=CACHE, fastmath=FASTMATH, inline="always")
def _count_le(a, n, t):  # pragma: no cover - compiled
    count = 0
    for i in range(n):
        count += a[i] <= t
    return count


@njit(cache=CACHE, fastmath=FASTMATH, **INTERNAL)
def _bracket(a, n, rank, steps):  # pragma: no cover - compiled
    """Values ``lo < hi`` with ``count(a[:n] <= lo) = below < rank <= count(a[:n] <= hi)``.

    Bisection on the value with vectorised counting (no data-dependent branches, unlike a
    partition). ``a`` must be non-negative; returns ``(lo, hi, below)``.
    """
    hi = a[0]
    for i in range(n):
        hi = max(hi, a[i])
    lo = a.dtype.type(-1.0)
    below = 0
    for _ in range(steps):
        # Compare in the array's own type so the counting loop vectorises without conversions.
        mid = a.dtype.type(0.5 * (lo + hi))
        if mid <= lo or mid >= hi:
            break
        count = _count_le(a, n, mid)
        if count >= rank:
            hi = mid
        else:
            lo = mid
            below = count
    return lo, hi, below


@njit(cache=CACHE, fastmath=FASTMATH, **INTERNAL)
def _kth_smallest(a, n, rank, work):  # pragma: no cover - compiled
    """The rank-th smallest (1-based) of the non-negative ``a[:n]``; ``work`` is scratch (n)."""
    lo, hi, below = _bracket(a, n, rank, np.int64(_BISECTIONS_EXACT))
    m = np.uint64(0)
    for i in range(n):
        v = a[i]
        work[m] = v
        m += np.uint64((v > lo) & (v <= hi))
    return _quickselect(work, np.int64(m), rank - below - 1)


_PACK = np.uint64(0x0102040810204080)
"""Times eight 0/1 bytes in a little-endian word, its top byte holds them as eight bits."""


@njit(cache=CACHE, inline="always")
def _popcount(x):  # pragma: no cover - compiled
    """Number of set bits of the uint64 ``x`` (SWAR)."""
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return np.int64((x * np.uint64(0x0101010101010101)) >> np.uint64(56))


@njit(cache=CACHE, fastmath=FASTMATH, inline="always")
def _collect(dist, n, first, thr, cand, cand_ix, m, flags, words):  # pragma: no cover
    """Append ``dist[i] <= thr`` (index ``first + i``) to the candidates from position m.

    A vectorised pass writes one byte per entry (1 for a hit) into ``flags`` (uint8, at least
    ``n`` rounded up to 64; ``words`` is its uint64 view); each 64 bytes are packed into one
    bit mask (a multiply per eight bytes) and only the set bits are visited: a few percent of
    the entries qualify, and one mask per 64 entries keeps the mispredicted loop exits few.
    Candidates stay in ascending index order. Returns the new count, or -1 when the buffers
    might not hold all ``n`` (the caller then falls back).
    """
    if m < 0 or m + n > cand.shape[0]:
        return -1
    n_masks = (n + 63) // 64
    for i in range(n):
        flags[i] = dist[i] <= thr
    for i in range(n, n_masks * 64):
        flags[i] = 0
    # Unsigned positions spare numba's negative-index wraparound code.
    pos = np.uint64(m)
    one = np.uint64(1)
    top = np.uint64(56)
    for w in range(n_masks):
        mask = np.uint64(0)
        for k in range(8):
            mask |= ((words[8 * w + k] * _PACK) >> top) << np.uint64(8 * k)
        base = w * 64
        # A counted loop: its exit is mispredicted once per mask, not once per hit.
        for _ in range(_popcount(mask)):
            i = base + np.int64(trailing_zeros(mask))
            cand[pos] = dist[i]
            cand_ix[pos] = first + i
            pos += one
            mask &= mask - one
    return np.int64(pos)


@njit(cache=CACHE, fastmath=FASTMATH, inline="always")
def _emit(dist, index, m, c, kth, out_idx, out_d):  # pragma: no cover - compiled
    """Copy the c entries with (dist, index) <= (kth, largest tied index) into the outputs.

    ``dist[:m]`` are the distances of the prototypes ``index[:m]``, in ascending index order.
    """
    below = 0
    for i in range(m):
        below += dist[i] < kth
    ties = c - below
    k = np.uint64(0)
    last = np.uint64(c)
    for i in range(m):
        if k == last:
            break
        di = dist[i]
        tie = (di == kth) & (ties > 0)
        ties -= tie
        # Branchless: written every time, kept (k advances) only for a selected entry.
        out_idx[k] = index[i]
        out_d[k] = di
        k += np.uint64((di < kth) | tie)


_U32 = 2.0**-24
"""Unit roundoff of float32."""

_BLOCK = np.uint64(BLOCK)

HEADER = 5
"""``ibuf`` starts with ``[K, c, S, r, real]`` (see the module docstring)."""
REAL = 4
"""``ibuf[REAL]``: 1 for a real-valued coder, whose encoding always computes distances."""


@njit(cache=CACHE, inline="always")
def _filter_margin(d):  # pragma: no cover - compiled
    """A bound ``E`` on ``|g_i - D_i|`` for every prototype ``i`` (see ``_skc_encode``).

    ``g_i = fl(||p_i||^2 + ||u||^2 + sum_j p_ij q_j)`` (float32, ``q_j = fl(-2 u_j)``, products
    fused or not) against the reference distance ``D_i``, all in the unit cube (so
    ``||p_i||^2, ||u||^2, D <= d`` and ``sum_j |p_ij q_j| <= 2 d``). With ``gamma(n) = n u /
    (1 - n u)``: summing the ``d + 2`` terms errs by at most ``gamma(d + 2)`` times their
    absolute sum ``4 d``; rounding ``||p||^2``, ``||u||^2`` and ``q`` to float32 by ``d u``,
    ``d u`` and ``2 d u``; the reference sum of ``d`` rounded squares of rounded differences
    by ``gamma(d + 2) d``. Underflow adds at most ``2 ** -126`` per operation. The result is
    doubled for slack, which also covers the float64 sums behind the norms and ``||u||^2``
    (errors below ``d ** 2 * 2 ** -53``); it still admits only a handful of extra candidates.
    """
    gamma = (d + 2) * _U32 / (1.0 - (d + 2) * _U32)
    return 2.0 * (gamma * 5.0 * d + 4.0 * _U32 * d + (3 * d + 4) * 2.0**-126)


@njit(cache=CACHE, **INTERNAL)
def _dim(q, j, first):  # pragma: no cover - compiled
    """Where row ``j`` of a block starts (``first`` + j rows) and ``q[j]``.

    Past the last dimension: the norm row and 0.
    """
    d = q.shape[0]
    if j < d:
        return first + np.uint64(j) * _BLOCK, q[j]
    return first + np.uint64(d) * _BLOCK, np.float32(0.0)


@njit(cache=CACHE, fastmath=FILTER_FASTMATH, **INTERNAL)
def _filter_rows(protos, b, q, shift, lo, hi, out):  # pragma: no cover - compiled
    """``out[i - lo] = P[b, d, i] + shift + sum_j P[b, j, i] * q[j]`` in float32.

    ``P`` is the blocked (n_blocks, 2 d + 1, BLOCK) prototype array, ``protos`` its flat
    view; block ``b`` holds the squared norms in row ``d``. Four dimensions per pass, summed
    pairwise (short dependency chains; the error bound of ``_filter_margin`` holds for any
    order and for fused multiply-adds, which ``FILTER_FASTMATH`` allows); a last pass short of
    four adds exact zeros.
    """
    d = q.shape[0]
    # Unsigned positions: no negative-index wraparound code, which would block vectorising.
    rows = np.uint64(2 * d + 1)
    first = (np.uint64(b) * rows) * _BLOCK + np.uint64(lo)
    norms = first + np.uint64(d) * _BLOCK
    n = np.uint64(hi - lo)
    for j in range(0, d, 4):
        p0, q0 = _dim(q, j, first)
        p1, q1 = _dim(q, j + 1, first)
        p2, q2 = _dim(q, j + 2, first)
        p3, q3 = _dim(q, j + 3, first)
        if j == 0:
            for k in range(n):
                s0 = protos[p0 + k] * q0 + protos[p1 + k] * q1
                s1 = protos[p2 + k] * q2 + protos[p3 + k] * q3
                out[k] = (protos[norms + k] + shift) + (s0 + s1)
        else:
            for k in range(n):
                s0 = protos[p0 + k] * q0 + protos[p1 + k] * q1
                s1 = protos[p2 + k] * q2 + protos[p3 + k] * q3
                out[k] += s0 + s1


@njit(cache=CACHE, inline="always")
def _filter_all(protos, q, shift, K, out):  # pragma: no cover - compiled
    """The filter values (see ``_filter_rows``) of all ``K`` prototypes into ``out[:K]``."""
    for start in range(0, K, BLOCK):
        stop = min(start + BLOCK, K)
        _filter_rows(protos, start // BLOCK, q, shift, 0, stop - start, out[start:])


@njit(cache=CACHE, inline="always", fastmath=FASTMATH)
def _exact_dists(protos, u, index, m, out):  # pragma: no cover - compiled
    """``out[k]`` = squared distance to prototype ``index[k]``, as ``_sqdist_rows`` sums it.

    Reads the prototype-major copy in each block (rows ``d + 1`` on) of the flat prototypes:
    one cache line or two per prototype instead of one per dimension.
    """
    d = u.shape[0]
    rows, B = 2 * d + 1, BLOCK
    zero = out.dtype.type(0.0)
    k = 0
    # Four candidates at a time: independent sums overlap (each keeps its order).
    while k < m:
        o0 = _row_offset(index[k], rows, B, d)
        o1 = _row_offset(index[min(k + 1, m - 1)], rows, B, d)
        o2 = _row_offset(index[min(k + 2, m - 1)], rows, B, d)
        o3 = _row_offset(index[min(k + 3, m - 1)], rows, B, d)
        a0, a1, a2, a3 = zero, zero, zero, zero
        for j in range(d):
            uj = u[j]
            e0 = protos[o0 + j] - uj
            e1 = protos[o1 + j] - uj
            e2 = protos[o2 + j] - uj
            e3 = protos[o3 + j] - uj
            a0 += e0 * e0
            a1 += e1 * e1
            a2 += e2 * e2
            a3 += e3 * e3
        out[k] = a0
        if k + 3 < m:
            out[k + 1] = a1
            out[k + 2] = a2
            out[k + 3] = a3
        else:
            if k + 1 < m:
                out[k + 1] = a1
            if k + 2 < m:
                out[k + 2] = a2
        k += 4


@njit(cache=CACHE, **INTERNAL)
def _row_offset(i, rows, B, d):  # pragma: no cover - compiled
    """Offset of prototype ``i``'s prototype-major copy in the flattened blocked array."""
    b = i // B
    return (b * rows + d + 1) * B + (i - b * B) * d


@njit(cache=CACHE, inline="always")
def _round_up32(v):  # pragma: no cover - compiled
    """The smallest float32 >= the float64 ``v``."""
    r = np.float32(v)
    if np.float64(r) < v:
        r = np.nextafter(r, np.float32(np.inf))
    return r


@njit(cache=CACHE, **INTERNAL)
def _collect_all(g, K, thr, cand, cand_ix, flags, words, n_block):  # pragma: no cover
    """Collect every ``g_i <= thr`` of ``g[:K]`` (see ``_collect``), ``n_block`` at a time.

    Returns the count, or -1 when the buffers might not hold them all.
    """
    m = np.int64(0)
    for start in range(0, K, n_block):
        stop = min(start + n_block, K)
        m = _collect(g[start:stop], stop - start, start, thr, cand, cand_ix, m, flags, words)
        if m < 0:
            return -1
    return m


@njit(cache=CACHE, inline="always")
def _filtered_candidates(g, K, c, thr, margin, cand, cand_ix, work, flags, words, n_block):
    # pragma: no cover - compiled
    """The prototypes that can be among the c nearest, from their filter values ``g``.

    Collects ``g_i <= thr`` into ``(cand, cand_ix)`` (index order), takes the c-th smallest
    ``gamma`` of them and keeps those with ``g_i <= gamma + 2 margin`` (collecting again from
    ``g`` when that limit exceeds ``thr``). Returns their count (>= c), or -1 when the
    buffers did not suffice or fewer than c qualified (the caller then falls back).
    """
    m = _collect_all(g, K, thr, cand, cand_ix, flags, words, n_block)
    if m < c:  # also when the buffers did not suffice (-1)
        return -1
    gamma = _kth_smallest(cand, m, c, work)
    limit = _round_up32(np.float64(gamma) + 2.0 * margin)
    if limit > thr:  # rare: a prototype outside the first collection may still qualify
        m = _collect_all(g, K, limit, cand, cand_ix, flags, words, n_block)
        if m < 0:
            return -1
    kept = np.uint64(0)
    for i in range(m):
        cand_ix[kept] = cand_ix[i]
        kept += np.uint64(cand[i] <= limit)
    return np.int64(kept)


@njit(cache=CACHE, inline="always")
def _query(u, q):  # pragma: no cover - compiled
    """Set ``q = fl32(-2 u)`` and return the filter's shift ``fl32(||u||^2)``."""
    shift = 0.0
    for j in range(u.shape[0]):
        q[j] = np.float32(-2.0 * u[j])
        shift += np.float64(u[j]) * np.float64(u[j])
    return np.float32(shift)


@njit(cache=CACHE, inline="always")
def _float_buffers(fbuf, d, K, c):  # pragma: no cover - compiled
    """``u`` (d), ``dist`` and ``tmp`` (c each), ``work`` and ``cand`` (K each) of ``fbuf``."""
    o = d + 2 * c
    return fbuf[:d], fbuf[d : d + c], fbuf[d + c : o], fbuf[o : o + K], fbuf[o + K :]


@njit(cache=CACHE, inline="always")
def _int_buffers(ibuf, K, c):  # pragma: no cover - compiled
    """``tmp_ix`` (c) and ``cand_ix`` (K) of ``ibuf``, after its header (``HEADER`` entries)."""
    return ibuf[HEADER : HEADER + c], ibuf[HEADER + c : HEADER + c + K]


@njit(cache=CACHE, fastmath=FASTMATH)
def _skc_encode(x, fparams, protos, ibuf, fbuf, gbuf, flags, words, out):  # pragma: no cover
    """Write the c nearest prototypes to ``x`` into ``out``, in index order (binary SKC).

    Their distances go to ``dist`` when there is a tie at the c-th, or always for a
    real-valued coder (``ibuf[REAL] == 1``). Returns 0, 1 when the threshold sample admitted
    too few candidates (every prototype then is one), -1 for a NaN in ``x``, -2 for a wrong
    length and -3 if the buffers were too small (a bug).
    """
    K, c, n_sample, rank, real = ibuf[0], ibuf[1], ibuf[2], ibuf[3], ibuf[REAL]
    d = fparams.shape[1]
    u, dist, _, work, cand = _float_buffers(fbuf, d, K, c)
    cand_ix = _int_buffers(ibuf, K, c)[1]
    q, g = gbuf[:d], gbuf[d : d + K]
    status = _scale_unit(x, fparams, u)
    if status < 0:
        return status
    _filter_all(protos, q, _query(u, q), K, g)
    thr = _bracket(g, n_sample, rank, np.int64(_BISECTIONS))[1]
    margin = _filter_margin(d)
    m = np.int64(-1)
    for _ in range(2):
        m = _filtered_candidates(g, K, c, thr, margin, cand, cand_ix, work, flags, words, BLOCK)
        if m >= c:
            break
        thr = np.float32(np.inf)  # rare: the sample's threshold admitted fewer than c
        status = 1
    if m < c:  # never: with no threshold every prototype is a candidate
        return -3
    if m == c and real == 0:  # the c nearest, no tie at the c-th: no distance needed
        for i in range(c):
            out[i] = cand_ix[i]
        return status
    _exact_dists(protos, u, cand_ix, m, cand)
    _emit(cand, cand_ix, m, c, _kth_smallest(cand, m, c, work), out, dist)
    return status


@njit(cache=CACHE, fastmath=FASTMATH)
def _skc_encode_real(x, fparams, protos, ibuf, fbuf, gbuf, flags, words, out):  # pragma: no cover
    """:func:`_skc_encode` with ``out`` ordered by (distance, index) (real-valued SKC).

    A root of its own: binary coders compile no sort.
    """
    status = _skc_encode(x, fparams, protos, ibuf, fbuf, gbuf, flags, words, out)
    if status >= 0:
        K, c = ibuf[0], ibuf[1]
        _, dist, tmp, _, _ = _float_buffers(fbuf, fparams.shape[1], K, c)
        _stable_sort_pairs(dist, out, c, tmp, _int_buffers(ibuf, K, c)[0])
    return status
