"""Compiled kernels of sparse true online TD(lambda) over groups of lazily scaled dutch traces.

Private: only :mod:`agents` (and :mod:`bento_gym.online`'s fused step) calls these, after
validating shapes and dtypes. A *group* is one dutch trace and its ``G`` weight columns (the
GVFs that share gamma, lambda and alpha). Every kernel but :func:`_step_group` (one group:
the online learner's step, and the building block of the others) steps all groups of a
learner in one call; a :class:`agents.SharedTraceTD` is one group, a :class:`agents.Horde`
several. The state lives in a few arrays, so that a call from Python stays cheap:

- ``rec`` (n, W) float64, one row per feature; group ``g`` owns the columns
  ``layout[g, REC_BASE] + [TRACE, EPOCH_OF, THETA .. THETA + G - 1]``: its ``e_tilde``, the
  epoch the row was last brought up to date in (a float, exact below 2**53) and its
  ``theta_tilde`` per column. An active feature's weights over a group's GVFs are therefore
  contiguous, and the inner loops over GVFs are unit-stride.
- ``hist`` (capacity, H): for every finished epoch ``k`` of group ``g``, its scale and
  accumulators ``[s_k, A_k[0..G-1]]`` at columns ``layout[g, HIST_BASE]`` onwards.
- ``st`` (groups, N_ST_ROWS, width) float64: per group the scalar row ``st[g, SCALARS]``
  (indexed by :data:`SCALAR_COLUMNS`) and the per-column rows :data:`ST_ROWS`.
- ``it`` (groups, N_IT_ROWS, width) int64: per group the counters ``it[g, COUNTERS]``
  (:data:`COUNTER_COLUMNS`, then per column the time it diverged, -1 while finite) and the
  current state's feature indices ``it[g, CUR_IDX]``.
- ``layout`` (groups, N_LAYOUT) int64: per group its column bases, its number of columns and
  the offset of its first column in the learner's output order (:data:`LAYOUT_COLUMNS`);
  ``cols`` maps that output order to the caller's (``out[cols[k]]``).

Within an epoch the true values are ``e = s * e_tilde`` and
``theta = theta_tilde + e_tilde * A``. A feature row is brought up to date (:func:`_catch_up`)
when touched. A step is atomic: every input of every group (indices, values, cumulants,
gammas, room) is checked before any group learns, and a failure returns a code, changing
nothing.
"""

from __future__ import annotations

import numba
import numpy as np

from agents.config import CACHE, INTERNAL

__all__: list[str] = []

ST_ROWS = (
    "scalars",
    "acc",
    "pred",
    "pred_old",
    "pred_next",
    "max_abs_cumulant",
    "cumulant",
    "out",
    "cur_values",
)
"""Rows of ``st[g]``: scalars, then per column A, V, V_old, V_next, max |C|, C in, output
(also the scratch of the x part of the update) and the current state's feature values."""
SCALARS, ACC, PRED, PRED_OLD, PRED_NEXT, MAX_ABS_C, CUMULANT, OUT, CUR_VALUES = range(len(ST_ROWS))
N_ST_ROWS = len(ST_ROWS)

SCALAR_COLUMNS = ("scale", "gamma_cur", "alpha", "lam", "per_active", "renorm", "flush", "divf")
SCALE, GAMMA_CUR, ALPHA, LAM, PER_ACTIVE, RENORM, FLUSH, DIV_FACTOR = range(len(SCALAR_COLUMNS))
N_SCALARS = len(SCALAR_COLUMNS)

IT_ROWS = ("counters", "cur_idx")
COUNTERS, CUR_IDX = range(len(IT_ROWS))
N_IT_ROWS = len(IT_ROWS)

COUNTER_COLUMNS = ("epoch", "started", "time", "n_cur", "binary", "error")
EPOCH, STARTED, TIME, N_CUR, BINARY, ERROR = range(len(COUNTER_COLUMNS))
DIVERGED_AT = len(COUNTER_COLUMNS)
"""``it[g, COUNTERS, DIVERGED_AT + j]``: when column ``j`` diverged (-1 while finite)."""

