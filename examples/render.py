"""Rendering: a sorting trial to a GIF, on a machine with or without a display.

``render_trials`` uses MuJoCo's EGL backend when no ``MUJOCO_GL`` is set, so this works
headless (see docs/guide/rendering.md). ``bento-gym render --out trial.gif`` does the same
from the shell.

    python examples/render.py --trials 1 --out results/examples/trial.gif
"""

from __future__ import annotations

import argparse

from bento_gym.rendering import render_trials


def main(argv: list[str] | None = None) -> None:
    """Render ``--trials`` trials of the scripted operator to ``--out``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=1, help="sorting trials (default 1)")
    parser.add_argument("--out", default="results/examples/trial.gif", help=".gif or .mp4")
    parser.add_argument("--fps", type=int, default=10, help="frames per second (divides 30)")
    parser.add_argument("--size", type=int, nargs=2, default=(400, 300), help="width height")
    args = parser.parse_args(argv)
    width, height = args.size
    path = render_trials(args.out, trials=args.trials, fps=args.fps, width=width, height=height)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
