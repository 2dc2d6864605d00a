"""Realised returns of a finite stream and the paper's prediction-error metric.

``realised_return`` computes ``G_t = C_{t+1} + gamma_{t+1} G_{t+1}`` offline by the backward
recursion, with ``gamma_t`` the continuation of state ``t`` (a constant, or one per step).

The incomplete tail: a stream of T states has no cumulant after ``C_{T-1}``, so the
computed ``G_t`` misses ``w_t * G_{T-1}`` with ``w_t = gamma_{t+1} ... gamma_{T-1}`` (the
weight of the unseen future; ``w_{T-1} = 1``). A return is *complete* when ``w_t <= tol``
(default 1e-9: at gamma = 0.9 all but the last 197 steps). By default the incomplete tail is
NaN, marking "not known", and :func:`mae_last_fraction` scores only complete returns, so
the truncation cannot bias the metric; ``tol=None`` gives the returns over the available
horizon instead.

The paper's metric is the mean absolute error between predictions and realised returns over
the last 10% of a stream. :func:`mae_last_fraction` takes the states whose return is known
(not NaN) and scores the last ``ceil(fraction * n_known)`` of them, so a stream of T states
at gamma = 0.9 is scored on states ``[k - ceil(0.1 k), k)`` with ``k = T - 197``; it can also
divide the error by the signal's range.
"""

from __future__ import annotations

import math

import numpy as np

from agents._validation import series, stream_gamma

__all__ = ["complete_returns", "mae_last_fraction", "realised_return", "signal_range"]


def complete_returns(gamma: float | np.ndarray, n_steps: int, tol: float = 1e-9) -> np.ndarray:
    """Which of ``n_steps`` realised returns miss at most ``tol`` of weight on the unseen future.

    Args:
        gamma: Continuation per state, a scalar or an ``(n_steps,)`` array in [0, 1].
        n_steps: Length of the stream.
        tol: Largest allowed weight ``w_t = gamma_{t+1} ... gamma_{T-1}`` of the missing tail.

    Returns:
        Boolean ``(n_steps,)`` mask, True where the return is complete.
    """
    if isinstance(tol, bool) or not isinstance(tol, int | float | np.floating):
        raise TypeError(f"tol must be a real number, got {type(tol).__name__}")
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol}")
    g = stream_gamma(gamma, n_steps)
    weight = np.ones(n_steps)
    if n_steps > 1:
        weight[:-1] = np.cumprod(g[:0:-1])[::-1]
    return weight <= tol


def realised_return(
    cumulants: object, gamma: float | np.ndarray, tol: float | None = 1e-9
) -> np.ndarray:
    """Discounted future cumulant ``G_t = C_{t+1} + gamma_{t+1} C_{t+2} + ...`` of each state.

    Args:
        cumulants: ``cumulants[t]`` arrives on entering state ``t`` (``cumulants[0]`` unused).
        gamma: Continuation of each state, a scalar or a ``(T,)`` array in [0, 1].
        tol: Returns whose missing tail weighs more than ``tol`` are NaN (see the module
            docstring); None computes every return over the available horizon.

    Returns:
        ``(T,)`` float64 realised returns.
    """
    c = series(cumulants, "cumulants")
    if not np.isfinite(c).all():
        raise ValueError("cumulants must be finite")
    g = stream_gamma(gamma, c.size)
    out = np.zeros(c.size)
    acc = 0.0
    for t in range(c.size - 2, -1, -1):
        acc = c[t + 1] + g[t + 1] * acc
        out[t] = acc
    if tol is not None:
        out[~complete_returns(g, c.size, tol)] = np.nan
    return out


def signal_range(x: object) -> float:
    """``max - min`` of a signal (the normaliser of the error); ValueError if not positive.

    NaN entries (the incomplete tail of a :func:`realised_return`) are ignored; the rest
    must be finite, and at least one value must be left.
    """
    arr = series(x, "signal")
    arr = arr[~np.isnan(arr)]
    if arr.size == 0 or not np.isfinite(arr).all():
        raise ValueError("signal must hold at least one value and be finite apart from NaNs")
    span = float(arr.max() - arr.min())
    if span <= 0:
        raise ValueError("signal is constant: its range is 0, so the error cannot be normalised")
    return span


def mae_last_fraction(
    predictions: object,
    returns: object,
    fraction: float = 0.1,
    span: float | None = None,
) -> float:
    """Mean absolute error over the last ``fraction`` of a stream (the paper's metric).

    Args:
        predictions: ``(T,)`` predictions, one per state.
        returns: ``(T,)`` realised returns; NaN (incomplete) ones are not scored.
        fraction: Share of the states with known returns, at the end, that is scored, in
            (0, 1].
        span: If given, the error is divided by it (the cumulant's range, see
            :func:`signal_range`), giving an error comparable across signals.

    Returns:
        The error; ``inf`` if a scored prediction is not finite (a diverged learner).
    """
    p = series(predictions, "predictions")
    r = series(returns, "returns")
    if p.shape != r.shape:
        raise ValueError(f"predictions {p.shape} and returns {r.shape} must have one shape")
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"fraction must lie in (0, 1], got {fraction}")
    if span is not None and not span > 0:
        raise ValueError(f"span must be > 0, got {span}")
    known = ~np.isnan(r)
    if not known.any():
        raise ValueError("returns: no complete realised return to score (stream too short)")
    p, r = p[known], r[known]
    start = p.size - math.ceil(fraction * p.size)
    p, r = p[start:], r[start:]
    if not np.isfinite(p).all():
        return math.inf
    mae = float(np.mean(np.abs(p - r)))
    return mae / span if span is not None else mae
