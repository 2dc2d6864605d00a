"""Compiled kernels of the sparse true online TD(lambda) with a shared, lazily scaled trace.

Private: only :mod:`agents.td` calls these, after validating shapes and dtypes. The state of
one learner (one dutch trace, ``G`` weight columns) lives in four arrays, few so that a call
from Python stays cheap:

- ``rec`` (n, W >= 2 + G) float64, one row per feature:
  ``[e_tilde, epoch, theta_tilde_0..G-1, padding]`` (the epoch as a float, exact below
  2**53); one feature is one memory record, padded to 32 bytes when ``G = 1``.
- ``hist`` (capacity, 1 + G): for every finished epoch ``k``, ``[s_k, A_k[0..G-1]]``.
- ``st`` float64 rows: ``st[SC]`` scalars (indexed by ``S``, ``GAMMA_CUR``, ...), rows
  ``A``, ``V``, ``VOLD``, ``VNEXT``, ``MAXC`` per column, ``CUM`` (cumulants in), ``OUT``
  (predictions out) and ``CUR_VAL`` (the current state's feature values).
- ``it`` int64 rows: ``it[CNT]`` counters (``K``, ``STARTED``, ``TIME``, ``NCUR``,
  ``BINARY``, ``ERR``, then per column the time it diverged, -1 while finite) and ``it[CUR_IDX]``
  (the current state's feature indices).

Within an epoch the true values are ``e = s * e_tilde`` and
``theta = theta_tilde + e_tilde * A``. A feature row is brought up to date (:func:`_catch_up`)
when touched. Kernels that take feature indices from a caller check them before any memory
access and return a non-zero code instead of indexing out of bounds.
"""

from __future__ import annotations

import numba
import numpy as np

from agents.config import CACHE

__all__: list[str] = []

# rows of st
SC, A, V, VOLD, VNEXT, MAXC, CUM, OUT, CUR_VAL = range(9)
N_ST_ROWS = 9
# columns of st[SC]
S, GAMMA_CUR, ALPHA, LAM, PER_ACTIVE, RENORM, FLUSH, DIVF = range(8)
N_SC = 8
# rows of it, and columns of it[CNT] (then one "diverged at" per column)
CNT, CUR_IDX = range(2)
K, STARTED, TIME, NCUR, BINARY, ERR = range(6)
N_CNT = 6

OK, BAD_INDEX, BAD_VALUE, BAD_CUMULANT, NEED_ROOM = range(5)


@numba.njit(cache=CACHE, inline="always")
def _val(val, j):
    if val.shape[0] == 0:
        return 1.0
    return val[j]


@numba.njit(cache=CACHE)
def _check(idx, val, c, n):
    """Return a non-zero code if an index is outside [0, n) or a value/cumulant not finite."""
    for j in range(idx.shape[0]):
        if idx[j] < 0 or idx[j] >= n:
            return BAD_INDEX
    for j in range(val.shape[0]):
        if not np.isfinite(val[j]):
            return BAD_VALUE
    for g in range(c.shape[0]):
        if not np.isfinite(c[g]):
            return BAD_CUMULANT
    return OK


@numba.njit(cache=CACHE)
def _catch_up(rec, hist, rows, k_now, n_col, flush):
    """Carry the features ``rows`` from their epochs to ``k_now`` (a few epochs at most each).

    One call for a whole state: the check is almost always a no-op, and a numba call per
    feature would cost more than the work.
    """
    for j in range(rows.shape[0]):
        row = rows[j]
        if rec[row, 1] == k_now:
            continue
        et = rec[row, 0]
        if et != 0.0:
            ep = np.int64(rec[row, 1])
            # The first epoch may barely shrink an entry touched late in it; only the decay
            # over later epochs counts towards flushing.
            decay = 1.0
            first = True
            while ep < k_now and et != 0.0:
                for g in range(n_col):
                    rec[row, 2 + g] += et * hist[ep, 1 + g]
                s_k = hist[ep, 0]
                et *= s_k
                if not first:
                    decay *= s_k
                    if decay < flush:
                        et = 0.0
                first = False
                ep += 1
            rec[row, 0] = et
        rec[row, 1] = k_now


@numba.njit(cache=CACHE)
def _dot(rec, g, a_g, idx, val):
    """Column ``g`` of theta dotted with the (synced) features ``idx``/``val``."""
    total = 0.0
    for j in range(idx.shape[0]):
        i = idx[j]
        total += (rec[i, 2 + g] + rec[i, 0] * a_g) * _val(val, j)
    return total


