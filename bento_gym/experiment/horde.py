"""A run that learns many GVFs at once: one :class:`agents.Horde` on one coder's features.

A :class:`~bento_gym.experiment.grid.RunSpec` with ``gvfs`` (from ``[[gvf]]`` / ``[horde]``,
see :mod:`bento_gym.experiment.gvfs`) is run by :func:`run_horde` instead of the one-learner
path of :func:`~bento_gym.experiment.tasks.run_task`: the stream is encoded once, and the
whole Horde learns it in one compiled call (GVFs sharing alpha, gamma and lambda share a
dutch trace). Each GVF is scored exactly as a one-GVF run is (the same MAE over the last
``eval_fraction``, the same ``mae_normalised``), so its row equals that of a one-GVF run of
the same question to the Horde's precision (1e-12, see :class:`agents.Horde`).

The result has one row per GVF (the run's columns, then ``gvf``, the GVF's question, its
error and divergence), one end-of-stream trace for all (a ``gvf`` and a ``gamma`` column;
the last ``trace_seconds`` in which every GVF's return is complete, so that time scales can be
overlaid: the longest sets the end), and the whole per-step log of the GVFs with
``log = true`` only (of all, with ``[run].log_predictions``). The timing columns are those
of the whole Horde's online step, the same on every row of the run.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pandas as pd

from agents import GVF, Horde, realised_return
from bento_gym.experiment.coders import features_touched, mean_active
from bento_gym.experiment.grid import RunSpec
from bento_gym.experiment.gvfs import GVFEntry
from bento_gym.experiment.tasks import _bounds, _score, _time_online

__all__ = ["make_horde", "run_horde"]


def make_horde(gvfs: tuple[GVFEntry, ...], n_features: int) -> Horde:
    """A fresh Horde asking ``gvfs`` over ``n_features`` features.

    Args:
        gvfs: The questions (names unique, see :func:`~bento_gym.experiment.gvfs.expand_horde`).
        n_features: Length of the coder's feature vector.

    Returns:
        The Horde, one GVF per entry, in order.
    """
    return Horde(
        [
            GVF(
                e.cumulant,
                gamma=e.gamma,
                lam=e.lam,
                alpha=e.alpha,
                n_features=n_features,
                alpha_per_active=e.alpha_per_active,
                name=e.name,
            )
            for e in gvfs
        ]
    )


def run_horde(spec: RunSpec, df: pd.DataFrame, wall: float) -> dict[str, Any]:
    """Learn a Horde run's GVFs on one stream and score each.

    Args:
        spec: A run with ``gvfs``.
        df: The stream.
        wall: :func:`time.perf_counter` when the run started.

    Returns:
        ``{"rows": [dict, ...], "trace": DataFrame, "log": DataFrame | None}``: one results
        row per GVF, in ``spec.gvfs`` order, the traces of every GVF, and the logs of those
        with ``log = true`` (None when none has).
    """
    x = np.ascontiguousarray(df[list(spec.signals)].to_numpy(np.float64))
    names = sorted({e.cumulant for e in spec.gvfs})
    signals = {n: np.ascontiguousarray(df[n].to_numpy(np.float64)) for n in names}
    low, high = _bounds(spec, df, x)
    coder = spec.entry.build(low, high, spec.coder_params)
    indices, values = coder.features_batch(x)
    horde = make_horde(spec.gvfs, coder.n_features)
    predictions = horde.run(indices, signals, values)
    timing = _time_online(
        spec,
        coder,
        x,
        make_horde(spec.gvfs, coder.n_features),
        lambda t: ({n: signals[n][t] for n in names},),
    )
    run = spec.fields() | {
        "gvf": "",
        "n_gvfs": len(spec.gvfs),
        "baseline": False,
        "n_features": int(coder.n_features),
        "active_features": mean_active(spec.entry, indices),
        "features_touched": features_touched(spec.entry, indices),
        "clipped_fraction": float(np.mean((x < low) | (x > high))),
    }
    rows, scored = [], []
    for k, (entry, at) in enumerate(zip(spec.gvfs, horde.diverged_at, strict=True)):
        cumulants = signals[entry.cumulant]
        returns = realised_return(cumulants, entry.gamma)
        metrics, _, log = _score(spec, df, predictions[:, k], cumulants, returns)
        rows.append(
            run
            | {
                "gvf": entry.name,
                "cumulant": entry.cumulant,
                "gamma": entry.gamma,
                "lambda": entry.lam,
                "alpha": entry.alpha,
                "alpha_per_active": entry.alpha_per_active,
                **metrics,
                "diverged": bool(at >= 0),
                "diverged_at": int(at) if at >= 0 else None,
                **timing,
            }
        )
        scored.append(log.assign(gvf=entry.name, gamma=entry.gamma))
    every = spec.options.log_predictions
    logs = [log for entry, log in zip(spec.gvfs, scored, strict=True) if every or entry.log]
    wall_s = time.perf_counter() - wall
    for row in rows:
        row["wall_s"] = wall_s
    return {
        "rows": rows,
        "trace": _common_trace(scored, spec.options.trace_seconds),
        "log": pd.concat(logs, ignore_index=True).drop(columns="gamma") if logs else None,
    }


def _common_trace(logs: list[pd.DataFrame], seconds: float) -> pd.DataFrame:
    """The last ``seconds`` of the logs in which every one's realised return is complete."""
    ends = []
    for log in logs:
        complete = log["time"][np.isfinite(log["realised_return"])]
        ends.append(complete.iloc[-1] if len(complete) else log["time"].iloc[0])
    end = min(ends)
    window = [log[(log["time"] >= end - seconds) & (log["time"] <= end)] for log in logs]
    return pd.concat(window, ignore_index=True)
