"""The online loop, then an evaluation: a GVF learns while the arm sorts, then is scored.

The scripted operator performs sorting trials on the simulated arm; selective Kanerva coding
turns each 12-D observation into sparse features; true online TD(lambda) learns to predict
the shoulder angle about 10 steps (0.3 s) ahead. At the end the realised return is computed
offline, the paper's MAE over the last 10% is printed, and the predictions are plotted
against the realised return.

    python examples/online_loop.py --trials 3 --out results/examples

``--trials`` sets the budget (each trial is about 11 s, 330 steps, of simulated time).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import bento_gym  # registers BentoArm/Sorting-v0 and BentoArm/Replay-v0
from agents import (
    TrueOnlineTD,
    mae_last_fraction,
    plot_predictions,
    prediction_log,
    realised_return,
)
from bento_gym.arm import CONTROL_HZ
from representations import SelectiveKanervaCoding

CUMULANT = "shoulder_position"
GAMMA = 0.9


def learn_online(
    env: gym.Env, learner: TrueOnlineTD, seed: int = 0, policy: Callable | None = None
) -> tuple[np.ndarray, ...]:
    """Run one episode of ``env``, learning at every step.

    Args:
        env: An env whose observation is a coder's sparse features (indices, or a dict of
            ``indices`` and ``values`` for real-valued features) and whose
            ``info["signals"]`` holds the cumulant.
        learner: The learner, sized to the coder's features.
        seed: Seed of the env and the operator.
        policy: ``action = policy(observation, info)``; None is the scripted operator.

    Returns:
        ``(predictions, cumulants)``, one entry per state.
    """
    operator = policy or bento_gym.SortingOperator(seed=seed)
    features, info = env.reset(seed=seed)
    predictions = [learner.start(*_split(features))]
    cumulants = [info["signals"][CUMULANT]]
    done = False
    while not done:
        features, _, terminated, truncated, info = env.step(operator(features, info))
        cumulants.append(info["signals"][CUMULANT])
        predictions.append(learner.step(cumulants[-1], GAMMA, *_split(features)))
        done = terminated or truncated
    return np.array(predictions), np.array(cumulants)


def _split(features: object) -> tuple[object, object]:
    """``(indices, values)`` of a binary coding (indices) or a real-valued one (a dict)."""
    if isinstance(features, dict):
        return features["indices"], features["values"]
    return features, None


def main(argv: list[str] | None = None) -> float:
    """Learn online for ``--trials`` trials; print the MAE and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=3, help="sorting trials (default 3)")
    parser.add_argument("--out", default="results/examples", help="directory of the figure")
    args = parser.parse_args(argv)

    env = gym.make("BentoArm/Sorting-v0", sensors="12d", n_trials=args.trials)
    env = SelectiveKanervaCoding(env, n_prototypes=8000, eta=0.025, seed=0)
    learner = TrueOnlineTD(env.coder.n_features, alpha=0.001, lam=0.99)
    predictions, cumulants = learn_online(env, learner)

    returns = realised_return(cumulants, GAMMA)  # NaN where the future is not yet seen
    mae = mae_last_fraction(predictions, returns, 0.1)
    print(f"{len(predictions)} steps; MAE over the last 10%: {mae:.3f} rad")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seconds = np.arange(len(cumulants)) / CONTROL_HZ
    log = prediction_log(predictions, cumulants, returns, time=seconds)
    ax = plot_predictions(log, seconds=30.0)
    ax.set_title(f"12-D SKC, K = 8000: predicted vs realised return (MAE {mae:.3f} rad)")
    path = Path(args.out) / "online_loop.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    ax.figure.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(ax.figure)
    print(f"wrote {path}")
    return mae


if __name__ == "__main__":
    main()
