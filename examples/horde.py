"""A Horde: several GVFs, several signals at several time scales, learned on one feature vector.

Each GVF is a question (a cumulant signal and a gamma); the Horde steps all of them in one
compiled call per step, GVFs that agree on alpha, lambda and gamma sharing one dutch trace.
At the end each GVF is scored against its own realised return.

    python examples/horde.py --trials 3
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import bento_gym
from agents import Horde, mae_last_fraction, realised_return
from representations import SelectiveKanervaCoding

SIGNALS = ("shoulder_position", "elbow_position", "gripper_position")
GAMMAS = (0.5, 0.8, 0.9)  # about 2, 5 and 10 steps ahead


def main(argv: list[str] | None = None) -> dict[str, float]:
    """Learn ``len(SIGNALS) x len(GAMMAS)`` GVFs online; print each one's MAE."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=3, help="sorting trials (default 3)")
    args = parser.parse_args(argv)

    env = gym.make("BentoArm/Sorting-v0", sensors="12d", n_trials=args.trials)
    env = SelectiveKanervaCoding(env, n_prototypes=8000, eta=0.025, seed=0)
    horde = Horde.for_signals(
        SIGNALS, gammas=GAMMAS, lam=0.99, alpha=0.001, n_features=env.coder.n_features
    )
    print(f"{len(horde.gvfs)} GVFs sharing {horde.n_traces} dutch traces")

    operator = bento_gym.SortingOperator(seed=0)
    features, info = env.reset(seed=0)
    predictions = [horde.start(features)]
    signals = [info["signals"]]
    done = False
    while not done:
        features, _, terminated, truncated, info = env.step(operator(features, info))
        predictions.append(horde.step(info["signals"], features))
        signals.append(info["signals"])
        done = terminated or truncated

    predictions = np.array(predictions)  # (T, n_gvfs)
    maes = {}
    for k, gvf in enumerate(horde.gvfs):
        cumulants = np.array([s[gvf.cumulant] for s in signals])
        returns = realised_return(cumulants, gvf.gamma)
        maes[gvf.name] = mae_last_fraction(predictions[:, k], returns, 0.1)
        print(f"{gvf.name:24s} MAE over the last 10%: {maes[gvf.name]:.3f} rad")
    return maes


if __name__ == "__main__":
    main()
