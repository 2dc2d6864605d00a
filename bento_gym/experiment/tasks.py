"""One run of an experiment: stream -> observations -> coder -> GVF learner -> metrics, timing.

:func:`run_task` is a pure function of its :class:`~bento_gym.experiment.grid.RunSpec` and
stream, so it gives the same numbers in any process, on any backend, after any resume
(the wall-clock timing columns aside).

How a run is measured:

* Learning: the whole stream is encoded with the coder's batch form and learned with the
  learner's compiled ``run`` (identical to stepping, see :mod:`agents`). The MAE between the
  predictions and the realised return ``G_t = C_{t+1} + gamma C_{t+2} + ...`` is taken over
  the last ``eval_fraction`` of the stream (the paper's metric: the last 10% of the states
  whose return is complete, the ~200 at the very end being incomplete, see
  :func:`agents.mae_last_fraction`), raw and divided by the range
  of the realised return over the stream (``mae_normalised``: a fraction of the range of
  what is predicted). A learner that diverges is flagged (``diverged``,
  ``diverged_at``) and its MAE is ``inf``; it does not stop the sweep.
* Time per step: a second, fresh learner is driven online, as on the arm: for each of the
  first ``timing_warmup + timing_steps`` steps, encode one observation, then one learner
  ``step``, each timed with :func:`time.perf_counter_ns` (encoding into a preallocated
  buffer with the coder's ``features(x, out)``, as a real-time loop would); the warm-up
  steps are dropped and the median and 99th percentile of encode, learn and their sum are
  reported in microseconds.
* Coders get their bounds from the Sorting env's observation space
  (:func:`bento_gym.signals.signal_bounds`, the servos' physical limits) or, with
  ``bounds = "calibration"``, from the range the stream covers in its first
  ``calibration_seconds`` (padded; :func:`calibration_bounds`), never from the whole stream,
  so learning stays honestly online. ``clipped_fraction`` is the share of observation values
  outside the bounds (clipped by the coder); ``features_touched`` counts the distinct
  features ever active.
* Baselines (:mod:`bento_gym.experiment.baselines`) are scored the same way; their coder and
  timing columns are null.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from agents import TrueOnlineTD, mae_last_fraction, prediction_log, realised_return, signal_range
from bento_gym.experiment.baselines import BASELINES, BaselineInput, evaluation_start
from bento_gym.experiment.coders import degenerate, features_touched, mean_active
from bento_gym.experiment.grid import BaselineSpec, RunSpec
from bento_gym.provenance import row_provenance
from bento_gym.signals import signal_bounds
from bento_gym.streams import read_stream
from bento_gym.timing import summarize_ns
from representations import Coder

__all__ = ["TIMING_COLUMNS", "calibration_bounds", "make_learner", "run_task"]

TIMING_COLUMNS: tuple[str, ...] = (
    "encode_median_us",
    "encode_p99_us",
    "learn_median_us",
    "learn_p99_us",
    "step_median_us",
    "step_p99_us",
    "wall_s",
)
"""Wall-clock columns of a results row: the only ones that differ between repeats."""

_read_stream_once = functools.lru_cache(maxsize=8)(read_stream)


def _load_stream(stream: pd.DataFrame | str | Path, signals: tuple[str, ...]) -> pd.DataFrame:
    """The stream itself, or the ``signals`` of the validated file, read once per process."""
    if isinstance(stream, pd.DataFrame):
        return stream
    return _read_stream_once(str(Path(stream).resolve()), signals)


def make_learner(spec: RunSpec, n_features: int) -> TrueOnlineTD:
    """A fresh learner of ``spec``'s GVF over ``n_features`` features."""
    return TrueOnlineTD(
        n_features,
        alpha=spec.gvf.alpha,
        lam=spec.gvf.lam,
        alpha_per_active=spec.gvf.alpha_per_active,
    )


