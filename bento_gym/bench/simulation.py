"""Simulation speed of the sorting session, as a multiple of real time on one core.

Whole trials are simulated the way :func:`bento_gym.recording.record_stream` does (MuJoCo
physics, sensors, scripted operator, the stream DataFrame); the speed is simulated seconds per
wall-clock second, the median over a few repeats. The raw ``mj_step`` rate of the model is
reported beside it, so the Python overhead per control step can be read off.
"""

from __future__ import annotations

import time

__all__ = ["TARGET_X", "report", "run"]

TARGET_X = 100.0  # DESIGN.md: a stream simulates >= 100x faster than real time per core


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
            start = time.perf_counter()
            df = record_stream(seed, n_trials)
            wall = time.perf_counter() - start
            simulated = float(df["time"].iloc[-1])
            runs.append(
                {"seed": seed, "simulated_s": simulated, "wall_s": wall, "x": simulated / wall}
            )
        steps_per_s = _mj_step_rate(3000 if quick else 30000)
    speeds = sorted(r["x"] for r in runs)
    return {
        "n_trials": n_trials,
        "repeats": repeats,
        "runs": runs,
        "speed_x": speeds[len(speeds) // 2],
        "target_x": TARGET_X,
        "substeps": FRAME_SKIP,
        "mj_step_per_s": steps_per_s,
        "physics_only_x": steps_per_s / (CONTROL_HZ * FRAME_SKIP),
    }


def report(result: dict) -> str:
    """The measurement as a short table."""
    lines = [
        f"Simulation speed ({result['repeats']} x {result['n_trials']} trials, one core)",
        f"  {'seed':>4} {'simulated s':>12} {'wall s':>8} {'x real time':>12}",
    ]
    for r in result["runs"]:
        lines.append(
            f"  {r['seed']:>4} {r['simulated_s']:>12.1f} {r['wall_s']:>8.2f} {r['x']:>12.1f}"
        )
    met = "met" if result["speed_x"] >= result["target_x"] else "MISSED"
    lines.append(
        f"  median {result['speed_x']:.1f}x real time (goal >= {result['target_x']:g}x: {met}); "
        f"physics alone {result['physics_only_x']:.1f}x "
        f"({result['mj_step_per_s']:.0f} mj_step/s, {result['substeps']} substeps per 30 Hz step)"
    )
    return "\n".join(lines)
