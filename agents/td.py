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
from typing import Any, ClassVar

import numpy as np

from agents._kernels import _run_all, _step_group
from agents._state import EMPTY, Group, TraceGroups, cumulant_array, step_entry
from agents._validation import (
    check_alpha,
    check_count,
    check_flag,
    check_real,
    check_unit,
    stream_gamma,
)

__all__ = ["IndicesLike", "SharedTraceTD", "TrueOnlineTD"]

IndicesLike = np.ndarray | Sequence[int] | tuple[np.ndarray, np.ndarray]
_INT64 = np.dtype(np.int64)
_FLOAT64 = np.dtype(np.float64)
_NP_FLOAT = np.float64
_EMPTY = EMPTY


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
        *,
        alpha: float,
        lam: float,
        n_outputs: int = 1,
        alpha_per_active: bool = False,
    ) -> None:
        self._n_features = check_count("n_features", n_features)
        self._alpha = check_alpha(alpha)
        self._lam = check_unit("lam", lam)
        self._n_outputs = check_count("n_outputs", n_outputs)
        self._per_active = check_flag("alpha_per_active", alpha_per_active)
        group = Group(self._alpha, self._lam, self._per_active, self._n_outputs)
        self._state = TraceGroups(self._n_features, [group])
        self._gamma = np.zeros(1)

    # -- properties -------------------------------------------------------------------------
    @property
    def n_features(self) -> int:
        """Length of the feature vector."""
        return self._n_features

    @property
    def n_outputs(self) -> int:
        """Number of weight vectors (cumulants) sharing the trace."""
        return self._n_outputs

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
        return self._state.started

    @property
    def time(self) -> int:
        """Index of the current state in the learner's life (0 after the first start)."""
        return self._state.time

    @property
    def diverged(self) -> np.ndarray:
        """Per output: whether its prediction went non-finite or beyond the bound."""
        return self._state.diverged_at() >= 0

    @property
    def diverged_at(self) -> np.ndarray:
        """Per output: the state index at which it diverged, -1 if it has not."""
        return self._state.diverged_at()

    @property
    def weights(self) -> np.ndarray:
        """Dense float64 copy of theta, shape (n_features, n_outputs); O(n) to build."""
        return self._state.weights()

    # -- learning ---------------------------------------------------------------------------
    def start(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """Enter a first state (a new episode: the trace is cleared).

        Args:
            indices: Active feature indices of the state, 1-D int.
            values: Their values (real-valued features), or None for binary features.

        Returns:
            The predictions for the state, shape (n_outputs,).
        """
        return self._state.start(*self._state.features(indices, values)).copy()

    def predict(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """The predictions for a state under the current weights, learning nothing.

        Equal to what :meth:`step` into that state would see as its old prediction; no
        state changes (the trace, the weights and the current state stay as they are).

        Args:
            indices: Active feature indices of the state, 1-D int.
            values: Their values, or None for binary features.

        Returns:
            Shape (n_outputs,); NaN for outputs that have diverged.
        """
        return self._state.predict(*self._state.features(indices, values))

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
        cums = cumulant_array(cumulants, self._n_outputs)
        self._gamma[0] = check_unit("gamma", gamma)
        idx, val = self._state.features(indices, values)
        return self._state.step(idx, val, cums, self._gamma).copy()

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
        return self._state.run(
            indices, cumulants, lambda n_steps: stream_gamma(gamma, n_steps)[:, None], values
        )


class TrueOnlineTD:
    """True online TD(lambda) for one cumulant (Algorithm 1 of the paper).

    Args:
        n_features: Length of the feature vector (>= 1).
        alpha: Step size (> 0); the paper uses 0.001.
        lam: Trace decay lambda in [0, 1]; the paper uses 0.99.
        alpha_per_active: Divide ``alpha`` by the number of active indices of each state.
    """

    kernels: ClassVar[tuple[Any, ...]] = (_step_group, _run_all)
    """The numba kernels it calls, roots of their call trees (compiled on first use, cached)."""

    def __init__(
        self, n_features: int, *, alpha: float, lam: float, alpha_per_active: bool = False
    ) -> None:
        self._core = SharedTraceTD(
            n_features, alpha=alpha, lam=lam, alpha_per_active=alpha_per_active
        )
        self._state = self._core._state
        self._step = step_entry()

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

    def predict(self, indices: IndicesLike, values: object = None) -> float:
        """The prediction for a state under the current weights, learning nothing.

        See :meth:`SharedTraceTD.predict`.
        """
        return float(self._core.predict(indices, values)[0])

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
        state = self._state
        if type(cumulant) is not float and type(cumulant) is not _NP_FLOAT:
            cumulant = check_real("cumulant", cumulant)
        if type(gamma) is not float:
            gamma = check_unit("gamma", gamma)
        # the fast path: a 1-D int64 array, binary or with float64 values of its shape,
        # straight into the compiled entry point (no type dispatch; it only reads them, so
        # read-only arrays are fine)
        if (
            type(indices) is np.ndarray
            and indices.dtype is _INT64
            and indices.ndim == 1
            and (
                (values is None and state.binary)
                or (
                    type(values) is np.ndarray
                    and values.dtype is _FLOAT64
                    and values.shape == indices.shape
                    and state.binary is False
                )
            )
        ):
            idx, val = indices, _EMPTY if values is None else values
        else:
            idx, val = state.features(indices, values)
        pred = self._step(
            state.rec, state.hist, state.st, state.it, state.layout, 0, idx, val, cumulant, gamma
        )
        if pred != pred:  # diverged, or refused: the state says which
            return state.retry_one(idx, val, cumulant, gamma)
        return pred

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