RECORD_FIELDS = ("trace", "epoch_of", "theta")
TRACE, EPOCH_OF, THETA = range(len(RECORD_FIELDS))
"""Offsets from a group's base column in ``rec``; ``THETA`` is the first of ``G`` columns."""

LAYOUT_COLUMNS = ("rec_base", "hist_base", "n_cols", "out_base")
REC_BASE, HIST_BASE, N_COLS, OUT_BASE = range(len(LAYOUT_COLUMNS))
N_LAYOUT = len(LAYOUT_COLUMNS)

ERRORS = ("ok", "bad_index", "bad_value", "bad_cumulant", "bad_gamma", "not_started", "need_room")
OK, BAD_INDEX, BAD_VALUE, BAD_CUMULANT, BAD_GAMMA, NOT_STARTED, NEED_ROOM = range(len(ERRORS))

_JIT = {"cache": CACHE, "error_model": "numpy"}

STATE_TYPES = (
    numba.types.Array(numba.float64, 2, "C"),
    numba.types.Array(numba.float64, 2, "C"),
    numba.types.Array(numba.float64, 3, "C"),
    numba.types.Array(numba.int64, 3, "C"),
)
"""numba types of a learner's ``rec``, ``hist``, ``st`` and ``it``, for explicit signatures."""

STEP_TYPES = (
    *STATE_TYPES,
    numba.types.Array(numba.int64, 2, "C"),
    numba.int64,
    numba.types.Array(numba.int64, 1, "A"),
    numba.types.Array(numba.float64, 1, "A"),
    numba.float64,
    numba.float64,
)
"""numba types of :func:`_step_group`'s arguments: the one signature every caller uses."""


@numba.njit(inline="always", **_JIT)
def _any(a):
    """``a`` (1-D) typed as an array of any layout, the type the online step's entry point takes.

    numba compiles a kernel once per argument layout: passing every index and value array as
    ``_any`` lets one specialization of the kernels below serve all callers (a cold cache
    compiles each once, not twice). Likewise, constants go in as ``np.int64``, not as literals.
    """
    return a[::1]


@numba.njit(inline="always", **_JIT)
def _val(val, j):
    if val.shape[0] == 0:
        return 1.0
    return val[j]


@numba.njit(**_JIT, **INTERNAL)
def _check_features(idx, val, n):
    """A non-zero code if an index is outside [0, n) or a value is not finite."""
    for j in range(idx.shape[0]):
        if idx[j] < 0 or idx[j] >= n:
            return BAD_INDEX
    for j in range(val.shape[0]):
        if not np.isfinite(val[j]):
            return BAD_VALUE
    return OK


@numba.njit(**_JIT, **INTERNAL)
def _no_room(hist, it, m):
    """Whether some group lacks room (see :func:`_lacks_room`)."""
    for grp in range(it.shape[0]):
        if _lacks_room(hist, it, grp, m):
            return True
    return False


@numba.njit(inline="always", **_JIT)
def _lacks_room(hist, it, grp, m):
    """Whether group ``grp`` lacks history room for two more epochs or ``it`` for ``m`` features."""
    return m > it.shape[2] or it[grp, COUNTERS, EPOCH] + 2 > hist.shape[0]