def _time_online(
    spec: RunSpec,
    coder: Coder,
    x: np.ndarray,
    learner: Any,
    inputs: Callable[[int], tuple[Any, ...]],
) -> dict[str, float]:
    """Median and p99 (us) of encode, learn and whole online steps over the first steps.

    ``learner`` is fresh; its step ``t`` is ``learner.step(*inputs(t), indices, values)``
    (``inputs`` is called outside the timed part).
    """
    opts = spec.options
    n = min(len(x), opts.timing_warmup + opts.timing_steps + 1)
    warmup = min(opts.timing_warmup, max(n - 2, 0))
    out = coder.out_buffer()
    features = coder.features
    clock = time.perf_counter_ns
    encode_ns = np.zeros(n, np.int64)
    learn_ns = np.zeros(n, np.int64)
    learner.start(*features(x[0], out))
    for t in range(1, n):
        lead = inputs(t)
        t0 = clock()
        indices, values = features(x[t], out)
        t1 = clock()
        learner.step(*lead, indices, values)
        learn_ns[t] = clock() - t1
        encode_ns[t] = t1 - t0
    keep = slice(1 + warmup, n)
    out = {}
    for name, ns in (
        ("encode", encode_ns[keep]),
        ("learn", learn_ns[keep]),
        ("step", encode_ns[keep] + learn_ns[keep]),
    ):
        summary = summarize_ns(ns)
        out[f"{name}_median_us"] = summary["median_us"]
        out[f"{name}_p99_us"] = summary["p99_us"]
    return out


def calibration_bounds(
    x: np.ndarray, time_s: np.ndarray, seconds: float, margin: float, physical: tuple
) -> tuple[np.ndarray, np.ndarray]:
    """Bounds from what the stream covers in its first ``seconds``, padded by ``margin``.

    Each signal's min and max over the window are widened by ``margin`` times their range on
    each side; a signal constant over the window gets ``margin`` times 1% of its physical
    range instead (the coders need a positive width).

    Raises:
        ValueError: The window is longer than the stream.
    """
    window = time_s - time_s[0] < seconds
    if window.all():
        raise ValueError(
            f"[sensors].calibration_seconds: {seconds:g} s is not shorter than the stream "
            f"({time_s[-1] - time_s[0]:.1f} s)"
        )
    lo, hi = x[window].min(axis=0), x[window].max(axis=0)
    width = hi - lo
    width = np.where(width > 0, width, 0.01 * (physical[1] - physical[0]))
    return lo - margin * width, hi + margin * width


