"""The human-like operator: a model of a person teleoperating the Bento Arm through a trial.

Unlike the scripted :class:`bento_gym.SortingOperator`, it closes the loop: it reads the joint
positions in ``info["signals"]`` and moves one group of joints at a time with a velocity
command (the integral of the command is the servos' goal, as with brachIOplexus' velocity
control), aims each move with a speed-dependent error, corrects the error with further
sub-movements, pauses, sometimes closes the gripper too early and retries, and slows down over a
session. Nothing levels the hand for it: the wrist flexion is one more joint to drive.

Control modes (``mode``):

* ``"sequential"``: conventional myoelectric control. One joint at a time; a switch signal
  (a co-contraction) steps the active joint through the ``joints`` list in order, wrapping
  around, each switch taking ``switch_delay`` seconds.
* ``"joystick"``: a two-axis joystick drives two joints at once (consecutive pairs of the
  ``joints`` list); a button steps through the pairs.

Every parameter below is a named constant saying where its number came from: [LIT] a published
figure (cited), [EST] an estimate (a placeholder until measured on people using the arm).
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any

import numpy as np

from bento_gym.arm import CONTROL_HZ, DROP_ELBOW, GRIP_CONTACT, HOME, PICK_ELBOW, goal_to_action
from bento_gym.signals import JOINT_RANGES, JOINTS

__all__ = ["DEFAULT_JOINTS", "MODES", "TRIAL_TIMEOUT", "VERSION", "HumanOperator"]

# Bumped whenever the model changes what a stream holds (the stream cache's key, with the arm's).
VERSION: str = "human-3"

MODES: tuple[str, ...] = ("joystick", "sequential")
# The joints the sorting task needs, in brachIOplexus' default order (wrist rotation left out of
# the switching list, as a user would for this task).
DEFAULT_JOINTS: tuple[str, ...] = ("shoulder", "elbow", "wrist_flexion", "gripper")
_SH, _EL, _FLEX, _GRIP = (JOINTS.index(j) for j in DEFAULT_JOINTS)
_WINDUP = 0.15  # rad of goal ahead of a joint that no longer follows it [EST]
_AWAY = 0.08  # rad: the env's home tolerance; farther, a new trial starts by going home
_SEED_TAG = 0x4A11  # keeps the operator's random stream apart from an env seeded alike
_DT = 1.0 / CONTROL_HZ

# -- timing -----------------------------------------------------------------------------------
# Simple visual reaction time, median ~0.25 s [LIT: Luce 1986, "Response Times", ch. 2]; the
# object appearing also asks for a choice of bin, so longer (Hick's law) [EST].
REACTION_MEDIAN = 0.45  # s, from the object appearing to the first command [EST]
REACTION_SPREAD = 0.3  # sigma of log reaction time [EST]
# Visual feedback latency before a corrective sub-movement: 190-260 ms [LIT: Keele & Posner
# 1968, J. Exp. Psychol. 77(1)], plus watching the arm settle [EST].
CORRECTION_LATENCY = (0.2, 0.4)  # s, uniform [EST]
# Time to change the active joint: a co-contraction (sequential) or a button press (joystick);
# switching is a large share of myoelectric task time [LIT: Edwards et al. 2016, Prosthet.
# Orthot. Int. 40(5), adaptive switching]; the values are [EST].
SWITCH_DELAY = {"sequential": 0.3, "joystick": 0.2}  # s
# Fitts' law for rate-controlled (velocity) joysticks, MT = a + b log2(2A / W): it holds for
# rate control with a larger slope than for pointing [LIT: Jagacinski & Flach 2003, "Control
# Theory for Humans", ch. 3]; a and b here are [EST].
FITTS_A = 0.2  # s
FITTS_B = 0.2  # s per bit
PEAK_SPEED = 1.5  # rad/s, the fastest goal speed an operator commands (servo setting) [EST]
# Speed varies: one factor per trial, another per sub-movement (log-normal sigmas) [EST].
TRIAL_SPEED_SPREAD = 0.2
MOVE_SPEED_SPREAD = 0.15
# Fatigue: movements slow by this fraction per trial, +20% after 90 trials [EST].
FATIGUE_PER_TRIAL = 0.0022
# Pauses (looking, deciding) before a move: probability and uniform duration [EST].
PAUSE_PROBABILITY = 0.12
PAUSE_SECONDS = (0.4, 3.0)

# A sequential-mode trial takes 20-40 s (its switching alone ~7 s), so a session of the human
# operator gives a trial 60 s before the env ends it as failed [EST].
TRIAL_TIMEOUT = 60.0  # s

# -- accuracy ---------------------------------------------------------------------------------
# Endpoint error grows with the movement's amplitude [LIT: Schmidt et al. 1979, Psychol. Rev.
# 86(5), "Schmidt's law"]; the fraction is [EST]. Free moves overshoot a little, moves toward
# something to touch (the object, a bin) undershoot [EST].
AIM_SPREAD = 0.08  # sd of the endpoint, fraction of the amplitude
OVERSHOOT = 0.06  # mean extra amplitude of a free move
UNDERSHOOT = 0.08  # mean shortfall of a careful move
TOLERANCE = 0.05  # rad: error accepted where it matters (below the env's 0.08 rad home tolerance)
PICK_TOLERANCE = 0.02  # rad: the pads must be around the object, the hand level [EST]
# Before the descent a person lines the open hand up over the object by eye, more precisely than
# any free move. The fixed pad clears the object by ~4 mm: a level descent misses the object from
# 0.04 rad short of the pedestal's shoulder angle to 0.01 rad past it (measured in the sim), so
# the aim is the middle of that window, the open side of the hand [EST].
APPROACH_OFFSET = -0.012  # rad from HOME's shoulder angle
APPROACH_TOLERANCE = 0.01  # rad: the shoulder error accepted before descending [EST]
LOOSE_TOLERANCE = 0.15  # rad: error accepted in a move that only has to clear something
MAX_CORRECTIONS = 6  # corrective sub-movements before the operator accepts the pose
# A grasp closed too early (the pads above the object), noticed when the lift brings nothing up,
# then retried; rate [EST].
EARLY_GRASP_PROBABILITY = 0.1
EARLY_GRASP_ELBOW = (0.3, 0.4)  # rad short of PICK_ELBOW [EST]
# Grip force is scaled to the object's weight, which a person knows from its look (here its
# colour) and from earlier lifts [LIT: Johansson & Westling 1984, Exp. Brain Res. 56(3);
# Gordon et al. 1993, Exp. Brain Res. 95(3)], with a safety margin that keeps it from slipping
# [LIT: Westling & Johansson 1984, Exp. Brain Res. 53(2)]: rad closed past GRIP_CONTACT [EST]
# (past ~0.22 the gripper servo's torque limit holds it; even so the heavy object slides in the
# pads about 1 cm/s, so it is carried without a stop).
SQUEEZE = {"light": (0.14, 0.2), "medium": (0.2, 0.26), "heavy": (0.24, 0.3)}
PRE_LEVEL = 0.1  # rad above PICK_ELBOW where the hand is levelled (as the scripted operator)
GRASP_ATTEMPTS = 4  # attempts before the operator gives the trial up [EST]
GIVE_UP_AFTER = 30.0  # s into a trial: no new grasp attempt, go home instead [EST]
BACK_OFF = 0.3  # rad the elbow lifts the hand clear before a retry [EST]
# A joint this far short of its goal after the arm settled is blocked (the pads came down on the
# object's top): the operator sees the hand stop, stops pushing, lifts it and lines up again.
BLOCKED = 0.06  # rad [EST]
# The hand is lifted only as far as clears the pedestal and the bin walls: to the elbow angle
# the object is released at over a bin, so the carry is one shoulder swing and the hand tilts by
# the 0.2 rad of the lift only, left as it is (levelling it costs time the object slips in) [EST].
LIFT = PICK_ELBOW - DROP_ELBOW  # rad of elbow; from a grasp closed too high, as much again
# The swing ends where the object is over its bin (inner half width 6 cm, ~0.13 rad) [EST].
BIN_TOLERANCE = 0.08  # rad


class HumanOperator:
    """A person teleoperating ``BentoArm/Sorting-v0``: a policy ``action = operator(obs, info)``.

    It reads ``info["trial"]``, ``info["trial_time"]``, ``info["object"]`` (a person sees which
    object it is), ``info["bin_shoulder"]``, ``info["phase"]`` and the joint positions in
    ``info["signals"]``. After each call, :attr:`switch` says whether this step switched the
    active joint and :attr:`active_joint` which joint (its index in
    :data:`bento_gym.signals.JOINTS`; in joystick mode the first joint of the active pair) is
    selected.

    Args:
        seed: Seed of the operator's own generator.
        mode: ``"sequential"`` or ``"joystick"``.
        joints: The switching list (sequential) or, taken in consecutive pairs, the joystick's
            pairs (joystick); must hold shoulder, elbow, wrist_flexion and gripper.
        switch_delay: Seconds to change the active joint (default: per mode, see
            :data:`SWITCH_DELAY`); at least one control step.

    Raises:
        ValueError: An unknown mode or joint, a joint list the task cannot be done with, or a
            switching delay below one control step.
    """

    columns: tuple[str, ...] = ("switch", "active_joint")
    """The stream columns this operator adds (see :mod:`bento_gym.streams`)."""

    def __init__(
        self,
        seed: int | None = None,
        *,
        mode: str = "sequential",
        joints: Sequence[str] = DEFAULT_JOINTS,
        switch_delay: float | None = None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
        if isinstance(joints, str) or not all(isinstance(j, str) for j in joints):
            raise TypeError(f"joints must be a sequence of joint names, got {joints!r}")
        unknown = [j for j in joints if j not in JOINTS]
        if unknown:
            raise ValueError(f"joints: unknown joint {unknown[0]!r}, allowed: {', '.join(JOINTS)}")
        missing = [j for j in DEFAULT_JOINTS if j not in joints]
        if missing or len(set(joints)) != len(joints):
            raise ValueError(
                f"joints must name each of {', '.join(DEFAULT_JOINTS)} once, got {list(joints)}"
            )
        if mode == "joystick" and len(joints) % 2:
            raise ValueError(f"joints must pair up in joystick mode (even length), got {joints}")
        delay = SWITCH_DELAY[mode] if switch_delay is None else switch_delay
        if isinstance(delay, bool) or not isinstance(delay, int | float) or not delay >= _DT:
            raise ValueError(
                f"switch_delay must be >= one control step ({_DT:.4f} s), got {switch_delay!r}"
            )
        self.seed, self.mode, self.switch_delay = seed, mode, float(delay)
        index = [JOINTS.index(j) for j in joints]
        size = 1 if mode == "sequential" else 2
        self._groups = [tuple(index[i : i + size]) for i in range(0, len(index), size)]
        self._group_of = {j: g for g, group in enumerate(self._groups) for j in group}
        self._rng = np.random.default_rng(None if seed is None else [seed, _SEED_TAG])
        self._group = 0
        self._trial: int | None = None
        self._plan: Generator[None, None, None] | None = None
        self._goal = HOME.copy()
        self._pos = HOME.copy()
        self._phase = "reach"
        self._trial_time = 0.0
        self.switch = False

    @property
    def active_joint(self) -> int:
        """Index in :data:`bento_gym.signals.JOINTS` of the selected (first) joint."""
        return self._groups[self._group][0]

    def column_values(self) -> tuple[int, int]:
        """This step's values of :attr:`columns`."""
        return int(self.switch), self.active_joint

    def __call__(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The normalised action commanding this step's five goal positions."""
        try:
            trial, signals = info["trial"], info["signals"]
            self._phase, self._trial_time = info["phase"], float(info["trial_time"])
            self._pos = np.array([signals[f"{j}_position"] for j in JOINTS])
            if trial != self._trial:
                self._trial = trial
                self._plan = self._run_trial(trial, info["object"], float(info["bin_shoulder"]))
        except KeyError as exc:
            raise ValueError(
                f"info has no {exc}: HumanOperator needs the info of BentoArm/Sorting-v0 "
                "('trial', 'signals', 'phase', 'object', 'bin_shoulder')"
            ) from None
        self.switch = False
        next(self._plan, None)
        return goal_to_action(self._goal)

    # -- the trial, one control step per yield ------------------------------------------------

    def _run_trial(self, trial: int, item: str, bin_shoulder: float) -> Generator[None, None, None]:
        speed = np.exp(self._rng.normal(0.0, TRIAL_SPEED_SPREAD)) * (
            1.0 + FATIGUE_PER_TRIAL * trial
        )
        yield from self._wait(REACTION_MEDIAN * np.exp(self._rng.normal(0.0, REACTION_SPREAD)))
        if np.abs(self._pos - HOME).max() > _AWAY:  # a timed-out trial left the arm away
            yield from self._go_home(speed)
        if not (yield from self._grasp(speed, item)):  # give up: home, wait for the timeout
            yield from self._go_home(speed)
            while True:
                yield
        # Carrying, no pause: the object slips in the grip while it hangs there.
        swing = {_SH: bin_shoulder}
        yield from self._move(swing, speed, careful=True, tolerance=BIN_TOLERANCE, pause=False)
        yield from self._move({_GRIP: HOME[_GRIP]}, speed, pause=False)
        yield from self._go_home(speed)
        while True:
            yield

    def _grasp(self, speed: float, item: str) -> Generator[None, None, bool]:
        """Reach, level the hand, close, lift; back off and retry. False: the operator gives up.

        Each descent starts with the open hand lined up over the object (the shoulder within
        :data:`APPROACH_TOLERANCE` of its aim); a descent the object's top blocks is retried
        after lining it up twice as precisely as before.
        """
        u = self._rng.uniform
        align = APPROACH_TOLERANCE
        for attempt in range(GRASP_ATTEMPTS):
            if self._trial_time > GIVE_UP_AFTER:
                return False
            # Having seen a grasp close too high, a person watches the pads all the way down.
            early = not attempt and u() < EARLY_GRASP_PROBABILITY
            reach = PICK_ELBOW - (u(*EARLY_GRASP_ELBOW) if early else 0.0)
            # Line the hand up with the pedestal first: a few degrees off, the pads hit the object.
            # Then most of the way down with the hand still tilted up (a level hand coming down
            # from high above lands the pads on the object's top), level it, the last bit down.
            yield from self._move({_SH: HOME[_SH] + APPROACH_OFFSET}, speed, tolerance=align)
            above = {_EL: reach - PRE_LEVEL}
            blocked = yield from self._move(above, speed, careful=True, tolerance=0.5 * PRE_LEVEL)
            if not blocked:
                level = {_FLEX: -self._pos[_EL]}  # level here: tilted up (not down) further down
                yield from self._move(level, speed, careful=True, tolerance=PICK_TOLERANCE)
                blocked = yield from self._move(
                    {_EL: reach}, speed, careful=True, tolerance=PICK_TOLERANCE
                )
            if blocked:
                align *= 0.5
            else:
                level = {_FLEX: -self._pos[_EL]}
                yield from self._move(level, speed, careful=True, tolerance=PICK_TOLERANCE)
            if not blocked and abs(self._pos[_FLEX] + self._pos[_EL]) <= 2 * PICK_TOLERANCE:
                squeeze = GRIP_CONTACT - u(*SQUEEZE[item])
                yield from self._move({_GRIP: squeeze}, speed, correct=False)
                lift = {_EL: self._pos[_EL] - LIFT}
                yield from self._move(lift, speed, tolerance=LOOSE_TOLERANCE)
                if self._phase == "carry":
                    return True
                yield from self._move({_GRIP: HOME[_GRIP]}, speed)  # nothing came up: open
            clear = {_EL: min(self._pos[_EL], PICK_ELBOW - BACK_OFF)}  # up, never down
            yield from self._move(clear, speed, tolerance=LOOSE_TOLERANCE)
        return False

    def _go_home(self, speed: float) -> Generator[None, None, None]:
        yield from self._move({_GRIP: HOME[_GRIP]}, speed)
        yield from self._move({_EL: HOME[_EL], _SH: HOME[_SH]}, speed)
        yield from self._move({_FLEX: HOME[_FLEX]}, speed)

    def _wait(self, seconds: float) -> Generator[None, None, None]:
        for _ in range(round(seconds * CONTROL_HZ)):
            yield

    def _select(self, group: int) -> Generator[None, None, None]:
        """Switch through the list, in order and wrapping around, to ``group``."""
        while self._group != group:
            yield from self._wait(self.switch_delay - _DT)
            self._group = (self._group + 1) % len(self._groups)
            self.switch = True
            yield

    def _move(
        self,
        targets: dict[int, float],
        speed: float,
        careful: bool = False,
        correct: bool = True,
        tolerance: float = TOLERANCE,
        pause: bool = True,
    ) -> Generator[None, None, bool]:
        """Drive each joint to its target, one group at a time, with corrections.

        A group's move may start with a pause (:data:`PAUSE_PROBABILITY`) unless ``pause`` is
        False.

        Returns True when a joint was blocked (:data:`BLOCKED` short of its goal after the arm
        settled): the operator stops pushing it (its goal is set where it is) and the move ends.
        """
        groups = sorted({self._group_of[j] for j in targets}, key=self._switches_to)
        for group in groups:
            joints = {j: t for j, t in targets.items() if self._group_of[j] == group}
            if self._rng.uniform() < PAUSE_PROBABILITY and pause:
                yield from self._wait(self._rng.uniform(*PAUSE_SECONDS))
            yield from self._select(group)
            for attempt in range(MAX_CORRECTIONS + 1):
                if attempt:  # watch the arm come to rest, then judge the error
                    if not correct:
                        break
                    yield from self._wait(self._rng.uniform(*CORRECTION_LATENCY))
                    stuck = [j for j in joints if abs(self._goal[j] - self._pos[j]) > BLOCKED]
                    if stuck:
                        self._goal[stuck] = self._pos[stuck]
                        return True
                error = {j: t - self._pos[j] for j, t in joints.items()}
                if max(abs(e) for e in error.values()) <= tolerance:
                    break
                yield from self._submove(error, speed, careful and not attempt, tolerance)
        return False

    def _switches_to(self, group: int) -> int:
        return (group - self._group) % len(self._groups)

    def _submove(
        self, error: dict[int, float], speed: float, careful: bool, tolerance: float
    ) -> Generator[None, None, None]:
        """One bell-shaped velocity command per joint, aimed at the error with a random miss."""
        bias = -UNDERSHOOT if careful else OVERSHOOT
        aims, durations = {}, {}
        for j, e in error.items():
            amplitude = abs(e)
            aims[j] = e * (1.0 + bias + AIM_SPREAD * self._rng.normal())
            fitts = FITTS_A + FITTS_B * np.log2(max(amplitude / tolerance, 1.0))
            pace = speed * np.exp(self._rng.normal(0.0, MOVE_SPEED_SPREAD))
            # A minimum-jerk move's peak speed is 1.875 amplitude / duration.
            durations[j] = max(fitts * pace, 1.875 * abs(aims[j]) / PEAK_SPEED)
        for j in error:  # a blocked joint's goal does not wind up: the servo holds where it is
            if abs(self._goal[j] - self._pos[j]) > _WINDUP:
                self._goal[j] = self._pos[j]
        start = self._goal.copy()
        steps = max(round(max(durations.values()) * CONTROL_HZ), 1)
        for k in range(1, steps + 1):
            for j, aim in aims.items():
                s = min(k * _DT / durations[j], 1.0)
                low, high = JOINT_RANGES[JOINTS[j]]
                goal = start[j] + aim * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
                self._goal[j] = min(max(goal, low), high)
            yield