@numba.njit(**_JIT, **INTERNAL)
def _catch_up(rec, hist, rows, k_now, base, hbase, n_col, flush):
    """Carry a group's part of the feature rows ``rows`` from their epochs to ``k_now``.

    One call for a whole state: the check is almost always a no-op, and a numba call per
    feature would cost more than the work.
    """
    for j in range(rows.shape[0]):
        row = rows[j]
        if rec[row, base + EPOCH_OF] == k_now:
            continue
        et = rec[row, base + TRACE]
        if et != 0.0:
            ep = np.int64(rec[row, base + EPOCH_OF])
            theta = rec[row, base + THETA : base + THETA + n_col]
            # The first epoch may barely shrink an entry touched late in it; only the decay
            # over later epochs counts towards flushing.
            decay = 1.0
            first = True
            while ep < k_now and et != 0.0:
                acc = hist[ep, hbase + 1 : hbase + 1 + n_col]
                for g in range(n_col):
                    theta[g] += et * acc[g]
                s_k = hist[ep, hbase]
                et *= s_k
                if not first:
                    decay *= s_k
                    if decay < flush:
                        et = 0.0
                first = False
                ep += 1
            rec[row, base + TRACE] = et
        rec[row, base + EPOCH_OF] = k_now


@numba.njit(**_JIT, **INTERNAL)
def _dot(rec, base, acc, idx, val, total):
    """``total[g]`` = column ``g`` of the group's theta dotted with the (synced) features."""
    n_col = total.shape[0]
    if n_col == 1:  # one column (a single learner): the sum stays in a register
        t = 0.0
        a_0 = acc[0]
        for j in range(idx.shape[0]):
            i = idx[j]
            t += (rec[i, base + THETA] + rec[i, base + TRACE] * a_0) * _val(val, j)
        total[0] = t
        return
    for g in range(n_col):
        total[g] = 0.0
    for j in range(idx.shape[0]):
        i = idx[j]
        x = _val(val, j)
        et = rec[i, base + TRACE]
        theta = rec[i, base + THETA : base + THETA + n_col]
        for g in range(n_col):
            total[g] += (theta[g] + et * acc[g]) * x


@numba.njit(**_JIT, **INTERNAL)
def _new_epoch(hist, st, it, hbase, n_col):
    """Close the group's current epoch: record its scale and accumulators; s = 1, A = 0."""
    k_now = it[COUNTERS, EPOCH]
    hist[k_now, hbase] = st[SCALARS, SCALE]
    for g in range(n_col):
        hist[k_now, hbase + 1 + g] = st[ACC, g]
        st[ACC, g] = 0.0
    it[COUNTERS, EPOCH] = k_now + 1
    st[SCALARS, SCALE] = 1.0


@numba.njit(**_JIT, **INTERNAL)
def _predict(rec, st, it, base, idx, val, n_col):
    """Each column's prediction for (synced) ``idx`` into ``st[OUT]``; flags divergence."""
    pred = st[PRED, :n_col]
    _dot(rec, base, st[ACC, :n_col], idx, val, pred)
    divf = st[SCALARS, DIV_FACTOR]
    for g in range(n_col):
        v = pred[g]
        if it[COUNTERS, DIVERGED_AT + g] < 0 and (
            not np.isfinite(v) or abs(v) > divf * (1.0 + st[MAX_ABS_C, g])
        ):
            it[COUNTERS, DIVERGED_AT + g] = it[COUNTERS, TIME]
        st[OUT, g] = v if it[COUNTERS, DIVERGED_AT + g] < 0 else np.nan


@numba.njit(**_JIT, **INTERNAL)
def _set_current(st, it, idx, val):
    m = idx.shape[0]
    for j in range(m):
        it[CUR_IDX, j] = idx[j]
    if val.shape[0] > 0:
        for j in range(m):
            st[CUR_VALUES, j] = val[j]
    it[COUNTERS, N_CUR] = m
    it[COUNTERS, BINARY] = 1 if val.shape[0] == 0 else 0