def _bounds(spec: RunSpec, df: pd.DataFrame, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    physical = signal_bounds(spec.signals)
    if spec.bounds == "physical":
        return physical
    return calibration_bounds(
        x,
        df["time"].to_numpy(np.float64),
        spec.calibration_seconds,
        spec.calibration_margin,
        physical,
    )


def _score(
    spec: RunSpec | BaselineSpec,
    df: pd.DataFrame,
    predictions: np.ndarray,
    cumulants: np.ndarray,
    returns: np.ndarray,
) -> tuple[dict[str, Any], pd.DataFrame, pd.DataFrame]:
    """The error columns, the end-of-stream trace and the whole log of one run's predictions."""
    mae = mae_last_fraction(predictions, returns, spec.options.eval_fraction)
    known = np.isfinite(returns)
    span = signal_range(returns[known])
    metrics = {"n_steps": len(df), "mae": mae, "mae_normalised": mae / span}
    log = prediction_log(predictions, cumulants, returns, time=df["time"].to_numpy(np.float64))
    complete = log[known]
    end = complete["time"].iloc[-1] if len(complete) else log["time"].iloc[-1]
    trace = complete[complete["time"] >= end - spec.options.trace_seconds].reset_index(drop=True)
    return metrics, trace, log


def _run_baseline(spec: BaselineSpec, df: pd.DataFrame, wall: float) -> dict[str, Any]:
    cumulants = np.ascontiguousarray(df[spec.gvf.cumulant].to_numpy(np.float64))
    returns = realised_return(cumulants, spec.gvf.gamma)
    baseline = BASELINES[spec.name]
    predictions = baseline.predict(
        BaselineInput(
            stream=df,
            cumulants=cumulants,
            gamma=spec.gvf.gamma,
            alpha=spec.gvf.alpha,
            lam=spec.gvf.lam,
            alpha_per_active=spec.gvf.alpha_per_active,
            eval_start=evaluation_start(returns, spec.options.eval_fraction),
            bin_seconds=spec.bin_seconds,
        )
    )
    metrics, trace, log = _score(spec, df, predictions, cumulants, returns)
    finite = bool(np.isfinite(predictions).all())
    row = spec.fields() | {
        "baseline": True,
        "n_features": baseline.n_features,
        "active_features": float(baseline.n_features),
        "degenerate": "",
        "features_touched": baseline.n_features,
        "clipped_fraction": math.nan,
        **metrics,
        "diverged": not finite,
        "diverged_at": None if finite else int(np.flatnonzero(~np.isfinite(predictions))[0]),
        **dict.fromkeys(TIMING_COLUMNS[:-1], math.nan),
        "wall_s": time.perf_counter() - wall,
        **row_provenance(),
    }
    return {"row": row, "trace": trace, "log": log if spec.options.log_predictions else None}


def run_task(spec: RunSpec | BaselineSpec, stream: pd.DataFrame | str | Path) -> dict[str, Any]:
    """Run one configuration (or baseline) on one stream.

    Args:
        spec: What to run.
        stream: The stream (a DataFrame in the stream schema, or a Parquet path; of a path,
            only the observed signals and the cumulant are read and validated, once per
            process).

    Returns:
        ``{"row": dict, "trace": DataFrame, "log": DataFrame | None}``: the results row
        (every config field, metrics and timing), the prediction trace at the end of the
        stream, and the whole per-step log if ``log_predictions`` is set. A run with ``gvfs``
        (a Horde) gives ``{"rows": [dict, ...], ...}`` instead, one row per GVF (see
        :func:`bento_gym.experiment.horde.run_horde`).
    """
    wall = time.perf_counter()
    observed = spec.signals if isinstance(spec, RunSpec) else ()
    df = _load_stream(stream, tuple(dict.fromkeys((*observed, spec.gvf.cumulant))))
    if isinstance(spec, BaselineSpec):
        return _run_baseline(spec, df, wall)
    if spec.gvfs:
        from bento_gym.experiment.horde import run_horde  # it builds on this module

        return run_horde(spec, df, wall)
    x = np.ascontiguousarray(df[list(spec.signals)].to_numpy(np.float64))
    cumulants = np.ascontiguousarray(df[spec.gvf.cumulant].to_numpy(np.float64))
    low, high = _bounds(spec, df, x)
    coder = spec.entry.build(low, high, spec.coder_params)

    indices, values = coder.features_batch(x)
    learner = make_learner(spec, coder.n_features)
    gamma = spec.gvf.gamma
    predictions = learner.run(indices, cumulants, gamma, values=values)
    returns = realised_return(cumulants, gamma)
    metrics, trace, log = _score(spec, df, predictions, cumulants, returns)
    fresh = make_learner(spec, coder.n_features)
    timing = _time_online(spec, coder, x, fresh, lambda t: (cumulants[t], gamma))

    active = mean_active(spec.entry, indices)
    row = spec.fields() | {
        "baseline": False,
        "n_features": int(coder.n_features),
        "active_features": active,
        "degenerate": degenerate(spec.entry, coder, x, active),
        "features_touched": features_touched(spec.entry, indices),
        "clipped_fraction": float(np.mean((x < low) | (x > high))),
        **metrics,
        "diverged": learner.diverged,
        "diverged_at": learner.diverged_at,
        **row_provenance(),
    }
    row |= timing | {"wall_s": time.perf_counter() - wall}
    return {
        "row": row,
        "trace": trace,
        "log": log if spec.options.log_predictions else None,
    }
