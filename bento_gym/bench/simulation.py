"""Simulation speed of the sorting session, and the share of its time spent outside ``mj_step``.

Whole sessions are simulated by :func:`bento_gym.recording.record_stream` (MuJoCo physics,
sensors, scripted operator, the stream DataFrame); the speed is simulated seconds per wall-clock
second, the median over a few repeats. In the same runs every ``mj_step`` call of the env is
timed (the env module's ``mujoco`` is swapped for a proxy that times ``mj_step`` and passes
everything else through), so the time outside the physics is measured on the stream's own
states, in the same run as the total: a ratio that a loaded or slower machine changes little.
The proxy's own cost (a Python call and two clock reads per control step) counts as outside.
The raw ``mj_step`` rate of the model at rest is reported beside it.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from types import ModuleType
from typing import Any

__all__ = ["OUTSIDE_TARGET", "TARGET_X", "report", "run"]

TARGET_X = 100.0  # DESIGN.md: a stream simulates >= 100x faster than real time per core
OUTSIDE_TARGET = 0.15  # issue 17: at most 15% of a stream's time is spent outside mj_step


class _TimedMujoco:
    """Stands in for the ``mujoco`` module: ``mj_step`` is timed, the rest passed through."""

    def __init__(self, mujoco: ModuleType) -> None:
        self._mujoco = mujoco
        self.seconds = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._mujoco, name)

    def mj_step(self, *args: Any, **kwargs: Any) -> None:
        start = time.perf_counter()
        self._mujoco.mj_step(*args, **kwargs)
        self.seconds += time.perf_counter() - start


@contextlib.contextmanager
def _timed_physics() -> Iterator[_TimedMujoco]:
    from bento_gym.envs import sorting

    proxy = _TimedMujoco(sorting.mujoco)
    sorting.mujoco = proxy
    try:
        yield proxy
    finally:
        sorting.mujoco = proxy._mujoco


def _mj_step_rate(n_steps: int) -> float:
    import mujoco

    from bento_gym.envs.sorting import SortingEnv

    env = SortingEnv(n_trials=1)
    env.reset(seed=0)
    start = time.perf_counter()
    mujoco.mj_step(env.model, env.data, nstep=n_steps)
    return n_steps / (time.perf_counter() - start)


def run(quick: bool = False) -> dict:
    """Time ``repeats`` simulated sessions of ``n_trials`` trials (3 x 30, or 2 x 3 quick)."""
    from bento_gym.arm import CONTROL_HZ, FRAME_SKIP
    from bento_gym.recording import record_stream
    from bento_gym.timing import one_core

    n_trials, repeats = (3, 2) if quick else (30, 3)
    runs = []
    with one_core():
        record_stream(0, 1)  # warm-up: model compile, numba cache load
        for seed in range(repeats):
            with _timed_physics() as physics:
                start = time.perf_counter()
                df = record_stream(seed, n_trials)
                wall = time.perf_counter() - start
            simulated = float(df["time"].iloc[-1])
            runs.append(
                {
                    "seed": seed,
                    "simulated_s": simulated,
                    "wall_s": wall,
                    "x": simulated / wall,
                    "mj_step_s": physics.seconds,
                    "outside_share": 1.0 - physics.seconds / wall,
                    "outside_us_per_step": (wall - physics.seconds) / len(df) * 1e6,
                }
            )
        steps_per_s = _mj_step_rate(3000 if quick else 30000)
    speeds = sorted(r["x"] for r in runs)
    outside = sorted(r["outside_share"] for r in runs)
    return {
        "n_trials": n_trials,
        "repeats": repeats,
        "runs": runs,
        "speed_x": speeds[len(speeds) // 2],
        "target_x": TARGET_X,
        "outside_share": outside[len(outside) // 2],
        "outside_target": OUTSIDE_TARGET,
        "substeps": FRAME_SKIP,
        "mj_step_per_s": steps_per_s,
        "physics_only_x": steps_per_s / (CONTROL_HZ * FRAME_SKIP),
    }


def report(result: dict) -> str:
    """The measurement as a short table."""
    lines = [
        f"Simulation speed ({result['repeats']} x {result['n_trials']} trials, one core)",
        f"  {'seed':>4} {'simulated s':>12} {'wall s':>8} {'x real time':>12} {'mj_step s':>10}"
        f" {'outside':>8} {'us/step':>8}",
    ]
    for r in result["runs"]:
        lines.append(
            f"  {r['seed']:>4} {r['simulated_s']:>12.1f} {r['wall_s']:>8.2f} {r['x']:>12.1f}"
            f" {r['mj_step_s']:>10.2f} {r['outside_share']:>8.1%} {r['outside_us_per_step']:>8.1f}"
        )
    met = "met" if result["speed_x"] >= result["target_x"] else "MISSED"
    outside_met = "met" if result["outside_share"] <= result["outside_target"] else "MISSED"
    lines += [
        f"  median {result['speed_x']:.1f}x real time (goal >= {result['target_x']:g}x: {met})",
        f"  median share of the stream's time outside mj_step {result['outside_share']:.1%} "
        f"(goal <= {result['outside_target']:.0%}: {outside_met})",
        f"  physics alone, arm at rest: {result['physics_only_x']:.1f}x "
        f"({result['mj_step_per_s']:.0f} mj_step/s, {result['substeps']} substeps per 30 Hz step)",
    ]
    return "\n".join(lines)
