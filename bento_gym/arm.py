"""Constants of the simulated Bento Arm: the MJCF file, servo specifications, task layout.

Every number names its source: [RNG]/[KIN] the lab's brachIOplexus utilities, [EST] an estimate
(placeholder for proper system identification). The MJCF (``assets/bento_arm.xml``) holds the
geometry and the actuator gains; the servos' own facts are in :mod:`bento_gym.servos` (``SERVOS``,
``ServoSpec``, ``TICK`` and ``VELOCITY_UNIT`` are re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bento_gym.servos import JOINT_SERVOS, TICK, VELOCITY_UNIT, ServoSpec
from bento_gym.signals import JOINT_RANGES, JOINTS

__all__ = [
    "BIN_SHOULDER",
    "CONTROL_HZ",
    "DROP_ELBOW",
    "FRAME_SKIP",
    "GRIP_CONTACT",
    "HOME",
    "MODEL_PATH",
    "MODEL_VERSION",
    "OBJECTS",
    "PICK_ELBOW",
    "SERVOS",
    "TICK",
    "VELOCITY_UNIT",
    "ObjectSpec",
    "ServoSpec",
    "action_to_goal",
    "goal_to_action",
]

MODEL_PATH: Path = Path(__file__).resolve().parent / "assets" / "bento_arm.xml"
# Bumped whenever the model, sensors or operator change what a stream contains (stream cache key).
MODEL_VERSION: str = "bento-arm-sim-4"

# Control at exactly 30 Hz, the rate the Bento Arm software reads its servos: the MJCF's
# timestep times FRAME_SKIP substeps (a test checks the two agree).
FRAME_SKIP: int = 10
CONTROL_HZ: int = 30

# Servo per joint, in bento_gym.signals.JOINTS order (bill of materials).
SERVOS: tuple[ServoSpec, ...] = tuple(JOINT_SERVOS[joint] for joint in JOINTS)

# The task layout (the lab's is not published) [EST]. Joint order: shoulder, elbow,
# wrist rotation, wrist flexion, gripper. The start pose is at the pick-up end of the
# shoulder's sweep, the elbow lifted, the gripper open (hand "open" 1.14 rad [RNG]).
HOME: np.ndarray = np.array([-0.5, -0.3, 0.0, 0.3, 1.0])
HOME.setflags(write=False)
PICK_ELBOW: float = 0.5  # elbow angle that puts the chopstick pads around the object
DROP_ELBOW: float = 0.3  # elbow angle over a bin (the bins are placed for it in the MJCF)
# Gripper angle at which both pads touch the 4 cm object: the moving pad is angled on its
# chopstick to lie flat on the object there (see the MJCF).
GRIP_CONTACT: float = 0.62
# Shoulder angle of each bin (the bins are placed at these in the MJCF).
BIN_SHOULDER: dict[str, float] = {"light": 0.1, "medium": 0.5, "heavy": 0.9}


@dataclass(frozen=True)
class ObjectSpec:
    """One of the three sorted objects: same 4 x 4 x 7 cm box, different mass [EST]."""

    name: str
    mass: float
    rgba: tuple[float, float, float, float]


OBJECTS: dict[str, ObjectSpec] = {
    "light": ObjectSpec("light", 0.05, (0.95, 0.85, 0.25, 1.0)),
    "medium": ObjectSpec("medium", 0.20, (0.25, 0.65, 0.95, 1.0)),
    "heavy": ObjectSpec("heavy", 0.40, (0.85, 0.25, 0.25, 1.0)),
}

_RANGES = np.array([JOINT_RANGES[j] for j in JOINTS])
_CENTRE = _RANGES.mean(axis=1)
_HALF = 0.5 * (_RANGES[:, 1] - _RANGES[:, 0])


def action_to_goal(action: np.ndarray) -> np.ndarray:
    """Goal positions (rad) of a normalised action: -1 / +1 are each joint's lower / upper limit."""
    return _CENTRE + _HALF * np.asarray(action, dtype=np.float64)


def goal_to_action(goal: np.ndarray) -> np.ndarray:
    """The normalised action (float32) commanding the goal positions ``goal`` (rad)."""
    return ((np.asarray(goal, dtype=np.float64) - _CENTRE) / _HALF).astype(np.float32)
