"""Replaying a stream: record a session to Parquet, then learn on it with BentoArm/Replay-v0.

A real arm's log in the same schema (see docs/formats.md, and ``bento-gym import`` for other
layouts) replays the same way. The action is ignored: the recording already fixed what the
arm did, so the loop sends a constant one.

    python examples/replay_stream.py --trials 3 --out results/examples
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
from online_loop import GAMMA, learn_online

import bento_gym
from agents import TrueOnlineTD, mae_last_fraction, realised_return
from bento_gym.streams import write_stream
from representations import TileCoding


def main(argv: list[str] | None = None) -> float:
    """Record ``--trials`` trials to ``--out``/stream.parquet, replay them, print the MAE."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=3, help="sorting trials (default 3)")
    parser.add_argument("--out", default="results/examples", help="directory of the stream")
    args = parser.parse_args(argv)

    path = write_stream(
        bento_gym.record_stream(seed=0, n_trials=args.trials), Path(args.out) / "stream.parquet"
    )
    print(f"recorded {path}")
    env = gym.make("BentoArm/Replay-v0", stream=str(path), sensors="12d")
    env = TileCoding(env, tiles=4, tilings=16, memory=65536)
    learner = TrueOnlineTD(env.coder.n_features, alpha=0.001, lam=0.99)
    still = np.zeros(env.action_space.shape, env.action_space.dtype)
    predictions, cumulants = learn_online(env, learner, policy=lambda obs, info: still)
    mae = mae_last_fraction(predictions, realised_return(cumulants, GAMMA), 0.1)
    print(f"replayed {len(predictions)} steps; MAE over the last 10%: {mae:.3f} rad")
    return mae


if __name__ == "__main__":
    main()
