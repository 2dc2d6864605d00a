"""The scripted operator of the sorting task: a policy ``action = operator(obs, info)``.

At the start of every trial it plans, from its own seeded generator, a human-like sequence
of smooth (minimum-jerk) joint motions: wait, reach down to the pick-up spot, close the
gripper on the object, lift the elbow while swinging the shoulder toward the object's bin,
lower, release, and return to the start pose. Timing, speed and via-points vary from trial
to trial, so no two trials are identical.

:func:`make_operator` builds an operator by name: ``"scripted"`` (this one) or ``"human"``
(:class:`bento_gym.human.HumanOperator`, a closed-loop model of a person teleoperating the arm).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bento_gym.arm import CONTROL_HZ, DROP_ELBOW, GRIP_CONTACT, HOME, PICK_ELBOW, goal_to_action
from bento_gym.human import HumanOperator

__all__ = ["OPERATORS", "SortingOperator", "make_operator"]

OPERATORS: tuple[str, ...] = ("scripted", "human")

_SHOULDER, _ELBOW, _WRIST_ROTATION, _WRIST_FLEXION, _GRIPPER = range(5)
_SEED_TAG = 0x0BE7  # keeps the operator's random stream apart from an env seeded alike


class _Track:
    """A joint's goal over time: minimum-jerk moves between knots, holding after the last."""

    def __init__(self, start: float) -> None:
        self.times = [0.0]
        self.values = [float(start)]

    def move(self, begin: float, duration: float, target: float) -> float:
        """Hold until ``begin``, then move to ``target`` in ``duration``; return the end time."""
        begin = max(begin, self.times[-1])
        if begin > self.times[-1]:
            self.times.append(begin)
            self.values.append(self.values[-1])
        self.times.append(begin + duration)
        self.values.append(float(target))
        return begin + duration

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The goal at each of the times ``t``."""
        times, values = np.asarray(self.times), np.asarray(self.values)
        i = np.clip(np.searchsorted(times, t, side="right"), 1, len(times) - 1)
        t0, t1 = times[i - 1], times[i]
        s = np.clip((t - t0) / np.maximum(t1 - t0, 1e-12), 0.0, 1.0)
        blend = s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
        return values[i - 1] + (values[i] - values[i - 1]) * blend


class SortingOperator:
    """Scripted, human-like operator performing the sorting trials of ``BentoArm/Sorting-v0``.

    It reads ``info["trial"]``, ``info["trial_time"]`` and ``info["bin_shoulder"]``; the
    observation is not needed (the paper's operator followed a fixed routine).

    Args:
        seed: Seed of the operator's own generator (its trial-to-trial variability).
    """

    columns: tuple[str, ...] = ()
    """The stream columns this operator adds: none."""

    def __init__(self, seed: int | None = None) -> None:
        self.seed = seed
        self._rng = np.random.default_rng(None if seed is None else [seed, _SEED_TAG])
        self._trial: int | None = None
        self._actions = np.zeros((1, 5), dtype=np.float32)

    def __call__(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The normalised action commanding this step's five goal positions."""
        try:
            trial, trial_time = info["trial"], float(info["trial_time"])
            if trial != self._trial:
                self._plan(float(info["bin_shoulder"]))
                self._trial = trial
        except KeyError as exc:
            raise ValueError(
                f"info has no {exc}: SortingOperator needs the info of BentoArm/Sorting-v0 "
                "('trial', 'trial_time', 'bin_shoulder')"
            ) from None
        step = min(max(round(trial_time * CONTROL_HZ), 0), len(self._actions) - 1)
        return self._actions[step].copy()

    def _plan(self, bin_shoulder: float) -> None:
        u = self._rng.uniform
        sh, el, rot = _Track(HOME[_SHOULDER]), _Track(HOME[_ELBOW]), _Track(HOME[_WRIST_ROTATION])
        # The flexion track is the hand's tilt from level; the goal adds -elbow (see __call__).
        flex = _Track(HOME[_WRIST_FLEXION] + HOME[_ELBOW])
        grip = _Track(HOME[_GRIPPER])

        t = u(0.8, 1.5)  # reaction time at the start pose
        t = el.move(t, u(1.6, 2.1), PICK_ELBOW)
        flex.move(t - 0.6, 0.5, 0.0)  # level the hand exactly before the pads reach the object
        t = grip.move(t + u(0.2, 0.4), u(0.5, 0.8), GRIP_CONTACT - u(0.08, 0.12))
        lift = t + u(0.25, 0.45)
        carried = el.move(lift, u(0.9, 1.3), -0.25 + u(-0.05, 0.05))
        swing = lift + u(0.2, 0.5)
        arrive = sh.move(
            swing, u(1.6, 2.2) * (0.6 + 0.4 * abs(bin_shoulder - HOME[0])), bin_shoulder
        )
        # Via-points: the elbow drifts while carrying, the wrist turns and tilts a little and back.
        el.move(max(carried, arrive - 0.8), 0.6, el.values[-1] + u(-0.06, 0.04))
        mid = 0.5 * (swing + arrive)
        rot.move(swing, mid - swing, u(-0.3, 0.3))
        rot.move(mid, arrive - mid, 0.0)
        flex.move(swing, mid - swing, u(-0.12, 0.12))
        flex.move(mid, arrive - mid, 0.0)
        t = el.move(arrive + u(0.1, 0.3), u(0.8, 1.1), DROP_ELBOW + u(-0.03, 0.03))
        t = grip.move(t + u(0.1, 0.3), u(0.4, 0.6), HOME[_GRIPPER])
        back = t + u(0.5, 0.9)
        sh.move(back, u(2.0, 2.6), HOME[_SHOULDER])
        el.move(back, u(1.0, 1.4), HOME[_ELBOW])
        flex.move(back, 1.0, HOME[_WRIST_FLEXION] + HOME[_ELBOW])

        # The whole trial on the 30 Hz control grid, holding the last pose afterwards.
        end = max(track.times[-1] for track in (sh, el, rot, flex, grip))
        t = np.arange(round(end * CONTROL_HZ) + 2) / CONTROL_HZ
        elbow = el.sample(t)
        # The wrist flexion keeps the hand level against the elbow, plus the planned tilt.
        goals = [sh.sample(t), elbow, rot.sample(t), flex.sample(t) - elbow, grip.sample(t)]
        self._actions = goal_to_action(np.stack(goals, axis=1))


def make_operator(
    operator: str, seed: int | None, mode: str | None = None
) -> SortingOperator | HumanOperator:
    """The operator named ``operator`` (``"scripted"`` or ``"human"``), seeded by ``seed``.

    Args:
        operator: ``"scripted"`` (:class:`SortingOperator`) or ``"human"``
            (:class:`bento_gym.human.HumanOperator`).
        seed: The operator's seed.
        mode: The human operator's control mode (``"sequential"``, the default, or
            ``"joystick"``); ``None`` for the scripted one.

    Raises:
        ValueError: An unknown operator or mode, or a mode for the scripted operator.
    """
    if operator == "scripted":
        if mode is not None:
            raise ValueError(f"mode applies to operator 'human' only, got mode={mode!r}")
        return SortingOperator(seed=seed)
    if operator == "human":
        return HumanOperator(seed, mode="sequential" if mode is None else mode)
    raise ValueError(f"operator must be one of {', '.join(OPERATORS)}, got {operator!r}")