@numba.njit(inline="always", **_JIT)
def _start(rec, hist, st, it, base, hbase, n_col, idx, val):
    """Begin an episode in the state ``idx``: clear the trace (a zero-scale epoch), predict.

    Inlined into its one caller, :func:`_run_all` (a compiled function of its own would be
    optimised and compiled to machine code once more, ~0.6 s of a cold cache).
    """
    st[SCALARS, SCALE] = 0.0
    _new_epoch(hist, st, it, hbase, n_col)
    # the cleared trace makes the first state's continuation irrelevant; 1 keeps s = 1
    st[SCALARS, GAMMA_CUR] = 1.0
    if it[COUNTERS, STARTED] == 1:
        it[COUNTERS, TIME] += 1
    it[COUNTERS, STARTED] = 1
    _catch_up(rec, hist, idx, it[COUNTERS, EPOCH], base, hbase, n_col, st[SCALARS, FLUSH])
    _predict(rec, st, it, base, idx, val, n_col)
    for g in range(n_col):
        st[PRED_OLD, g] = st[PRED, g]
    _set_current(st, it, idx, val)


@numba.njit(**_JIT, **INTERNAL)
def _scatter(st, layout, cols, out):
    """Every group's ``st[g, OUT]`` into ``out`` in the caller's order."""
    for grp in range(layout.shape[0]):
        ob = layout[grp, OUT_BASE]
        for g in range(layout[grp, N_COLS]):
            out[cols[ob + g]] = st[grp, OUT, g]


@numba.njit(**_JIT)
def _step_all(rec, hist, st, it, layout, cols, idx, val, cums, gammas, out):
    """One transition of every group, atomic: everything is validated before any group learns.

    ``cums`` holds the cumulants in the caller's order, ``gammas`` one continuation per group.
    Returns the error code (OK, or the first failing check, changing nothing) and, on
    success, writes the predictions to ``out`` in the caller's order.
    """
    if it[0, COUNTERS, STARTED] == 0:
        return NOT_STARTED
    idx, val = _any(idx), _any(val)
    if _no_room(hist, it, idx.shape[0]):
        return NEED_ROOM
    code = _check_features(idx, val, rec.shape[0])
    if code != OK:
        return code
    n_groups = layout.shape[0]
    for grp in range(n_groups):
        if not 0.0 <= gammas[grp] <= 1.0:
            return BAD_GAMMA
        ob = layout[grp, OUT_BASE]
        for g in range(layout[grp, N_COLS]):
            c = cums[cols[ob + g]]
            if not np.isfinite(c):
                return BAD_CUMULANT
            st[grp, CUMULANT, g] = c
    for grp in range(n_groups):
        _step_group(rec, hist, st, it, layout, grp, idx, val, st[grp, CUMULANT, 0], gammas[grp])
    _scatter(st, layout, cols, out)
    return OK


