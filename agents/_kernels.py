"""Compiled kernels of the sparse true online TD(lambda) with a shared, lazily scaled trace.

Private: only :mod:`agents.td` calls these, after validating shapes and dtypes. The state of
one learner (one dutch trace, ``G`` weight columns) lives in a few arrays:

- ``rec`` (n, 2 + G) float64, one row per feature: ``[e_tilde, epoch, theta_tilde_0..G-1]``
  (the epoch is stored as a float, exact below 2**53), so one feature is one memory record.
- ``hist`` (capacity, 1 + G): for every finished epoch ``k``, ``[s_k, A_k[0..G-1]]``.
- ``sc`` float64 scalars, ``col`` (5, G) float64 per-column scalars and ``ist`` int64
  counters, indexed by the constants below.
- ``cur_idx``/``cur_val``: the current state's active features (``cur_val`` empty = binary).

Within an epoch the true values are ``e = s * e_tilde`` and
``theta = theta_tilde + e_tilde * A``. A feature row is brought up to date (:func:`_sync`)
when touched. Kernels that take feature indices check them before any memory access and
return a non-zero code instead of indexing out of bounds.
"""

from __future__ import annotations

import numba
import numpy as np

__all__: list[str] = []

# sc: float64 scalars
S, GAMMA_CUR, ALPHA, LAM, PER_ACTIVE, RENORM, FLUSH, DIVF = range(8)
N_SC = 8
# col: per-column rows
A, V, VOLD, VNEXT, MAXC = range(5)
N_COL = 5
# ist: int64 counters, then one "diverged at" time per column (-1 while finite)
K, STARTED, TIME, NCUR = range(4)
N_IST = 4

OK, BAD_INDEX, BAD_VALUE, BAD_CUMULANT = range(4)


@numba.njit(cache=True, inline="always")
def _val(val, j):
    if val.shape[0] == 0:
        return 1.0
    return val[j]


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _sync(rec, hist, row, k_now, flush):
    """Bring feature ``row`` from its epoch to epoch ``k_now`` (at most a few epochs of work)."""
    ep = np.int64(rec[row, 1])
    if ep == k_now:
        return
    et = rec[row, 0]
    if et != 0.0:
        n_col = rec.shape[1] - 2
        # The first epoch may have shrunk an entry touched late in it by little; only the
        # decay over later epochs counts towards flushing.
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


@numba.njit(cache=True)
def _dot(rec, g, a_g, idx, val):
    total = 0.0
    for j in range(idx.shape[0]):
        i = idx[j]
        total += (rec[i, 2 + g] + rec[i, 0] * a_g) * _val(val, j)
    return total


@numba.njit(cache=True)
def _new_epoch(rec, hist, sc, col, ist):
    """Close the current epoch: record its scale and accumulators, restart at s = 1, A = 0."""
    k_now = ist[K]
    hist[k_now, 0] = sc[S]
    for g in range(col.shape[1]):
        hist[k_now, 1 + g] = col[A, g]
        col[A, g] = 0.0
    ist[K] = k_now + 1
    sc[S] = 1.0


@numba.njit(cache=True)
def _predict(rec, hist, sc, col, ist, idx, val, out):
    """Sync ``idx``, set each column's prediction, flag divergence, write ``out`` (NaN if so)."""
    for j in range(idx.shape[0]):
        _sync(rec, hist, idx[j], ist[K], sc[FLUSH])
    for g in range(col.shape[1]):
        v = _dot(rec, g, col[A, g], idx, val)
        col[V, g] = v
        if ist[N_IST + g] < 0 and (not np.isfinite(v) or abs(v) > sc[DIVF] * (1.0 + col[MAXC, g])):
            ist[N_IST + g] = ist[TIME]
        out[g] = v if ist[N_IST + g] < 0 else np.nan


@numba.njit(cache=True)
def _set_current(cur_idx, cur_val, ist, idx, val):
    m = idx.shape[0]
    for j in range(m):
        cur_idx[j] = idx[j]
    if cur_val.shape[0] > 0:
        for j in range(m):
            cur_val[j] = _val(val, j)
    ist[NCUR] = m


@numba.njit(cache=True)
def _start(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, out):
    """Begin an episode in the state ``idx``: clear the trace (a zero-scale epoch), predict."""
    sc[S] = 0.0
    _new_epoch(rec, hist, sc, col, ist)
    # the cleared trace makes the first state's continuation irrelevant; 1 keeps s = 1
    sc[GAMMA_CUR] = 1.0
    if ist[STARTED] == 1:
        ist[TIME] += 1
    ist[STARTED] = 1
    _predict(rec, hist, sc, col, ist, idx, val, out)
    for g in range(col.shape[1]):
        col[VOLD, g] = col[V, g]
    _set_current(cur_idx, cur_val, ist, idx, val)


