"""``BentoArm/Replay-v0``: a recorded stream (simulated, or a real arm's log) as an environment.

The env steps through the stream's rows; the action is accepted and ignored (the recording
already fixed what the arm did), so a learner sees the same observations and ``info`` as on
``BentoArm/Sorting-v0``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import pandas as pd
from gymnasium import spaces
from gymnasium.utils import EzPickle

from bento_gym.signals import JOINTS, SIGNALS, resolve_sensors, signal_bounds
from bento_gym.streams import read_stream, select_signals
from bento_gym.units import warn_out_of_bounds

__all__ = ["ReplayEnv"]


class ReplayEnv(gym.Env, EzPickle):
    """Replays a stream in the Parquet schema of :mod:`bento_gym.streams`, one row per step.

    One episode is the whole stream: ``reset`` returns row 0, each ``step`` the next row, and
    the step onto the last row is truncated.

    ===========  =======================  ================================================
    space        shape, dtype             content
    ===========  =======================  ================================================
    action       (5,) float32 in [-1, 1]  as in ``BentoArm/Sorting-v0``; ignored
    observation  (len(sensors),) float64  the chosen signals, clipped to
                                          :data:`bento_gym.signals.SIGNAL_BOUNDS`
    ===========  =======================  ================================================

    ``info``: ``signals`` (dict of the stream's signals by name: all 25 for a simulated stream,
    those it has for a log), ``time``, ``trial``, ``object``, ``phase`` of the row.

    A stream needs only the observed signals (a missing one is an error naming it); a signal
    that falls mostly outside its physical bounds gets a warning suggesting its likely unit
    (see :func:`bento_gym.units.warn_out_of_bounds`).

    Args:
        stream: A Parquet file's path or a DataFrame (validated; errors name column and row).
        sensors: ``"2d"``, ``"8d"``, ``"12d"``, ``"all"`` or a sequence of signal names.
        render_mode: Must be ``None`` (a recording has nothing to render).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "render_fps": 30}

    def __init__(
        self,
        stream: str | os.PathLike[str] | pd.DataFrame,
        sensors: str | Sequence[str] = "all",
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode must be None for a replay, got {render_mode!r}")
        EzPickle.__init__(self, stream, sensors, render_mode)
        self.sensors = resolve_sensors(sensors)
        df = read_stream(stream)
        select_signals(df.columns, self.sensors)  # names a missing observed signal
        if len(df) < 2:
            raise ValueError(f"stream must have at least 2 rows to replay, got {len(df)}")
        self._names = [s for s in SIGNALS if s in df.columns]
        warn_out_of_bounds(df, self._names, "stream")
        self._signals = df[self._names].to_numpy(dtype=np.float64)
        low, high = signal_bounds(self.sensors)
        select = [self._names.index(s) for s in self.sensors]
        self._obs = np.clip(self._signals[:, select], low, high)
        self._time = df["time"].to_numpy()
        self._trial = df["trial"].to_numpy()
        self._object = df["object"].to_numpy()
        self._phase = df["phase"].to_numpy()
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(len(JOINTS),), dtype=np.float32)
        self.render_mode = render_mode
        self._row = 0

    def _info(self) -> dict[str, Any]:
        row = self._row
        return {
            "signals": dict(zip(self._names, self._signals[row].tolist(), strict=True)),
            "time": float(self._time[row]),
            "trial": int(self._trial[row]),
            "object": str(self._object[row]),
            "phase": str(self._phase[row]),
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Go back to the stream's first row."""
        super().reset(seed=seed)
        self._row = 0
        return self._obs[0].copy(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move to the next row (the action is ignored)."""
        if self._row >= len(self._obs) - 1:
            raise RuntimeError("the stream has ended: call reset() first")
        self._row += 1
        truncated = self._row == len(self._obs) - 1
        return self._obs[self._row].copy(), 0.0, False, truncated, self._info()
