"""``bento-gym render``: a GIF or video of the simulated arm doing sorting trials.

``bento-gym render --out trial.gif [--seed 0] [--trials 1] [--fps 10] [--width 400]
[--height 300] [--operator scripted|human] [--mode sequential|joystick]``; a ``.mp4`` name
writes a video (needs imageio's ffmpeg plugin).
Rendering is headless (``MUJOCO_GL=egl`` is used when no GL backend is set).
"""

from __future__ import annotations

import argparse

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("--out", default="trial.gif", help="output .gif or .mp4 (trial.gif)")
    parser.add_argument("--seed", type=int, default=0, help="session and operator seed (0)")
    parser.add_argument("--trials", type=int, default=1, help="trials to render (1)")
    parser.add_argument("--fps", type=int, default=10, help="frames per second, divides 30 (10)")
    parser.add_argument("--width", type=int, default=400, help="pixels (400)")
    parser.add_argument("--height", type=int, default=300, help="pixels (300)")
    parser.add_argument("--operator", default="scripted", help="scripted or human (scripted)")
    parser.add_argument("--mode", default=None, help="human: sequential or joystick (sequential)")


def main(args: argparse.Namespace) -> int:
    """Render and print the file's path."""
    from bento_gym.rendering import render_trials

    path = render_trials(
        args.out,
        args.seed,
        args.trials,
        args.fps,
        args.width,
        args.height,
        operator=args.operator,
        mode=args.mode,
    )
    print(f"wrote {path}")
    return 0
