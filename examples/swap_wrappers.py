"""Swapping wrappers: the same env, loop and learner under each of the four coders.

Every wrapper takes its bounds from the env's Box observation space, so changing the
representation is one line. ``RealValuedSelectiveKanervaCoding`` observes ``(indices,
values)``; the loop passes both to the learner.

    python examples/swap_wrappers.py --trials 3
"""

from __future__ import annotations

import argparse

import gymnasium as gym
from online_loop import GAMMA, learn_online

from agents import TrueOnlineTD, mae_last_fraction, realised_return
from representations import (
    KanervaCoding,
    RealValuedSelectiveKanervaCoding,
    SelectiveKanervaCoding,
    TileCoding,
)

WRAPPERS = {
    "tile coding, 8 tiles x 8 tilings": lambda env: TileCoding(
        env, tiles=8, tilings=8, memory=65536
    ),
    "Kanerva coding, K = 2000": lambda env: KanervaCoding(
        env, n_prototypes=2000, radius=0.5, seed=0
    ),
    "selective Kanerva coding, K = 2000": lambda env: SelectiveKanervaCoding(
        env, n_prototypes=2000, eta=0.025, seed=0
    ),
    "real-valued SKC, K = 2000": lambda env: RealValuedSelectiveKanervaCoding(
        env, n_prototypes=2000, eta=0.025, seed=0
    ),
}


def main(argv: list[str] | None = None) -> dict[str, float]:
    """Learn with each wrapper for ``--trials`` trials and print each MAE."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=3, help="sorting trials (default 3)")
    args = parser.parse_args(argv)

    maes = {}
    for name, wrap in WRAPPERS.items():
        env = wrap(gym.make("BentoArm/Sorting-v0", sensors="8d", n_trials=args.trials))
        learner = TrueOnlineTD(env.coder.n_features, alpha=0.001, lam=0.99)
        predictions, cumulants = learn_online(env, learner)
        maes[name] = mae_last_fraction(predictions, realised_return(cumulants, GAMMA), 0.1)
        print(f"{name:36s} {env.coder.n_features:6d} features  MAE {maes[name]:.3f} rad")
    return maes


if __name__ == "__main__":
    main()
