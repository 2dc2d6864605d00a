"""Baselines: predictors of the same return without a coder, scored exactly like every run.

A learner that cannot beat them has not learned anything the sensors did not hand it. Each
entry of :data:`BASELINES` maps a stream to one prediction per state:

* ``persistence``: ``C_t / (1 - gamma)``, the return if the cumulant stayed at its current
  value (the shoulder angle now, held for the GVF's time scale). Uses nothing but the cumulant.
* ``bias``: the run's own learner (true online TD(lambda), same alpha and lambda) on a single
  feature that is always active: the best constant, learned online.
* ``trial_lookup``: the mean realised return in each (object, time-in-trial bin) cell, fitted
  only on returns already complete when the evaluation window starts (falling back to the
  object's mean, then to the overall mean, for cells not seen). It uses task knowledge the
  sensors do not have (which object the trial holds and when the trial began), so it bounds
  what structure in the trials alone can explain.

Adding a baseline is one entry here (plus its tests); configs name them in ``[baselines]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from agents import TrueOnlineTD, realised_return

__all__ = ["BASELINES", "Baseline", "BaselineInput", "evaluation_start"]


@dataclass(frozen=True)
class BaselineInput:
    """What a baseline may use: the stream, the question and where scoring starts."""

    stream: pd.DataFrame
    """The whole stream (validated)."""
    cumulants: np.ndarray
    """The GVF's cumulant at every step."""
    gamma: float
    """The GVF's continuation."""
    alpha: float
    """The run's step size (``bias``)."""
    lam: float
    """The run's trace decay (``bias``)."""
    alpha_per_active: bool
    """Whether the run divides alpha by the active count (``bias``: one active feature)."""
    eval_start: int
    """Index of the first scored state: nothing at or after it may be used for fitting."""
    bin_seconds: float
    """``trial_lookup``: width of the time-in-trial bins."""


@dataclass(frozen=True)
class Baseline:
    """One baseline predictor."""

    name: str
    """Value of the ``representation`` column of its rows."""
    label: str
    """Name in figures."""
    predict: Callable[[BaselineInput], np.ndarray]
    """Inputs -> ``(T,)`` predictions, one per state."""
    n_features: int
    """Features it learns on (0 for a fixed rule)."""


def evaluation_start(returns: np.ndarray, fraction: float) -> int:
    """Index of the first state :func:`agents.mae_last_fraction` scores."""
    known = np.flatnonzero(~np.isnan(returns))
    return int(known[known.size - math.ceil(fraction * known.size)])


def _persistence(data: BaselineInput) -> np.ndarray:
    return data.cumulants / (1.0 - data.gamma)


def _bias(data: BaselineInput) -> np.ndarray:
    learner = TrueOnlineTD(
        1, alpha=data.alpha, lam=data.lam, alpha_per_active=data.alpha_per_active
    )
    indices = np.zeros((len(data.cumulants), 1), dtype=np.int64)
    return learner.run(indices, data.cumulants, data.gamma)


def _trial_time(stream: pd.DataFrame) -> np.ndarray:
    starts = stream.groupby("trial", sort=False)["time"].transform("min")
    return (stream["time"] - starts).to_numpy(np.float64)


def _trial_lookup(data: BaselineInput) -> np.ndarray:
    stream = data.stream
    cells = pd.DataFrame(
        {
            "object": stream["object"].to_numpy(),
            "bin": np.floor(_trial_time(stream) / data.bin_seconds).astype(np.int64),
        }
    )
    # Returns known before scoring starts: computed on the prefix, so none looks past it.
    fit = realised_return(data.cumulants[: data.eval_start], data.gamma)
    known = np.flatnonzero(~np.isnan(fit))
    if known.size == 0:
        raise ValueError("trial_lookup: no return is complete before the evaluation window")
    train = cells.iloc[known].assign(ret=fit[known])
    by_cell = train.groupby(["object", "bin"])["ret"].mean()
    by_object = train.groupby("object")["ret"].mean()
    overall = float(train["ret"].mean())
    index = pd.MultiIndex.from_frame(cells)
    prediction = by_cell.reindex(index).to_numpy(dtype=np.float64, copy=True)
    missing = np.isnan(prediction)
    prediction[missing] = cells["object"][missing].map(by_object).fillna(overall).to_numpy()
    return prediction


BASELINES: dict[str, Baseline] = {
    b.name: b
    for b in (
        Baseline("persistence", "persistence", _persistence, 0),
        Baseline("bias", "bias (TD, one feature)", _bias, 1),
        Baseline("trial_lookup", "trial lookup (object, time)", _trial_lookup, 0),
    )
}
"""Every baseline, by name."""