@numba.njit(cache=True)
def _advance(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, c, gamma, out):
    """One transition of true online TD(lambda) into the state ``idx``; O(active * G)."""
    n_cur = ist[NCUR]
    cidx = cur_idx[:n_cur]
    cval = cur_val[:n_cur]
    alpha = sc[ALPHA] / n_cur if (sc[PER_ACTIVE] != 0.0 and n_cur > 0) else sc[ALPHA]
    gl = sc[GAMMA_CUR] * sc[LAM]
    n_col = col.shape[1]
    s = sc[S]
    ex = 0.0
    for j in range(n_cur):
        ex += rec[cidx[j], 0] * _val(cval, j)
    ex *= s
    # e <- gamma * lam * e, lazily; a new epoch before the stored values lose precision
    sc[S] = s * gl
    if sc[S] < sc[RENORM]:
        _new_epoch(rec, hist, sc, col, ist)
    s = sc[S]
    k_now = ist[K]
    for j in range(n_cur):
        _sync(rec, hist, cidx[j], k_now, sc[FLUSH])
    for j in range(idx.shape[0]):
        _sync(rec, hist, idx[j], k_now, sc[FLUSH])
    for g in range(n_col):
        col[VNEXT, g] = _dot(rec, g, col[A, g], idx, val)
    # e <- e + alpha (1 - gamma lam e.x) x, keeping theta = theta_tilde + e_tilde A unchanged
    a = alpha * (1.0 - gl * ex) / s
    for j in range(n_cur):
        i = cidx[j]
        d = a * _val(cval, j)
        rec[i, 0] += d
        for g in range(n_col):
            rec[i, 2 + g] -= d * col[A, g]
    # theta <- theta + (delta + v - v_old) e - alpha (v - v_old) x
    for g in range(n_col):
        if ist[N_IST + g] >= 0:
            continue
        v = col[V, g]
        v_old = col[VOLD, g]
        delta = c[g] + gamma * col[VNEXT, g] - v
        col[A, g] += (delta + v - v_old) * s
        xc = alpha * (v - v_old)
        for j in range(n_cur):
            rec[cidx[j], 2 + g] -= xc * _val(cval, j)
        col[VOLD, g] = col[VNEXT, g]
        col[MAXC, g] = max(col[MAXC, g], abs(c[g]))
    sc[GAMMA_CUR] = gamma
    ist[TIME] += 1
    _predict(rec, hist, sc, col, ist, idx, val, out)
    _set_current(cur_idx, cur_val, ist, idx, val)


@numba.njit(cache=True)
def _step(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, c, gamma, out):
    """Validate one transition's inputs, then :func:`_advance`; returns a status code."""
    code = _check(idx, val, c, rec.shape[0])
    if code != OK:
        return code
    _advance(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, c, gamma, out)
    return OK


@numba.njit(cache=True)
def _start_checked(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, out):
    code = _check(idx, val, col[A, :0], rec.shape[0])
    if code != OK:
        return code
    _start(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, out)
    return OK


@numba.njit(cache=True)
def _run(rec, hist, sc, col, ist, cur_idx, cur_val, flat_idx, offsets, flat_val, cs, gammas, out):
    """A whole stream (ragged rows ``offsets[t]:offsets[t+1]``), inputs already validated."""
    binary = flat_val.shape[0] == 0
    for t in range(offsets.shape[0] - 1):
        lo = offsets[t]
        hi = offsets[t + 1]
        idx = flat_idx[lo:hi]
        val = flat_val[:0] if binary else flat_val[lo:hi]
        if ist[STARTED] == 0:
            _start(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, out[t])
        else:
            _advance(rec, hist, sc, col, ist, cur_idx, cur_val, idx, val, cs[t], gammas[t], out[t])


@numba.njit(cache=True)
def _materialise(rec, hist, k_now, a_now, flush):
    """Dense theta (n, G) from a copy of the records, every row brought to epoch ``k_now``."""
    n = rec.shape[0]
    n_col = rec.shape[1] - 2
    work = rec.copy()
    out = np.empty((n, n_col))
    for i in range(n):
        _sync(work, hist, i, k_now, flush)
        for g in range(n_col):
            out[i, g] = work[i, 2 + g] + work[i, 0] * a_now[g]
    return out
