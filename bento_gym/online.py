"""One compiled call per online step: selective Kanerva encode, then a true online TD update.

``representations`` and ``agents`` never import each other; ``bento_gym`` may import both, so
the fused kernel lives here. :class:`OnlineSKC` encodes an observation with a
:class:`representations.SelectiveKanervaCoder` and learns from it with an
:class:`agents.TrueOnlineTD` in one numba call, through the entry point compiled for its one
signature (no per-call type dispatch, one call instead of two). Its predictions, the
learner's state and the coder's ``fallbacks`` are those of ``coder.features`` followed by
``learner.step``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numba
import numpy as np
from numba import njit

from agents import TrueOnlineTD
from agents._kernels import STEP_TYPES, _step_group
from agents._state import EMPTY
from agents._validation import check_real, check_unit
from bento_gym.jit import CACHE
from representations import SelectiveKanervaCoder
from representations._validation import as_observation, raise_status
from representations.kanerva import _skc_signature

__all__ = ["OnlineSKC"]


@njit(cache=CACHE)
def _skc_td_step(
    encode,
    x,
    fparams,
    protos,
    ibuf,
    fbuf,
    gbuf,
    flags,
    words,
    out,
    rec,
    hist,
    st,
    it,
    layout,
    val,
    c,
    gamma,
):  # pragma: no cover - compiled
    """Encode ``x`` into ``out`` by the coder's kernel ``encode``, then one learner step on it.

    Returns ``(prediction, status)``: ``status`` is the encoder's (negative: refused, nothing
    learned); the prediction is NaN also when the learner refused the step (see
    ``agents._kernels._step_group``).
    """
    status = encode(x, fparams, protos, ibuf, fbuf, gbuf, flags, words, out)
    if status < 0:
        return np.nan, status
    return _step_group(rec, hist, st, it, layout, np.int64(0), out, val, c, gamma), status


@functools.cache
def _entry(precision: str, real_valued: bool) -> tuple[Callable, Callable]:
    """A coder kind's encode kernel and ``_skc_td_step`` compiled (or loaded) for it."""
    (encode,) = SelectiveKanervaCoder.kernels_for(real_valued)
    # _step_group's types without grp and idx (the step passes 0 and the coder's output)
    learner = (*STEP_TYPES[:5], *STEP_TYPES[7:])
    compiled = _skc_td_step.compile((numba.typeof(encode), *_skc_signature(precision), *learner))
    return encode, compiled


class OnlineSKC:
    """A selective Kanerva coder and a true online TD(lambda) learner stepped as one call.

    Args:
        coder: The coder (binary or real-valued).
        learner: The learner, with ``n_features`` equal to the coder's.
    """

    def __init__(self, coder: SelectiveKanervaCoder, learner: TrueOnlineTD) -> None:
        if not isinstance(coder, SelectiveKanervaCoder):
            raise TypeError(f"coder must be a SelectiveKanervaCoder, got {type(coder).__name__}")
        if not isinstance(learner, TrueOnlineTD):
            raise TypeError(f"learner must be a TrueOnlineTD, got {type(learner).__name__}")
        if learner.n_features != coder.n_features:
            raise ValueError(
                f"learner.n_features must equal coder.n_features ({coder.n_features}), "
                f"got {learner.n_features}"
            )
        self.coder = coder
        self.learner = learner
        self._out = coder.out_buffer()
        self._values = coder.values if coder.real_valued else EMPTY
        self._encode, self._step = _entry(coder.precision, coder.real_valued)

    @property
    def indices(self) -> np.ndarray:
        """The active indices of the last observation (a view, overwritten by the next)."""
        return self._out

    def start(self, x: np.ndarray) -> float:
        """Encode a first observation and enter it (clearing the trace); its prediction."""
        return self.learner.start(*self.coder.features(x, self._out))

    def step(self, x: np.ndarray, cumulant: float, gamma: float) -> float:
        """Encode the next observation and learn from the transition into it.

        Args:
            x: The next observation, shape (d,).
            cumulant: Received on entering it.
            gamma: Its continuation in [0, 1].

        Returns:
            Its prediction under the updated weights (NaN once the learner diverged).
        """
        coder = self.coder
        x = as_observation(x, coder.n_dims)
        if type(cumulant) is not float:
            cumulant = check_real("cumulant", cumulant)
        if type(gamma) is not float:
            gamma = check_unit("gamma", gamma)
        state = self.learner._state
        pred, status = self._step(
            self._encode, x, coder._fparams, coder._flat, coder._ibuf, coder._fbuf, coder._gbuf,
            coder._flags, coder._words, self._out, state.rec, state.hist, state.st, state.it,
            state.layout, self._values, cumulant, gamma,
        )  # fmt: skip
        if status < 0:
            raise_status(status, x, coder.n_dims)
        coder.fallbacks += status
        if pred != pred:  # diverged, or refused: the state says which
            return state.retry_one(self._out, self._values, cumulant, gamma)
        return pred
