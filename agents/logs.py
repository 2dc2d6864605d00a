"""Per-step prediction logs (a DataFrame, on disk as Parquet) and their plot.

A log has one row per state: ``time`` (seconds, or the step index), ``cumulant``,
``prediction`` and ``realised_return`` (NaN where the return is incomplete, see
:mod:`agents.returns`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["LOG_COLUMNS", "plot_predictions", "prediction_log", "read_prediction_log",
           "write_prediction_log"]  # fmt: skip

LOG_COLUMNS: tuple[str, ...] = ("time", "cumulant", "prediction", "realised_return")


def prediction_log(
    predictions: object, cumulants: object, returns: object, time: object = None
) -> pd.DataFrame:
    """Build the per-step log.

    Args:
        predictions: ``(T,)`` predictions.
        cumulants: ``(T,)`` cumulants (``cumulants[t]`` arrives on entering state ``t``).
        returns: ``(T,)`` realised returns.
        time: ``(T,)`` times in seconds; None uses the step index.

    Returns:
        A DataFrame with the columns :data:`LOG_COLUMNS`.
    """
    cols = {"cumulant": cumulants, "prediction": predictions, "realised_return": returns}
    arrays = {k: np.asarray(v, dtype=np.float64) for k, v in cols.items()}
    n = arrays["prediction"].shape[0] if arrays["prediction"].ndim == 1 else -1
    for name, arr in arrays.items():
        if arr.ndim != 1 or arr.shape[0] != n:
            raise ValueError(f"{name} must be 1-D with one value per prediction, got {arr.shape}")
    t = np.arange(n, dtype=np.float64) if time is None else np.asarray(time, dtype=np.float64)
    if t.shape != (n,):
        raise ValueError(f"time must have shape ({n},), got {t.shape}")
    return pd.DataFrame({"time": t, **arrays})


def _check_log(log: pd.DataFrame) -> None:
    if not isinstance(log, pd.DataFrame):
        raise TypeError(f"log must be a pandas DataFrame, got {type(log).__name__}")
    missing = [c for c in LOG_COLUMNS if c not in log.columns]
    if missing:
        raise ValueError(f"log is missing the column(s) {missing}; needs {list(LOG_COLUMNS)}")


def write_prediction_log(log: pd.DataFrame, path: str | os.PathLike[str]) -> Path:
    """Write a log to Parquet atomically (a temporary file renamed into place)."""
    _check_log(log)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        log.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def read_prediction_log(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read a log written by :func:`write_prediction_log`, checking its columns."""
    log = pd.read_parquet(path)
    _check_log(log)
    return log


def plot_predictions(log: pd.DataFrame, ax: Any = None, seconds: float | None = 30.0) -> Any:
    """Plot predicted against realised return over time.

    Args:
        log: A prediction log (:func:`prediction_log`).
        ax: A matplotlib Axes to draw on; None makes a new figure.
        seconds: Show only the last ``seconds`` of the log's complete returns (None: all).

    Returns:
        The Axes.
    """
    _check_log(log)
    if seconds is not None and not seconds > 0:
        raise ValueError(f"seconds must be > 0, got {seconds}")
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 3), layout="constrained")  # keeps the labels inside
    shown = log[np.isfinite(log["realised_return"].to_numpy(np.float64))]
    if shown.empty:
        shown = log
    if seconds is not None and len(shown):
        end = shown["time"].iloc[-1]
        shown = shown[shown["time"] >= end - seconds]
    ax.plot(shown["time"], shown["realised_return"], color="k", lw=1.5, label="realised return")
    ax.plot(shown["time"], shown["prediction"], color="C1", lw=1.5, label="prediction")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("return")
    ax.legend(loc="best", fontsize="small")
    return ax
