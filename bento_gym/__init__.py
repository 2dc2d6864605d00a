"""bento_gym: a MuJoCo-simulated Bento Arm doing the sorting trials of Travnik & Pilarski (2017).

Importing the package registers the Gymnasium environments ``BentoArm/Sorting-v0`` and
``BentoArm/Replay-v0``.
"""

from __future__ import annotations

from bento_gym.signals import SENSOR_SUBSETS, SIGNALS

__all__ = ["SENSOR_SUBSETS", "SIGNALS"]
