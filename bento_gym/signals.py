"""Names of the Bento Arm's sensor signals and the paper's sensor subsets.

Every servo reports five quantities; a signal is named ``{joint}_{quantity}``. The subsets
are those of section IV of Travnik & Pilarski (ICORR 2017).
"""

from __future__ import annotations

__all__ = ["JOINTS", "QUANTITIES", "SENSOR_SUBSETS", "SIGNALS"]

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