@numba.njit(**_JIT)
def _step_group(rec, hist, st, it, layout, grp, idx, val, c, gamma):
    """One checked transition of group ``grp``; the online learner's entry point.

    ``c`` is the cumulant of the group's first column (written to ``st[grp, CUMULANT, 0]``;
    any others must be there already), ``gamma`` its continuation. Returns the first
    column's prediction; NaN also on failure, with the reason in
    ``it[grp, COUNTERS, ERROR]`` (changing nothing). :func:`_run_all` and
    :func:`_step_all` step each group through it, after checking everything themselves: one
    compiled tree serves the online step and the stream (compiled apart, the two trees cost
    a cold cache about 4% more of the learner's compiling). The transition is written out
    here rather than in an inlined function: numba copies an inlined function's IR twice per
    call site, block by block with its whole scope (about 5% of the learner's compiling).
    """
    counters = it[grp, COUNTERS]
    code = OK
    if counters[STARTED] == 0:
        code = NOT_STARTED
    elif _lacks_room(hist, it, grp, idx.shape[0]):
        # this group's room only: in _run_all and _step_all another may already have stepped
        code = NEED_ROOM
    else:
        code = _check_features(idx, val, rec.shape[0])
    if code == OK and not np.isfinite(c):
        code = BAD_CUMULANT
    if code == OK and not 0.0 <= gamma <= 1.0:
        code = BAD_GAMMA
    counters[ERROR] = code
    if code != OK:
        return np.nan
    # the transition, O(active * G); the predictions are left in st[OUT]
    st[grp, CUMULANT, 0] = c
    lay = layout[grp]
    base, hbase, n_col = lay[REC_BASE], lay[HIST_BASE], lay[N_COLS]
    gst, git = st[grp], it[grp]  # the group's rows
    n_cur = git[COUNTERS, N_CUR]
    cidx = _any(git[CUR_IDX, :n_cur])
    cval = gst[CUR_VALUES, :0] if git[COUNTERS, BINARY] == 1 else gst[CUR_VALUES, :n_cur]
    flush = gst[SCALARS, FLUSH]
    alpha = gst[SCALARS, ALPHA]
    if gst[SCALARS, PER_ACTIVE] != 0.0 and n_cur > 0:
        alpha /= n_cur
    gl = gst[SCALARS, GAMMA_CUR] * gst[SCALARS, LAM]
    # Touch the next state's records first: independent loads overlap their cache misses.
    touched = 0.0
    for j in range(idx.shape[0]):
        touched += rec[idx[j], base + EPOCH_OF]
    ex = 0.0
    for j in range(n_cur):
        ex += rec[cidx[j], base + TRACE] * _val(cval, j)
    ex *= gst[SCALARS, SCALE]
    # e <- gamma lam e, lazily; a new epoch before the stored values lose precision
    gst[SCALARS, SCALE] *= gl
    if gst[SCALARS, SCALE] < gst[SCALARS, RENORM]:
        _new_epoch(hist, gst, git, hbase, n_col)
        _catch_up(rec, hist, cidx, git[COUNTERS, EPOCH], base, hbase, n_col, flush)
    s = gst[SCALARS, SCALE]
    _catch_up(rec, hist, idx, git[COUNTERS, EPOCH], base, hbase, n_col, flush)
    acc = gst[ACC, :n_col]
    v_next = gst[PRED_NEXT, :n_col]
    _dot(rec, base, acc, idx, val, v_next)
    # theta <- theta + (delta + v - v_old) e - alpha (v - v_old) x, with e the updated trace;
    # per column: the A increment (kept in PRED meanwhile) and xc (in OUT) for the x part
    cums = gst[CUMULANT, :n_col]
    xc = gst[OUT, :n_col]
    for g in range(n_col):
        gst[PRED_OLD, g], v_old = v_next[g], gst[PRED_OLD, g]
        if git[COUNTERS, DIVERGED_AT + g] >= 0:
            xc[g] = 0.0
            continue
        v = gst[PRED, g]
        delta = cums[g] + gamma * v_next[g] - v
        xc[g] = alpha * (v - v_old)
        gst[MAX_ABS_C, g] = max(gst[MAX_ABS_C, g], abs(cums[g]))
        # the increment of A is applied after e_tilde changes
        gst[PRED, g] = (delta + v - v_old) * s
    # e <- e + alpha (1 - gamma lam e.x) x, keeping theta unchanged (theta_tilde -= d A),
    # fused with the x part of the theta update
    a = alpha * (1.0 - gl * ex) / s
    if n_col == 1:  # one column: its two coefficients kept in registers
        coef = a * acc[0] + xc[0]
        for j in range(n_cur):
            i = cidx[j]
            x = _val(cval, j)
            rec[i, base + TRACE] += a * x
            rec[i, base + THETA] -= coef * x
    else:
        for j in range(n_cur):
            i = cidx[j]
            x = _val(cval, j)
            rec[i, base + TRACE] += a * x
            theta = rec[i, base + THETA : base + THETA + n_col]
            for g in range(n_col):
                theta[g] -= (a * acc[g] + xc[g]) * x
    for g in range(n_col):
        if git[COUNTERS, DIVERGED_AT + g] < 0:
            acc[g] += gst[PRED, g]
    gst[SCALARS, GAMMA_CUR] = gamma
    git[COUNTERS, TIME] += 1
    if touched < 0.0:  # never: epochs are >= 0; keeps the touching loop from being removed
        return np.nan
    _predict(rec, gst, git, base, idx, val, n_col)
    _set_current(gst, git, idx, val)
    return gst[OUT, 0]


