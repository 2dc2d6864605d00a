"""``bento-gym render``: a GIF or video of the simulated arm doing sorting trials.

``bento-gym render --out trial.gif [--seed 0] [--trials 1] [--fps 10] [--width 400]
[--height 300]``; a ``.mp4`` name writes a video (needs imageio's ffmpeg plugin).
Rendering is headless (``MUJOCO_GL=egl`` is used when no GL backend is set).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from bento_gym.arm import CONTROL_HZ

__all__ = ["configure", "main", "render_trials"]

_SUFFIXES = (".gif", ".mp4")


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("--out", default="trial.gif", help="output .gif or .mp4 (trial.gif)")
    parser.add_argument("--seed", type=int, default=0, help="session and operator seed (0)")
    parser.add_argument("--trials", type=int, default=1, help="trials to render (1)")
    parser.add_argument("--fps", type=int, default=10, help="frames per second, divides 30 (10)")
    parser.add_argument("--width", type=int, default=400, help="pixels (400)")
    parser.add_argument("--height", type=int, default=300, help="pixels (300)")


def render_trials(
    out: str | os.PathLike[str],
    seed: int = 0,
    trials: int = 1,
    fps: int = 10,
    width: int = 400,
    height: int = 300,
) -> Path:
    """Simulate ``trials`` sorting trials with the scripted operator and write them to ``out``.

    Returns:
        The written file's path.

    Raises:
        ValueError: For an unknown suffix or an out-of-range argument.
    """
    path = Path(out)
    if path.suffix.lower() not in _SUFFIXES:
        raise ValueError(f"--out must end in {' or '.join(_SUFFIXES)}, got {path.name!r}")
    if trials < 1:
        raise ValueError(f"--trials must be >= 1, got {trials}")
    if not 1 <= fps <= CONTROL_HZ or CONTROL_HZ % fps:
        raise ValueError(f"--fps must divide {CONTROL_HZ} (1, 2, 3, 5, 6, 10, 15, 30), got {fps}")
    if not (16 <= width <= 1920 and 16 <= height <= 1080):
        raise ValueError(f"--width/--height must be in 16..1920 / 16..1080, got {width}x{height}")
    os.environ.setdefault("MUJOCO_GL", "egl")
    import imageio.v3 as iio

    from bento_gym.envs.sorting import SortingEnv
    from bento_gym.streams import rollout

    env = SortingEnv(n_trials=trials, render_mode="rgb_array", width=width, height=height)
    frames = [
        env.render() for step, _ in enumerate(rollout(env, seed)) if step % (CONTROL_HZ // fps) == 0
    ]
    env.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        iio.imwrite(path, frames, duration=1000 / fps, loop=0)
    else:
        iio.imwrite(path, frames, fps=fps)
    return path


def main(args: argparse.Namespace) -> int:
    """Render and print the file's path."""
    path = render_trials(args.out, args.seed, args.trials, args.fps, args.width, args.height)
    print(f"wrote {path}")
    return 0
