"""Names of the Bento Arm's sensor signals and the paper's sensor subsets.

Every servo reports five quantities; a signal is named ``{joint}_{quantity}``. The subsets
are those of section IV of Travnik & Pilarski (ICORR 2017).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bento_gym.servos import JOINT_SERVOS, OPERATING_TEMPERATURE, OPERATING_VOLTAGE, TICK

__all__ = [
    "JOINTS",
    "JOINT_RANGES",
    "QUANTITIES",
    "SENSOR_SUBSETS",
    "SIGNALS",
    "SIGNAL_BOUNDS",
    "SIGNAL_UNITS",
    "resolve_sensors",
    "signal_bounds",
]

JOINTS: tuple[str, ...] = ("shoulder", "elbow", "wrist_rotation", "wrist_flexion", "gripper")
QUANTITIES: tuple[str, ...] = ("position", "velocity", "load", "temperature", "voltage")
SIGNALS: tuple[str, ...] = tuple(f"{j}_{q}" for j in JOINTS for q in QUANTITIES)


def _four(joint: str) -> tuple[str, ...]:
    return tuple(f"{joint}_{q}" for q in ("position", "load", "temperature", "velocity"))


SENSOR_SUBSETS: dict[str, tuple[str, ...]] = {
    "2d": ("elbow_position", "elbow_load"),
    "8d": _four("elbow") + _four("wrist_rotation"),
    "12d": _four("elbow") + _four("wrist_rotation") + _four("wrist_flexion"),
}

# Joint ranges in Dynamixel ticks (2048 = centre, 4096 per turn) [brachIOplexus robot.py].
_RANGE_TICKS: dict[str, tuple[int, int]] = {
    "shoulder": (1028, 3073),
    "elbow": (1784, 2570),
    "wrist_rotation": (1028, 3073),
    "wrist_flexion": (790, 3328),
    "gripper": (1928, 2800),
}
# Margin beyond a joint's range: soft joint limits, encoder noise and quantisation.
_POSITION_MARGIN = 0.05


def _tick_to_rad(tick: int) -> float:
    return (tick - 2048) * TICK


JOINT_RANGES: dict[str, tuple[float, float]] = {
    joint: (_tick_to_rad(lo), _tick_to_rad(hi)) for joint, (lo, hi) in _RANGE_TICKS.items()
}
"""Each joint's range of motion, rad (the servos' goal-position limits)."""


def _bounds(joint: str, quantity: str) -> tuple[float, float]:
    if quantity == "position":
        lo, hi = JOINT_RANGES[joint]
        return lo - _POSITION_MARGIN, hi + _POSITION_MARGIN
    if quantity == "velocity":  # a servo cannot drive faster than its no-load speed
        speed = JOINT_SERVOS[joint].no_load_speed
        return -speed, speed
    if quantity == "load":  # signed fraction of maximum torque
        return -1.0, 1.0
    if quantity == "temperature":
        return OPERATING_TEMPERATURE
    return OPERATING_VOLTAGE


SIGNAL_BOUNDS: dict[str, tuple[float, float]] = {
    f"{j}_{q}": _bounds(j, q) for j in JOINTS for q in QUANTITIES
}
"""Finite, physically justified (low, high) of every signal; readings are clipped into them."""

SIGNAL_UNITS: dict[str, str] = {
    f"{j}_{q}": unit
    for j in JOINTS
    for q, unit in zip(QUANTITIES, ("rad", "rad/s", "1", "degC", "V"), strict=True)
}


def resolve_sensors(sensors: str | Sequence[str]) -> tuple[str, ...]:
    """Signal names selected by ``sensors``: ``"2d"``, ``"8d"``, ``"12d"``, ``"all"`` or names.

    Raises:
        ValueError: For an unknown subset or signal name (the message lists the valid ones).
        TypeError: When ``sensors`` is neither a string nor a sequence of strings.
    """
    if isinstance(sensors, str):
        if sensors == "all":
            return SIGNALS
        if sensors in SENSOR_SUBSETS:
            return SENSOR_SUBSETS[sensors]
        if sensors not in SIGNALS:
            raise ValueError(
                f"sensors={sensors!r} is not a subset or signal; valid subsets: 'all', "
                f"{', '.join(map(repr, SENSOR_SUBSETS))}; valid signals: {', '.join(SIGNALS)}"
            )
        return (sensors,)
    if not isinstance(sensors, Sequence) or not all(isinstance(s, str) for s in sensors):
        raise TypeError(f"sensors must be a subset name or a sequence of names, got {sensors!r}")
    names = tuple(sensors)
    unknown = [s for s in names if s not in SIGNALS]
    if unknown:
        raise ValueError(
            f"sensors: unknown signal name(s) {', '.join(map(repr, unknown))}; "
            f"valid signals: {', '.join(SIGNALS)}"
        )
    if not names or len(set(names)) != len(names):
        raise ValueError(f"sensors must be a non-empty list of distinct names, got {names}")
    return names


def signal_bounds(names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """The (low, high) float64 arrays of the named signals (see :data:`SIGNAL_BOUNDS`)."""
    low = np.array([SIGNAL_BOUNDS[n][0] for n in names], dtype=np.float64)
    high = np.array([SIGNAL_BOUNDS[n][1] for n in names], dtype=np.float64)
    return low, high
