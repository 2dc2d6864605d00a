"""True online TD(lambda) on sparse features, at a cost proportional to the active features.

:class:`TrueOnlineTD` is Algorithm 1 of Travnik & Pilarski (ICORR 2017), the true online
TD(lambda) of van Seijen et al. (JMLR 2016) with a state-dependent discount ``gamma_t``::

    delta = C_{t+1} + gamma_{t+1} theta_t.x_{t+1} - theta_{t-1}.x_t
    e_t = gamma_t lam e_{t-1} + alpha_t (1 - gamma_t lam e_{t-1}.x_t) x_t
    theta_{t+1} = theta_t + delta e_t - alpha_t (theta_t.x_t - theta_{t-1}.x_t) x_t

Its weights after every step equal those of the online lambda-return algorithm (the forward
view). :class:`SharedTraceTD` learns several weight vectors (one per cumulant) over one dutch
trace, which depends only on the features, alpha, gamma and lambda; :class:`TrueOnlineTD` is
its one-output form.

Features are sparse: ``indices`` (int) of the active features, binary, or with ``values``
(real-valued). A repeated index adds up, so an index given twice is a feature of value 2
(a hash collision in a tile coder).

Lazy trace, O(active) per step
------------------------------
A dense step costs O(n): ``e *= gamma * lam`` and ``theta += c * e`` touch every traced
feature. Instead the trace is ``e = s * e_tilde`` with one global scale ``s`` and theta is
``theta_tilde + e_tilde * A`` with one global accumulator ``A``: decaying the trace is
``s *= gamma * lam``, ``theta += c * e`` is ``A += c * s``, and changing ``e_tilde[i]`` by
``d`` subtracts ``d * A`` from ``theta_tilde[i]`` so that theta stays the same. Only the
active features' entries are touched.

Entries added at a small ``s`` are stored as ``value / s``, which would cancel
catastrophically; so when ``s`` falls below :data:`agents.config.RENORM_BELOW` (1e-4) an
*epoch* ends: its final ``(s_k, A_k)`` is appended to a history and ``s = 1, A = 0`` again,
in O(1). Every feature records the epoch it was last brought up to date in; when it is next
touched it is carried through the epochs since (``theta_tilde += e_tilde * A_k``,
``e_tilde *= s_k``). Each epoch shrinks its trace by at least 1e-4, and once an entry has
decayed by :data:`agents.config.FLUSH_BELOW` (1e-16) across epoch boundaries it is set to 0
(its remaining effect is about one rounding of the dense algorithm), so catching up takes
at most five epochs: the worst-case cost of a step is O(active features x outputs),
independent of ``n_features``. Memory: one record per feature (``e_tilde``, its epoch,
``theta_tilde`` per output; 32 bytes for one output, ``8 * (2 + outputs)`` rounded up to a
multiple of 32 in general, written at construction so no step page-faults) plus
``8 * (1 + outputs)`` bytes per epoch (about one epoch per 80 steps at gamma = 0.9,
lambda = 0.99; one per step if gamma * lambda = 0). :attr:`SharedTraceTD.weights`
materialises theta in O(n).

Semantics: ``start(indices)`` enters the first state (and clears the trace: a new episode);
``step(cumulant, gamma, indices)`` learns from the transition into that next state
(``cumulant`` arrives on entering it, ``gamma`` is its continuation) and returns its
prediction under the updated weights. ``run`` does a whole stream in one compiled call and
continues from the current state if the learner was started, so a stream processed in
chunks gives the same numbers as in one piece.

Step size: ``alpha`` as given (the paper's raw 0.001), or with ``alpha_per_active=True``
divided by the number of indices of the state being updated (repeats counted).

Divergence: a prediction that is not finite or exceeds
``DIVERGENCE_FACTOR * (1 + max |cumulant| seen)`` (1e6) marks that output diverged at that
time step (:attr:`SharedTraceTD.diverged_at`); it stops learning, its weights stay as they
were after the diverging update, and every prediction it returns from then on is NaN. Nothing
is raised, so a sweep survives; callers must check ``diverged``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from agents import _kernels as kn
from agents.config import DIVERGENCE_FACTOR, FLUSH_BELOW, RENORM_BELOW

__all__ = ["SharedTraceTD", "TrueOnlineTD", "check_params"]

_EMPTY = np.empty(0, dtype=np.float64)
_INT64 = np.dtype(np.int64)
_FLOAT64 = np.dtype(np.float64)
_ERRORS = {
    kn.BAD_INDEX: "indices must lie in [0, n_features={n}) (got an index outside)",
    kn.BAD_VALUE: "values must be finite",
    kn.BAD_CUMULANT: "cumulant must be finite",
}

IndicesLike = np.ndarray | Sequence[int] | tuple[np.ndarray, np.ndarray]


def _check_unit(name: str, x: float) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float | np.floating | np.integer):
        raise TypeError(f"{name} must be a real number, got {type(x).__name__}")
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"{name} must lie in [0, 1], got {x}")
    return float(x)


def check_params(n_features: int, alpha: float, lam: float, n_outputs: int = 1) -> None:
    """Raise TypeError/ValueError naming the first bad learner parameter."""
    for name, val in (("n_features", n_features), ("n_outputs", n_outputs)):
        if isinstance(val, bool) or not isinstance(val, int | np.integer):
            raise TypeError(f"{name} must be an int, got {type(val).__name__}")
        if val < 1:
            raise ValueError(f"{name} must be >= 1, got {val}")
    if isinstance(alpha, bool) or not isinstance(alpha, int | float | np.floating):
        raise TypeError(f"alpha must be a real number, got {type(alpha).__name__}")
    if not (np.isfinite(alpha) and alpha > 0):
        raise ValueError(f"alpha must be a finite number > 0, got {alpha}")
    _check_unit("lam", lam)


def _as_indices(indices: object, name: str = "indices") -> np.ndarray:
    arr = np.asarray(indices)
    if arr.size == 0:
        return np.zeros(arr.shape, dtype=np.int64)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must be integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _as_values(values: object, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"values must be real numbers, got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ValueError(f"values must have the shape of indices {shape}, got {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.float64)


class SharedTraceTD:
    """True online TD(lambda) for ``n_outputs`` cumulants sharing one dutch trace.

    All outputs share the features, ``alpha``, ``lam`` and the per-step ``gamma``; each has
    its own weight vector (a column of an ``(n_features, n_outputs)`` matrix) and cumulant.

    Args:
        n_features: Length of the feature vector (>= 1).
        alpha: Step size (> 0).
        lam: Trace decay lambda in [0, 1].
        n_outputs: Number of cumulants learned together (>= 1).
        alpha_per_active: Divide ``alpha`` by the number of active indices of each state.
    """

    def __init__(
        self,
        n_features: int,
        alpha: float,
        lam: float,
        n_outputs: int = 1,
        *,
        alpha_per_active: bool = False,
    ) -> None:
        check_params(n_features, alpha, lam, n_outputs)
        self._lam = float(lam)
        self._alpha = float(alpha)
        self._n = int(n_features)
        self._g = int(n_outputs)
        self._per_active = bool(alpha_per_active)
        self._rec = _records(self._n, 4 * -(-(2 + self._g) // 4))
        self._hist = np.zeros((64, 1 + self._g))
        # st and it share a width: the scalars, the per-column values and the active features
        width = max(kn.N_SC, kn.N_CNT + self._g, 32)
        self._st = np.zeros((kn.N_ST_ROWS, width))
        sc = self._st[kn.SC]
        sc[kn.S] = 1.0
        sc[kn.ALPHA] = self._alpha
        sc[kn.LAM] = self._lam
        sc[kn.PER_ACTIVE] = float(self._per_active)
        sc[kn.RENORM] = RENORM_BELOW
        sc[kn.FLUSH] = FLUSH_BELOW
        sc[kn.DIVF] = DIVERGENCE_FACTOR
        self._it = np.zeros((2, width), dtype=np.int64)
        self._it[kn.CNT, kn.N_CNT : kn.N_CNT + self._g] = -1
        self._binary: bool | None = None
        self._started = False

    # -- properties -------------------------------------------------------------------------
    @property
    def n_features(self) -> int:
        """Length of the feature vector."""
        return self._n

    @property
    def n_outputs(self) -> int:
        """Number of weight vectors (cumulants) sharing the trace."""
        return self._g

    @property
    def alpha(self) -> float:
        """Step size as given (before any division by the active count)."""
        return self._alpha

    @property
    def lam(self) -> float:
        """Trace decay lambda."""
        return self._lam

    @property
    def alpha_per_active(self) -> bool:
        """Whether ``alpha`` is divided by each state's number of active indices."""
        return self._per_active

    @property
    def started(self) -> bool:
        """Whether a first state has been entered (by :meth:`start` or :meth:`run`)."""
        return self._started

    @property
    def time(self) -> int:
        """Index of the current state in the learner's life (0 after the first start)."""
        return int(self._it[kn.CNT, kn.TIME])

    @property
    def diverged(self) -> np.ndarray:
        """Per output: whether its prediction went non-finite or beyond the bound."""
        return self._it[kn.CNT, kn.N_CNT : kn.N_CNT + self._g] >= 0

    @property
    def diverged_at(self) -> np.ndarray:
        """Per output: the state index at which it diverged, -1 if it has not."""
        return self._it[kn.CNT, kn.N_CNT : kn.N_CNT + self._g].copy()

    @property
    def weights(self) -> np.ndarray:
        """Dense float64 copy of theta, shape (n_features, n_outputs); O(n) to build."""
        return kn._materialise(
            self._rec,
            self._hist,
            self._it[kn.CNT, kn.K],
            self._st[kn.A, : self._g].copy(),
            self._st[kn.SC, kn.FLUSH],
        )

    # -- capacity and input checks ----------------------------------------------------------
    def _reserve(self, n_epochs: int, max_active: int) -> None:
        need = int(self._it[kn.CNT, kn.K]) + n_epochs
        if need > self._hist.shape[0]:
            grown = np.zeros((max(need, 2 * self._hist.shape[0]), 1 + self._g))
            grown[: self._hist.shape[0]] = self._hist
            self._hist = grown
        width = self._st.shape[1]
        if max_active > width:
            size = max(max_active, 2 * width)
            it = np.zeros((2, size), dtype=np.int64)
            it[:, :width] = self._it
            st = np.zeros((kn.N_ST_ROWS, size))
            st[:, :width] = self._st
            self._it, self._st = it, st

    def _kind(self, binary: bool) -> None:
        if self._binary is None:
            self._binary = binary
        elif self._binary != binary:
            kind = "binary (no values)" if self._binary else "real-valued (with values)"
            raise ValueError(f"values: this learner was fed {kind} features; keep one kind")

    def _features(self, indices: object, values: object) -> tuple[np.ndarray, np.ndarray]:
        if type(indices) is np.ndarray and indices.dtype is _INT64:
            idx = indices
        else:
            idx = _as_indices(indices)
        if idx.ndim != 1:
            raise ValueError(f"indices must be 1-D for one state, got shape {idx.shape}")
        if values is None:
            self._kind(True)
            return idx, _EMPTY
        self._kind(False)
        if type(values) is np.ndarray and values.dtype is _FLOAT64 and values.shape == idx.shape:
            return idx, values
        return idx, _as_values(values, idx.shape)

    def _raise(self, code: int) -> None:
        if code != kn.OK:
            raise ValueError(_ERRORS[code].format(n=self._n))

    # -- learning ---------------------------------------------------------------------------
    def start(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """Enter a first state (a new episode: the trace is cleared).

        Args:
            indices: Active feature indices of the state, 1-D int.
            values: Their values (real-valued features), or None for binary features.

        Returns:
            The predictions for the state, shape (n_outputs,).
        """
        idx, val = self._features(indices, values)
        code = kn._start_checked(self._rec, self._hist, self._st, self._it, idx, val)
        if code == kn.NEED_ROOM:
            self._reserve(2, idx.shape[0])
            code = kn._start_checked(self._rec, self._hist, self._st, self._it, idx, val)
        self._raise(code)
        self._started = True
        return self._st[kn.OUT, : self._g].copy()

    def step(
        self, cumulants: object, gamma: float, indices: IndicesLike, values: object = None
    ) -> np.ndarray:
        """Learn from the transition into the next state and predict for it.

        Args:
            cumulants: Per output, the cumulant received on entering the next state.
            gamma: The next state's continuation (discount) in [0, 1].
            indices: Active feature indices of the next state, 1-D int.
            values: Their values, or None for binary features.

        Returns:
            The next state's predictions under the updated weights, shape (n_outputs,);
            NaN for outputs that have diverged (see :attr:`diverged`).
        """
        try:
            self._st[kn.CUM, : self._g] = cumulants
        except (TypeError, ValueError):
            raise ValueError(
                f"cumulants must be {self._g} real number(s), got {cumulants!r}"
            ) from None
        self._learn(gamma, indices, values, float(self._st[kn.CUM, 0]))
        return self._st[kn.OUT, : self._g].copy()

    def _learn(self, gamma: float, indices: object, values: object, c_0: float) -> float:
        """:meth:`step` with the cumulants in ``st[CUM]``, or ``c_0`` for a single output.

        Returns the first output's prediction.
        """
        if not self._started:
            raise ValueError("step() before start(): call start(indices) for the first state")
        if type(gamma) is not float or not 0.0 <= gamma <= 1.0:
            gamma = _check_unit("gamma", gamma)
        if (
            values is None
            and self._binary
            and type(indices) is np.ndarray
            and indices.dtype is _INT64
            and indices.ndim == 1
        ):
            idx, val = indices, _EMPTY
        else:
            idx, val = self._features(indices, values)
        pred = kn._step(self._rec, self._hist, self._st, self._it, idx, val, gamma, c_0)
        if pred != pred and self._it[kn.CNT, kn.ERR] == kn.NEED_ROOM:
            self._reserve(2, idx.shape[0])
            pred = kn._step(self._rec, self._hist, self._st, self._it, idx, val, gamma, c_0)
        if pred != pred and self._it[kn.CNT, kn.ERR] != kn.OK:
            self._raise(int(self._it[kn.CNT, kn.ERR]))
        return pred

    def run(
        self,
        indices: IndicesLike,
        cumulants: object,
        gamma: float | np.ndarray,
        values: object = None,
    ) -> np.ndarray:
        """Learn from a whole stream in one compiled call.

        If the learner has not been started, row 0 is the first state (as :meth:`start`;
        ``cumulants[0]`` is unused); otherwise row 0 is the state entered from the current
        one (as :meth:`step`), so chunks of a stream give the numbers of the whole.

        Args:
            indices: ``(T, m)`` int array of active indices, or the ragged form
                ``(indices_flat, offsets)`` with row ``t`` at ``offsets[t]:offsets[t+1]``
                (``offsets`` has ``T + 1`` entries, starting at 0).
            cumulants: ``cumulants[t]`` arrives on entering state ``t``; shape
                ``(T, n_outputs)``, or ``(T,)`` for one output.
            gamma: State ``t``'s continuation, a scalar or a ``(T,)`` array in [0, 1].
            values: None (binary), or values shaped like ``indices`` (``(T, m)``, or flat
                for the ragged form).

        Returns:
            ``(T, n_outputs)`` predictions, ``predictions[t]`` for state ``t`` as
            :meth:`start`/:meth:`step` would return it (NaN once an output has diverged).
        """
        flat, offsets, shape = _stream_indices(indices)
        n_steps = offsets.shape[0] - 1
        if flat.size and (flat.min() < 0 or flat.max() >= self._n):
            raise ValueError(f"indices must lie in [0, n_features={self._n})")
        if values is None:
            self._kind(True)
            flat_val = _EMPTY
        else:
            self._kind(False)
            flat_val = _as_values(values, shape).reshape(-1)
            if not np.isfinite(flat_val).all():
                raise ValueError("values must be finite")
        try:
            cs = np.asarray(cumulants, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError("cumulants must be real numbers") from None
        if cs.shape == (n_steps,) and self._g == 1:
            cs = cs[:, None]
        if cs.shape != (n_steps, self._g):
            want = f"({n_steps},)" if self._g == 1 else f"({n_steps}, {self._g})"
            raise ValueError(f"cumulants must have shape {want}, got {cs.shape}")
        cs = np.ascontiguousarray(cs)
        if not np.isfinite(cs).all():
            raise ValueError("cumulants must be finite")
        gammas = _stream_gamma(gamma, n_steps)
        out = np.empty((n_steps, self._g))
        if n_steps == 0:
            return out
        self._reserve(2, int(np.diff(offsets).max()))
        self._started = True
        done = 0
        while True:
            done += kn._run(
                self._rec, self._hist, self._st, self._it, flat, offsets[done:],
                flat_val, cs[done:], gammas[done:], out[done:],
            )  # fmt: skip
            if done == n_steps:
                break
            self._reserve(self._hist.shape[0], 0)  # the epoch history is full: double it
        return out


def _records(n: int, width: int) -> np.ndarray:
    """Zeroed (n, width) float64 feature records starting on a 64-byte (cache line) boundary.

    Written now rather than lazily zeroed by the OS, so no step pays a page fault.
    """
    nbytes = n * width * 8
    buf = np.empty(nbytes + 64, dtype=np.uint8)
    buf.fill(0)
    offset = -buf.ctypes.data % 64
    return buf[offset : offset + nbytes].view(np.float64).reshape(n, width)


def _stream_indices(indices: object) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Flat int64 indices, int64 offsets and the shape ``values`` must have."""
    if isinstance(indices, tuple) and len(indices) == 2:
        flat = _as_indices(indices[0], "indices_flat")
        offsets = _as_indices(indices[1], "offsets")
        if flat.ndim != 1 or offsets.ndim != 1 or offsets.size < 1:
            raise ValueError("ragged indices must be (indices_flat 1-D, offsets 1-D, T + 1)")
        if offsets[0] != 0 or offsets[-1] != flat.size or (np.diff(offsets) < 0).any():
            raise ValueError("offsets must start at 0, never decrease and end at len(indices_flat)")
        return flat, offsets, flat.shape
    arr = _as_indices(indices)
    if arr.ndim != 2:
        raise ValueError(f"indices must be (T, m) or (indices_flat, offsets), got {arr.shape}")
    n_steps, m = arr.shape
    offsets = np.arange(n_steps + 1, dtype=np.int64) * m
    return arr.reshape(-1), offsets, arr.shape


def _stream_gamma(gamma: object, n_steps: int) -> np.ndarray:
    """Gamma as a validated (T,) float64 array."""
    if np.ndim(gamma) == 0:
        return np.full(n_steps, _check_unit("gamma", gamma))  # type: ignore[arg-type]
    g = np.asarray(gamma, dtype=np.float64)
    if g.shape != (n_steps,):
        raise ValueError(f"gamma must be a scalar or shape ({n_steps},), got {g.shape}")
    if not ((g >= 0.0) & (g <= 1.0)).all():
        raise ValueError("gamma must lie in [0, 1] at every step")
    return np.ascontiguousarray(g)


class TrueOnlineTD:
    """True online TD(lambda) for one cumulant (Algorithm 1 of the paper).

    Args:
        n_features: Length of the feature vector (>= 1).
        alpha: Step size (> 0); the paper uses 0.001.
        lam: Trace decay lambda in [0, 1]; the paper uses 0.99.
        alpha_per_active: Divide ``alpha`` by the number of active indices of each state.
    """

    def __init__(
        self, n_features: int, alpha: float, lam: float, *, alpha_per_active: bool = False
    ) -> None:
        self._core = SharedTraceTD(n_features, alpha, lam, 1, alpha_per_active=alpha_per_active)

    n_features = property(lambda self: self._core.n_features, doc="Feature vector length.")
    alpha = property(lambda self: self._core.alpha, doc="Step size as given.")
    lam = property(lambda self: self._core.lam, doc="Trace decay lambda.")
    alpha_per_active = property(
        lambda self: self._core.alpha_per_active, doc="Whether alpha is per active index."
    )
    started = property(lambda self: self._core.started, doc="Whether a state was entered.")
    time = property(lambda self: self._core.time, doc="Index of the current state.")

    @property
    def diverged(self) -> bool:
        """Whether a prediction went non-finite or beyond the bound (learning stopped)."""
        return bool(self._core.diverged[0])

    @property
    def diverged_at(self) -> int | None:
        """The state index at which the learner diverged, or None."""
        at = int(self._core.diverged_at[0])
        return None if at < 0 else at

    @property
    def weights(self) -> np.ndarray:
        """Dense float64 copy of theta, shape (n_features,)."""
        return self._core.weights[:, 0]

    def start(self, indices: IndicesLike, values: object = None) -> float:
        """Enter a first state (clearing the trace) and return its prediction."""
        return float(self._core.start(indices, values)[0])

    def step(
        self, cumulant: float, gamma: float, indices: IndicesLike, values: object = None
    ) -> float:
        """Learn from the transition into the given next state and return its prediction.

        Args:
            cumulant: Received on entering the next state.
            gamma: The next state's continuation in [0, 1].
            indices: Active feature indices of the next state, 1-D int.
            values: Their values, or None for binary features.

        Returns:
            The next state's prediction under the updated weights (NaN once diverged).
        """
        if type(cumulant) is not float:
            try:
                cumulant = float(cumulant)
            except (TypeError, ValueError):
                raise ValueError(f"cumulant must be a real number, got {cumulant!r}") from None
        return self._core._learn(gamma, indices, values, cumulant)

    def run(
        self,
        indices: IndicesLike,
        cumulants: object,
        gamma: float | np.ndarray,
        values: object = None,
    ) -> np.ndarray:
        """A whole stream in one compiled call; see :meth:`SharedTraceTD.run`.

        Returns:
            ``(T,)`` predictions, identical to step-by-step ones.
        """
        return self._core.run(indices, cumulants, gamma, values)[:, 0]