@numba.njit(cache=CACHE)
def _new_epoch(hist, st, it, n_col):
    """Close the current epoch: record its scale and accumulators, restart at s = 1, A = 0."""
    k_now = it[CNT, K]
    hist[k_now, 0] = st[SC, S]
    for g in range(n_col):
        hist[k_now, 1 + g] = st[A, g]
        st[A, g] = 0.0
    it[CNT, K] = k_now + 1
    st[SC, S] = 1.0


@numba.njit(cache=CACHE)
def _predict(rec, st, it, idx, val, n_col, out):
    """Each column's prediction for (synced) ``idx``; flags divergence, writes ``out``."""
    for g in range(n_col):
        v = _dot(rec, g, st[A, g], idx, val)
        st[V, g] = v
        if it[CNT, N_CNT + g] < 0 and (
            not np.isfinite(v) or abs(v) > st[SC, DIVF] * (1.0 + st[MAXC, g])
        ):
            it[CNT, N_CNT + g] = it[CNT, TIME]
        out[g] = v if it[CNT, N_CNT + g] < 0 else np.nan


@numba.njit(cache=CACHE)
def _set_current(st, it, idx, val):
    m = idx.shape[0]
    for j in range(m):
        it[CUR_IDX, j] = idx[j]
    if val.shape[0] > 0:
        for j in range(m):
            st[CUR_VAL, j] = val[j]
    it[CNT, NCUR] = m
    it[CNT, BINARY] = 1 if val.shape[0] == 0 else 0


@numba.njit(cache=CACHE)
def _start(rec, hist, st, it, idx, val, out):
    """Begin an episode in the state ``idx``: clear the trace (a zero-scale epoch), predict."""
    n_col = hist.shape[1] - 1
    st[SC, S] = 0.0
    _new_epoch(hist, st, it, n_col)
    # the cleared trace makes the first state's continuation irrelevant; 1 keeps s = 1
    st[SC, GAMMA_CUR] = 1.0
    if it[CNT, STARTED] == 1:
        it[CNT, TIME] += 1
    it[CNT, STARTED] = 1
    _catch_up(rec, hist, idx, it[CNT, K], n_col, st[SC, FLUSH])
    _predict(rec, st, it, idx, val, n_col, out)
    for g in range(n_col):
        st[VOLD, g] = st[V, g]
    _set_current(st, it, idx, val)


@numba.njit(cache=CACHE)
def _advance(rec, hist, st, it, idx, val, c, gamma, out):
    """One transition of true online TD(lambda) into the state ``idx``; O(active * G)."""
    n_col = hist.shape[1] - 1
    n_cur = it[CNT, NCUR]
    cidx = it[CUR_IDX, :n_cur]
    cval = st[CUR_VAL, :0] if it[CNT, BINARY] == 1 else st[CUR_VAL, :n_cur]
    flush = st[SC, FLUSH]
    alpha = st[SC, ALPHA]
    if st[SC, PER_ACTIVE] != 0.0 and n_cur > 0:
        alpha /= n_cur
    gl = st[SC, GAMMA_CUR] * st[SC, LAM]
    # Touch the next state's records first: independent loads overlap their cache misses.
    touched = 0.0
    for j in range(idx.shape[0]):
        touched += rec[idx[j], 1]
    ex = 0.0
    for j in range(n_cur):
        ex += rec[cidx[j], 0] * _val(cval, j)
    ex *= st[SC, S]
    # e <- gamma lam e, lazily; a new epoch before the stored values lose precision
    st[SC, S] *= gl
    if st[SC, S] < st[SC, RENORM]:
        _new_epoch(hist, st, it, n_col)
        _catch_up(rec, hist, cidx, it[CNT, K], n_col, flush)
    s = st[SC, S]
    k_now = it[CNT, K]
    _catch_up(rec, hist, idx, k_now, n_col, flush)
    for g in range(n_col):
        st[VNEXT, g] = _dot(rec, g, st[A, g], idx, val)
    # theta <- theta + (delta + v - v_old) e - alpha (v - v_old) x, with e the updated trace;
    # per column: the A increment (for the e part) and xc (for the x part)
    for g in range(n_col):
        st[VOLD, g], v_old = st[VNEXT, g], st[VOLD, g]
        if it[CNT, N_CNT + g] >= 0:
            st[OUT, g] = 0.0
            continue
        v = st[V, g]
        delta = c[g] + gamma * st[VNEXT, g] - v
        st[OUT, g] = alpha * (v - v_old)
        st[MAXC, g] = max(st[MAXC, g], abs(c[g]))
        # the increment of A is applied after e_tilde changes; keep it in V meanwhile
        st[V, g] = (delta + v - v_old) * s
    # e <- e + alpha (1 - gamma lam e.x) x, keeping theta unchanged (theta_tilde -= d A),
    # fused with the x part of the theta update
    a = alpha * (1.0 - gl * ex) / s
    if n_col == 1:  # the common case, with its two coefficients kept in registers
        a_0 = st[A, 0]
        xc_0 = st[OUT, 0]
        for j in range(n_cur):
            i = cidx[j]
            x = _val(cval, j)
            rec[i, 0] += a * x
            rec[i, 2] -= (a * a_0 + xc_0) * x
    else:
        for j in range(n_cur):
            i = cidx[j]
            x = _val(cval, j)
            rec[i, 0] += a * x
            for g in range(n_col):
                rec[i, 2 + g] -= (a * st[A, g] + st[OUT, g]) * x
    for g in range(n_col):
        if it[CNT, N_CNT + g] < 0:
            st[A, g] += st[V, g]
    st[SC, GAMMA_CUR] = gamma
    it[CNT, TIME] += 1
    if touched < 0.0:  # never: epochs are >= 0; keeps the touching loop from being removed
        return
    _predict(rec, st, it, idx, val, n_col, out)
    _set_current(st, it, idx, val)


