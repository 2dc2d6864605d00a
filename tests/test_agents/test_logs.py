"""Prediction logs: DataFrame, Parquet round trip, plot."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from agents import (
    LOG_COLUMNS,
    plot_predictions,
    prediction_log,
    read_prediction_log,
    realised_return,
    write_prediction_log,
)


def _log(n=3000):
    c = np.sin(np.arange(n) / 30.0)
    r = realised_return(c, 0.9)
    return prediction_log(np.nan_to_num(r) * 0.9, c, r, time=np.arange(n) * 0.03)


def test_log_columns_and_parquet_round_trip(tmp_path):
    log = _log()
    assert tuple(log.columns) == LOG_COLUMNS
    path = write_prediction_log(log, tmp_path / "runs" / "log.parquet")
    back = read_prediction_log(path)
    np.testing.assert_array_equal(back.to_numpy(), log.to_numpy())
    assert [p.name for p in path.parent.iterdir()] == ["log.parquet"]


def test_log_lengths_must_agree():
    with pytest.raises(ValueError, match="cumulant"):
        prediction_log(np.zeros(3), np.zeros(4), np.zeros(3))
    with pytest.raises(ValueError, match="time"):
        prediction_log(np.zeros(3), np.zeros(3), np.zeros(3), time=np.zeros(2))


def test_plot_shows_the_last_seconds_of_complete_returns():
    log = _log()
    ax = plot_predictions(log, seconds=30)
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert set(lines) == {"realised return", "prediction"}
    t = lines["prediction"].get_xdata()
    last_complete = log["time"][np.isfinite(log["realised_return"])].iloc[-1]
    assert t[-1] == pytest.approx(last_complete) and t[-1] - t[0] <= 30.0 + 1e-9
    with pytest.raises(ValueError, match="realised_return"):
        plot_predictions(log.drop(columns="realised_return"))
