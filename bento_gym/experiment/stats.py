"""Statistics with the stream as the unit of replication.

Prototype seeds vary far less than streams, so pooling seeds x streams as independent samples
overstates certainty. Every comparison here first averages a configuration's runs within a
stream (over its prototype seeds), then treats the streams as the samples:

* :func:`t_interval`: mean and a t-distribution confidence interval over streams.
* :func:`select` / :func:`loso`: "the best configuration" of a set, chosen on the streams'
  mean error. :func:`loso` chooses it leave-one-stream-out (on the other streams) and scores
  it on the held-out stream, so a comparison of bests is not biased by having picked the
  winner on the numbers it is scored on; the in-sample choice is reported beside it.
* :func:`verdict`: ``holds`` when the whole interval of a paired difference lies on the
  claimed side of zero, ``does not hold`` when it lies on the other side, ``inconclusive``
  when it spans zero (or cannot be computed from a single stream).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats as _scipy_stats

__all__ = ["VERDICTS", "loso", "select", "stream_table", "t_interval", "verdict"]

VERDICTS: tuple[str, ...] = ("holds", "does not hold", "inconclusive")
"""What a paired difference says of a claim."""


def t_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float, float]:
    """Mean and two-sided t-based confidence interval of ``values`` (one per stream).

    Returns:
        ``(mean, low, high)``; ``low`` and ``high`` are NaN for fewer than two values.
    """
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        raise ValueError("t_interval: no values")
    mean = float(x.mean())
    if x.size < 2:
        return mean, math.nan, math.nan
    half = float(_scipy_stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1))
    half /= math.sqrt(x.size)
    return mean, mean - half, mean + half


def verdict(low: float, high: float, expect_negative: bool = True) -> str:
    """The verdict on a claim whose paired difference has the interval ``[low, high]``.

    Args:
        low: Lower end of the interval.
        high: Upper end.
        expect_negative: The claim says the difference is below zero (else above).
    """
    if math.isnan(low) or math.isnan(high):
        return "inconclusive"
    below, above = high < 0, low > 0
    if not (below or above):
        return "inconclusive"
    return "holds" if below == expect_negative else "does not hold"


def stream_table(
    results: pd.DataFrame, config_columns: Sequence[str], metric: str = "mae"
) -> pd.DataFrame:
    """``metric`` per configuration (rows) and stream (columns), averaged over seeds.

    The index is a string naming the configuration by ``config_columns`` (``name=value``
    joined by ``, ``, null fields left out).
    """
    if results.empty:
        raise ValueError("stream_table: no runs")
    names = results[list(config_columns)].apply(
        lambda row: ", ".join(f"{k}={v}" for k, v in row.items() if pd.notna(v)), axis=1
    )
    frame = pd.DataFrame({"config": names, "stream": results["stream"], metric: results[metric]})
    return frame.pivot_table(index="config", columns="stream", values=metric, aggfunc="mean")


def select(table: pd.DataFrame, streams: Sequence | None = None) -> str:
    """The configuration with the lowest mean over ``streams`` (default: every stream).

    Ties go to the configuration that sorts first, so the choice is reproducible.
    """
    sub = table if streams is None else table[list(streams)]
    means = sub.mean(axis=1).sort_index()
    return str(means.idxmin())


def loso(table: pd.DataFrame) -> tuple[pd.Series, pd.Series]:
    """Leave-one-stream-out scores of "the best configuration" of ``table``.

    For each stream, the configuration with the lowest mean over the *other* streams is
    selected and scored on that stream. With a single stream there is nothing to select on,
    and the in-sample choice is used.

    Returns:
        ``(scores, chosen)``: per stream, the held-out score and the configuration selected.
    """
    streams = list(table.columns)
    if len(streams) < 2:
        best = select(table)
        return table.loc[best], pd.Series(best, index=streams)
    chosen = pd.Series(
        [select(table, [s for s in streams if s != held]) for held in streams], index=streams
    )
    scores = pd.Series([table.loc[chosen[s], s] for s in streams], index=streams, dtype=float)
    return scores, chosen
