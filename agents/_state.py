"""The arrays of one or more dutch-trace groups and the Python side of their kernels.

Private. :class:`TraceGroups` owns the state documented in :mod:`agents._kernels`, grows it
when a kernel reports that it lacks room, and turns kernel error codes into ValueErrors. A
:class:`agents.SharedTraceTD` is one group; a :class:`agents.Horde` is one group per trace
key, all stepped by one compiled call.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from numba import types

from agents import _kernels as kn
from agents._validation import as_indices, as_values, series, stream_indices
from agents.config import DIVERGENCE_FACTOR, FLUSH_BELOW, RENORM_BELOW

__all__ = ["EMPTY", "Group", "TraceGroups", "cumulant_array"]

EMPTY = np.empty(0, dtype=np.float64)
_INT64 = np.dtype(np.int64)
_FLOAT64 = np.dtype(np.float64)
_MESSAGES = {
    kn.BAD_INDEX: "indices must lie in [0, n_features={n}) (got an index outside)",
    kn.BAD_VALUE: "values must be finite",
    kn.BAD_CUMULANT: "cumulant must be finite (every cumulant of the step)",
    kn.BAD_GAMMA: "gamma must lie in [0, 1]",
    kn.NOT_STARTED: "step() before start(): call start(indices) for the first state",
}


@functools.cache
def run_entry() -> Callable:
    """:func:`agents._kernels._run_all` compiled (or loaded from cache) for its one signature.

    Every array C-contiguous (the callers make them so): one specialization serves
    :meth:`TraceGroups.run` and :meth:`TraceGroups.start`, whatever arrays their callers pass
    (read-only ones included; the kernel only reads its inputs).
    """
    i64, f64 = types.int64, types.float64
    table = (types.Array(i64, 2, "C"), types.Array(i64, 1, "C"))  # layout, cols
    rows = (types.Array(i64, 1, "C"),) * 2 + (types.Array(f64, 1, "C"),)  # flat, offsets, values
    per_row = (types.Array(f64, 2, "C"),) * 3  # cumulants, gammas, out
    return kn._run_all.compile((*kn.STATE_TYPES, *table, *rows, *per_row))


def step_entry() -> Callable:
    """:func:`agents._kernels._step_group` compiled (or loaded from cache) for its one signature.

    Calling the entry point skips numba's per-call type dispatch (about half of a step from
    Python); callers pass exactly :data:`agents._kernels.STEP_TYPES`.
    """
    return kn._step_group.compile(kn.STEP_TYPES)


class Group(NamedTuple):
    """One dutch trace: its step size, trace decay and number of weight columns."""

    alpha: float
    lam: float
    per_active: bool
    n_cols: int


class TraceGroups:
    """The state of ``groups`` dutch traces over ``n_features`` features.

    Args:
        n_features: Length of the feature vector.
        groups: The traces, validated by the caller.
        cols: Output position of each column, groups in order (default: in order).
    """

    def __init__(
        self, n_features: int, groups: Sequence[Group], cols: np.ndarray | None = None
    ) -> None:
        self.n = n_features
        n_cols = np.array([g.n_cols for g in groups], dtype=np.int64)
        self.n_out = int(n_cols.sum())
        self.cols = np.ascontiguousarray(np.arange(self.n_out) if cols is None else cols, np.int64)
        widths = 2 + n_cols
        layout = np.zeros((len(groups), kn.N_LAYOUT), dtype=np.int64)
        layout[:, kn.REC_BASE] = np.concatenate([[0], np.cumsum(widths)[:-1]])
        layout[:, kn.HIST_BASE] = np.concatenate([[0], np.cumsum(1 + n_cols)[:-1]])
        layout[:, kn.N_COLS] = n_cols
        layout[:, kn.OUT_BASE] = np.concatenate([[0], np.cumsum(n_cols)[:-1]])
        self.layout = layout
        self.rec = _records(self.n, 4 * -(-int(widths.sum()) // 4))
        self.hist = np.zeros((64, int((1 + n_cols).sum())))
        # st and it share a width: the scalars, the per-column values and the active features
        width = max(kn.N_SCALARS, kn.DIVERGED_AT + int(n_cols.max()), 32)
        self.st = np.zeros((len(groups), kn.N_ST_ROWS, width))
        for st, g in zip(self.st, groups, strict=True):
            sc = st[kn.SCALARS]
            sc[kn.SCALE] = 1.0
            sc[kn.ALPHA] = g.alpha
            sc[kn.LAM] = g.lam
            sc[kn.PER_ACTIVE] = float(g.per_active)
            sc[kn.RENORM] = RENORM_BELOW
            sc[kn.FLUSH] = FLUSH_BELOW
            sc[kn.DIV_FACTOR] = DIVERGENCE_FACTOR
        self.it = np.zeros((len(groups), kn.N_IT_ROWS, width), dtype=np.int64)
        for it, g in zip(self.it, groups, strict=True):
            it[kn.COUNTERS, kn.DIVERGED_AT : kn.DIVERGED_AT + g.n_cols] = -1
        self.out = np.empty(self.n_out)
        self.binary: bool | None = None
        self.started = False

    # -- reading --------------------------------------------------------------------------
    @property
    def time(self) -> int:
        """Index of the current state (all groups step together)."""
        return int(self.it[0, kn.COUNTERS, kn.TIME])

    def diverged_at(self) -> np.ndarray:
        """Per output: the state index at which it diverged, -1 if it has not."""
        out = np.empty(self.n_out, dtype=np.int64)
        for it, lay in zip(self.it, self.layout, strict=True):
            cols = self.cols[lay[kn.OUT_BASE] : lay[kn.OUT_BASE] + lay[kn.N_COLS]]
            out[cols] = it[kn.COUNTERS, kn.DIVERGED_AT : kn.DIVERGED_AT + lay[kn.N_COLS]]
        return out

    def weights(self) -> np.ndarray:
        """Dense theta, shape (n_features, outputs); O(n * outputs)."""
        return kn._materialise(self.rec, self.hist, self.st, self.it, self.layout, self.cols)

    # -- capacity and input checks --------------------------------------------------------
    def reserve(self, n_epochs: int, max_active: int) -> None:
        """Room for ``n_epochs`` more epochs per group and states of ``max_active`` indices."""
        need = int(self.it[:, kn.COUNTERS, kn.EPOCH].max()) + n_epochs
        if need > self.hist.shape[0]:
            grown = np.zeros((max(need, 2 * self.hist.shape[0]), self.hist.shape[1]))
            grown[: self.hist.shape[0]] = self.hist
            self.hist = grown
        width = self.st.shape[2]
        if max_active > width:
            size = max(max_active, 2 * width)
            it = np.zeros((*self.it.shape[:2], size), dtype=np.int64)
            it[:, :, :width] = self.it
            st = np.zeros((*self.st.shape[:2], size))
            st[:, :, :width] = self.st
            self.it, self.st = it, st

    def kind(self, binary: bool) -> None:
        """Fix the feature kind on first use; ValueError if it changes."""
        if self.binary is None:
            self.binary = binary
        elif self.binary != binary:
            kind = "binary (no values)" if self.binary else "real-valued (with values)"
            raise ValueError(f"values: this learner was fed {kind} features; keep one kind")

    def features(self, indices: object, values: object) -> tuple[np.ndarray, np.ndarray]:
        """One state's indices (1-D int64) and values (float64, empty when binary)."""
        if type(indices) is np.ndarray and indices.dtype is _INT64:
            idx = indices
        else:
            idx = as_indices(indices)
        if idx.ndim != 1:
            raise ValueError(f"indices must be 1-D for one state, got shape {idx.shape}")
        if values is None:
            self.kind(True)
            return idx, EMPTY
        self.kind(False)
        if type(values) is np.ndarray and values.dtype is _FLOAT64 and values.shape == idx.shape:
            return idx, values
        return idx, as_values(values, idx.shape)

    def raise_for(self, code: int) -> None:
        """ValueError for a kernel's error code (nothing for OK)."""
        if code != kn.OK:
            raise ValueError(_MESSAGES[code].format(n=self.n))

    # -- learning -------------------------------------------------------------------------
    def start(self, idx: np.ndarray, val: np.ndarray) -> np.ndarray:
        """Enter a first state in every group; the predictions (a view, overwritten later).

        A one-row :func:`agents._kernels._run_all` from unstarted groups: one compiled entry
        point fewer than a kernel of its own (seconds less compiling on a cold cache).
        """
        if idx.size and (idx.min() < 0 or idx.max() >= self.n):
            self.raise_for(kn.BAD_INDEX)
        if not np.isfinite(val).all():
            self.raise_for(kn.BAD_VALUE)
        self.reserve(2, idx.shape[0])
        counters = self.it[:, kn.COUNTERS]
        restarted = counters[:, kn.STARTED] == 1
        counters[:, kn.STARTED] = 0
        offsets = np.array([0, idx.shape[0]], dtype=np.int64)
        no_inputs = np.zeros((1, max(self.n_out, len(self.layout))))
        run_entry()(
            self.rec, self.hist, self.st, self.it, self.layout, self.cols,
            np.ascontiguousarray(idx), offsets, np.ascontiguousarray(val), no_inputs,
            no_inputs, self.out[None],
        )  # fmt: skip
        counters[restarted, kn.TIME] += 1  # a restart is a step in time (as in ``_start``)
        self.started = True
        return self.out

    def step(
        self, idx: np.ndarray, val: np.ndarray, cums: np.ndarray, gammas: np.ndarray
    ) -> np.ndarray:
        """One atomic transition of every group; the predictions (a view, overwritten later)."""
        code = kn._step_all(
            self.rec, self.hist, self.st, self.it, self.layout, self.cols, idx, val, cums,
            gammas, self.out,
        )  # fmt: skip
        if code == kn.NEED_ROOM:
            self.reserve(2, idx.shape[0])
            code = kn._step_all(
                self.rec, self.hist, self.st, self.it, self.layout, self.cols, idx, val, cums,
                gammas, self.out,
            )  # fmt: skip
        self.raise_for(code)
        return self.out

    def retry_one(self, idx: np.ndarray, val: np.ndarray, c: float, gamma: float) -> float:
        """After :func:`agents._kernels._step_group` returned NaN: grow and retry, or raise.

        NaN with no error is a diverged learner's prediction, returned as it is.
        """
        code = self.it[0, kn.COUNTERS, kn.ERROR]
        if code == kn.NEED_ROOM:
            self.reserve(2, idx.shape[0])
            pred = step_entry()(
                self.rec, self.hist, self.st, self.it, self.layout, 0, idx, val, c, gamma
            )
            code = self.it[0, kn.COUNTERS, kn.ERROR]
        else:
            pred = np.nan
        self.raise_for(int(code))
        return pred

    def predict(self, idx: np.ndarray, val: np.ndarray) -> np.ndarray:
        """Every output's prediction for a state, changing nothing (a new array)."""
        out = np.empty(self.n_out)
        code = kn._predict_all(
            self.rec, self.hist, self.st, self.it, self.layout, self.cols, idx, val, out
        )
        self.raise_for(code)
        return out

    def run(
        self,
        indices: object,
        cumulants: object,
        gammas_of: Callable[[int], np.ndarray],
        values: object,
    ) -> np.ndarray:
        """A whole stream, validated here: ``cumulants`` (T, outputs) and ``gammas_of(T)``.

        ``gammas_of`` returns the validated (T, groups) continuations for a stream of T states.
        """
        flat, offsets, shape = stream_indices(indices)
        flat, offsets = np.ascontiguousarray(flat), np.ascontiguousarray(offsets)
        n_steps = offsets.shape[0] - 1
        if flat.size and (flat.min() < 0 or flat.max() >= self.n):
            raise ValueError(f"indices must lie in [0, n_features={self.n})")
        if values is None:
            self.kind(True)
            flat_val = EMPTY
        else:
            self.kind(False)
            flat_val = np.ascontiguousarray(as_values(values, shape).reshape(-1))
            if not np.isfinite(flat_val).all():
                raise ValueError("values must be finite")
        cs = np.asarray(cumulants)
        if cs.dtype.kind not in "iuf":
            raise TypeError(f"cumulants must be real numbers, got dtype {cs.dtype}")
        if cs.shape == (n_steps,) and self.n_out == 1:
            cs = cs[:, None]
        if cs.shape != (n_steps, self.n_out):
            want = f"({n_steps},)" if self.n_out == 1 else f"({n_steps}, {self.n_out})"
            raise ValueError(f"cumulants must have shape {want}, got {cs.shape}")
        cs = np.ascontiguousarray(cs, dtype=np.float64)
        if not np.isfinite(cs).all():
            raise ValueError("cumulants must be finite")
        gammas = np.ascontiguousarray(gammas_of(n_steps), dtype=np.float64)
        out = np.empty((n_steps, self.n_out))
        if n_steps == 0:
            return out
        self.reserve(2, int(np.diff(offsets).max()))
        self.started = True
        done = 0
        while True:
            done += run_entry()(
                self.rec, self.hist, self.st, self.it, self.layout, self.cols, flat,
                offsets[done:], flat_val, cs[done:], gammas[done:], out[done:],
            )  # fmt: skip
            if done == n_steps:
                break
            self.reserve(self.hist.shape[0], 0)  # the epoch history is full: double it
        return out


def cumulant_array(cumulants: object, n: int) -> np.ndarray:
    """One step's ``n`` cumulants as float64 (TypeError if not numbers, ValueError if not n)."""
    arr = series(np.atleast_1d(cumulants), "cumulants")
    if arr.shape != (n,):
        raise ValueError(f"cumulants must be {n} real number(s), got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def _records(n: int, width: int) -> np.ndarray:
    """Zeroed (n, width) float64 feature records starting on a 64-byte (cache line) boundary.

    Written now rather than lazily zeroed by the OS, so no step pays a page fault.
    """
    nbytes = n * width * 8
    buf = np.empty(nbytes + 64, dtype=np.uint8)
    buf.fill(0)
    offset = -buf.ctypes.data % 64
    return buf[offset : offset + nbytes].view(np.float64).reshape(n, width)
