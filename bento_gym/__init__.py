"""bento_gym: a MuJoCo-simulated Bento Arm doing the sorting trials of Travnik & Pilarski (2017).

Importing the package registers the Gymnasium environments ``BentoArm/Sorting-v0`` and
``BentoArm/Replay-v0`` (string entry points: nothing is compiled at import). On a Linux machine
without a display (neither ``DISPLAY`` nor ``WAYLAND_DISPLAY`` set) it also sets
``MUJOCO_GL=egl`` unless ``MUJOCO_GL`` is already set, so rendering works headless.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

from bento_gym.display import use_egl_if_headless
from bento_gym.human import HumanOperator
from bento_gym.operator import OPERATORS, SortingOperator
from bento_gym.signals import SENSOR_SUBSETS, SIGNALS

# Before MuJoCo's GL modules are imported (none of the imports above loads them): they read the
# backend once, when first imported.
use_egl_if_headless()

__all__ = [
    "OPERATORS",
    "SENSOR_SUBSETS",
    "SIGNALS",
    "HumanOperator",
    "SortingOperator",
    "read_stream",
    "record_stream",
]

for _env_id, _entry_point in (
    ("BentoArm/Sorting-v0", "bento_gym.envs.sorting:SortingEnv"),
    ("BentoArm/Replay-v0", "bento_gym.envs.replay:ReplayEnv"),
):
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, disable_env_checker=False)


def __getattr__(name: str) -> Any:
    # The stream functions pull in pandas and MuJoCo: load them on first use.
    if name == "record_stream":
        from bento_gym.recording import record_stream

        return record_stream
    if name == "read_stream":
        from bento_gym.streams import read_stream

        return read_stream
    raise AttributeError(f"module 'bento_gym' has no attribute {name!r}")