@numba.njit(**_JIT)
def _run_all(rec, hist, st, it, layout, cols, flat_idx, offsets, flat_val, cs, gammas, out):
    """A whole stream (ragged rows ``offsets[t]:offsets[t+1]``), inputs already validated.

    ``cs[t]`` are row ``t``'s cumulants in the caller's order, ``gammas[t]`` one per group.
    Stops early, returning the number of rows done, when ``hist`` has no room for two more
    epochs (the caller grows it and continues); ``it``/``st`` must hold the longest row.
    """
    binary = flat_val.shape[0] == 0
    n_rows = offsets.shape[0] - 1
    for t in range(n_rows):
        lo = offsets[t]
        hi = offsets[t + 1]
        if _no_room(hist, it, np.int64(0)):
            return t
        idx = _any(flat_idx[lo:hi])
        val = _any(flat_val[:0] if binary else flat_val[lo:hi])
        for grp in range(layout.shape[0]):
            lay = layout[grp]
            base, hbase, n_col, ob = lay[REC_BASE], lay[HIST_BASE], lay[N_COLS], lay[OUT_BASE]
            if it[grp, COUNTERS, STARTED] == 0:
                _start(rec, hist, st[grp], it[grp], base, hbase, n_col, idx, val)
            else:
                for g in range(n_col):
                    st[grp, CUMULANT, g] = cs[t, cols[ob + g]]
                _step_group(rec, hist, st, it, layout, grp, idx, val, st[grp, CUMULANT, 0],
                            gammas[t, grp])  # fmt: skip
        _scatter(st, layout, cols, out[t])
    return n_rows


@numba.njit(**_JIT)
def _predict_all(rec, hist, st, it, layout, cols, idx, val, out):
    """Every column's prediction for the state ``idx``, changing no state.

    The touched rows are copied and brought up to date in the copy, with the same operations
    a step performs, so the result equals the prediction a step into ``idx`` would return
    now. Returns an error code.
    """
    idx, val = _any(idx), _any(val)
    code = _check_features(idx, val, rec.shape[0])
    if code != OK:
        return code
    m = idx.shape[0]
    work = np.empty((m, rec.shape[1]))
    for j in range(m):
        work[j] = rec[idx[j]]
    rows = _any(np.arange(m))
    for grp in range(layout.shape[0]):
        lay = layout[grp]
        base, hbase, n_col, ob = lay[REC_BASE], lay[HIST_BASE], lay[N_COLS], lay[OUT_BASE]
        k_now = it[grp, COUNTERS, EPOCH]
        _catch_up(work, hist, rows, k_now, base, hbase, n_col, st[grp, SCALARS, FLUSH])
        pred = np.empty(n_col)
        _dot(work, base, st[grp, ACC, :n_col], rows, val, pred)
        for g in range(n_col):
            diverged = it[grp, COUNTERS, DIVERGED_AT + g] >= 0
            out[cols[ob + g]] = np.nan if diverged else pred[g]
    return OK


@numba.njit(**_JIT)
def _materialise(rec, hist, st, it, layout, cols):
    """Dense theta (n, columns) in the caller's order, from a copy brought up to date."""
    n = rec.shape[0]
    work = rec.copy()
    rows = _any(np.arange(n))
    out = np.empty((n, cols.shape[0]))
    for grp in range(layout.shape[0]):
        lay = layout[grp]
        base, hbase, n_col, ob = lay[REC_BASE], lay[HIST_BASE], lay[N_COLS], lay[OUT_BASE]
        _catch_up(work, hist, rows, it[grp, COUNTERS, EPOCH], base, hbase, n_col,
                  st[grp, SCALARS, FLUSH])  # fmt: skip
        for i in range(n):
            for g in range(n_col):
                out[i, cols[ob + g]] = (
                    work[i, base + THETA + g] + work[i, base + TRACE] * st[grp, ACC, g]
                )
    return out