@numba.njit(cache=CACHE)
def _step(rec, hist, st, it, idx, val, gamma, c_0):
    """Validate one transition's inputs, then :func:`_advance`.

    The cumulants are in ``st[CUM]``; with a single column, ``c_0`` is its cumulant (it is
    written there, saving the caller an array write). Returns column 0's prediction; NaN
    also on failure, with the reason in ``it[CNT, ERR]`` (NEED_ROOM, changing nothing, if
    ``hist`` lacks room for two more epochs or ``it``/``st`` for the state's features).
    """
    n_col = hist.shape[1] - 1
    it[CNT, ERR] = OK
    if it[CNT, K] + 2 > hist.shape[0] or idx.shape[0] > it.shape[1]:
        it[CNT, ERR] = NEED_ROOM
        return np.nan
    if n_col == 1:
        st[CUM, 0] = c_0
    code = _check(idx, val, st[CUM, :n_col], rec.shape[0])
    if code != OK:
        it[CNT, ERR] = code
        return np.nan
    _advance(rec, hist, st, it, idx, val, st[CUM, :n_col], gamma, st[OUT, :n_col])
    return st[OUT, 0]


@numba.njit(cache=CACHE)
def _start_checked(rec, hist, st, it, idx, val):
    n_col = hist.shape[1] - 1
    if it[CNT, K] + 2 > hist.shape[0] or idx.shape[0] > it.shape[1]:
        return NEED_ROOM
    code = _check(idx, val, st[CUM, :0], rec.shape[0])
    if code != OK:
        return code
    _start(rec, hist, st, it, idx, val, st[OUT, :n_col])
    return OK


@numba.njit(cache=CACHE)
def _run(rec, hist, st, it, flat_idx, offsets, flat_val, cs, gammas, out):
    """A whole stream (ragged rows ``offsets[t]:offsets[t+1]``), inputs already validated.

    Stops early, returning the number of rows done, when ``hist`` has no room for two more
    epochs (the caller grows it and continues); ``it``/``st`` must hold the longest row.
    """
    binary = flat_val.shape[0] == 0
    n_rows = offsets.shape[0] - 1
    for t in range(n_rows):
        if it[CNT, K] + 2 > hist.shape[0]:
            return t
        lo = offsets[t]
        hi = offsets[t + 1]
        idx = flat_idx[lo:hi]
        val = flat_val[:0] if binary else flat_val[lo:hi]
        if it[CNT, STARTED] == 0:
            _start(rec, hist, st, it, idx, val, out[t])
        else:
            _advance(rec, hist, st, it, idx, val, cs[t], gammas[t], out[t])
    return n_rows


@numba.njit(cache=CACHE)
def _materialise(rec, hist, k_now, a_now, flush):
    """Dense theta (n, G) from a copy of the records, every row brought to epoch ``k_now``."""
    n = rec.shape[0]
    n_col = a_now.shape[0]
    work = rec.copy()
    _catch_up(work, hist, np.arange(n), k_now, n_col, flush)
    out = np.empty((n, n_col))
    for i in range(n):
        for g in range(n_col):
            out[i, g] = work[i, 2 + g] + work[i, 0] * a_now[g]
    return out
