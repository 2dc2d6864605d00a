"""``BentoArm/Sorting-v0``: the MuJoCo-simulated Bento Arm through one session of sorting trials.

The env owns the session (a seeded shuffle of the trials' objects), the physics and the
sensors; the operator (e.g. :class:`bento_gym.SortingOperator`) is the policy. A trial's
phase follows what happens to the object: ``reach`` until both chopstick pads touch it,
``grasp`` until it is lifted off the pedestal, ``carry`` until the pads let go, ``release``
until it lies still, ``return`` until the arm is back at its start pose; then the next
trial's object is placed on the pedestal.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from gymnasium.utils import EzPickle

from bento_gym.arm import BIN_SHOULDER, FRAME_SKIP, HOME, MODEL_PATH, OBJECTS, SERVOS
from bento_gym.sensors import ServoSensors
from bento_gym.signals import JOINTS, SIGNALS, resolve_sensors, signal_bounds

__all__ = ["MAX_TRIALS", "PHASES", "SortingEnv", "session_objects"]

PHASES: tuple[str, ...] = ("reach", "grasp", "carry", "release", "return")
MAX_TRIALS = 10**5
"""Most trials of a session (about 12 days of simulated sorting; more would only hang)."""
_REACH, _GRASP, _CARRY, _RELEASE, _RETURN = range(len(PHASES))

_LIFTED = 0.01  # m above its start height: the object has left the pedestal
_AT_REST = 0.02  # m/s: the released object lies still
_HOME_TOLERANCE = 0.08  # rad, per joint: the arm is back at its start pose
_HOME_SPEED = 0.2  # rad/s, per joint
_BIN_HALF_WIDTH = 0.06  # m, inner half width of a bin (see the MJCF)


def _bin_frame(body) -> tuple[np.ndarray, float, np.ndarray]:
    """A bin's centre (x, y), floor height and the rotation taking world x-y into its frame.

    The bins are turned about z (see the MJCF), so a point is inside one when it lies within the
    inner half width along the bin's own axes, and above its floor.
    """
    yaw = 2.0 * np.arctan2(body.quat[3], body.quat[0])
    to_bin = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
    return body.pos[:2].copy(), float(body.pos[2]), to_bin


_DEFAULT_CAMERA = {
    "distance": 1.15,
    "azimuth": 170.0,
    "elevation": -45.0,
    "lookat": (0.3, 0.05, 0.2),
}


def session_objects(n_trials: int, rng: np.random.Generator) -> list[str]:
    """A shuffled list of ``n_trials`` object names, the three as balanced as possible."""
    names = list(OBJECTS)
    order = [names[i % len(names)] for i in range(n_trials)]
    return [order[i] for i in rng.permutation(n_trials)]


class SortingEnv(MujocoEnv, EzPickle):
    """The Bento Arm sorting three objects by weight into three bins (Travnik & Pilarski 2017).

    One episode is one session of ``n_trials`` shuffled trials; it is truncated at the end of
    the last trial and never terminates. Control runs at 30 Hz (1/300 s x 10 substeps).

    ===========  =======================  ================================================
    space        shape, dtype             content
    ===========  =======================  ================================================
    action       (5,) float32 in [-1, 1]  goal positions of shoulder, elbow, wrist
                                          rotation, wrist flexion, gripper; -1 / +1 is the
                                          joint's lower / upper limit (see
                                          :func:`bento_gym.arm.action_to_goal`)
    observation  (len(sensors),) float64  the chosen signals, bounds from
                                          :data:`bento_gym.signals.SIGNAL_BOUNDS`
    ===========  =======================  ================================================

    ``info``: ``signals`` (dict of all 25 signals by name), ``time`` (s), ``trial`` (index),
    ``object`` (name), ``bin_shoulder`` (its bin's shoulder angle, rad), ``phase``,
    ``trial_time`` (s since the trial began), ``landed`` (bin the trial's object came to rest in,
    ``"none"`` if outside every bin, ``None`` until it rests).

    Actions outside [-1, 1] are clipped to it (as a servo clamps its goal position to its
    angle limits); a NaN or infinite action raises ``ValueError``, and a step after the
    session's end ``RuntimeError``. Observations beyond the bounds are clipped to them;
    ``info["signals"]`` holds the readings unclipped.

    Args:
        sensors: ``"2d"``, ``"8d"``, ``"12d"``, ``"all"`` or a sequence of signal names.
        n_trials: Trials in the session (objects balanced and shuffled by the seed).
        noise: Scale of the sensor noise (0: noiseless but quantised readings).
        ambient_temperature: Ambient and initial servo temperature, deg C.
        trial_timeout: A trial that has not ended after this many seconds is ended (a failure).
        render_mode: ``None``, ``"rgb_array"``, ``"depth_array"`` or ``"human"``.
        width: Render width, pixels.
        height: Render height, pixels.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array", "depth_array"],
        "render_fps": 30,
    }

    def __init__(
        self,
        sensors: str | Sequence[str] = "all",
        n_trials: int = 90,
        noise: float = 1.0,
        ambient_temperature: float = 25.0,
        trial_timeout: float = 40.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
    ) -> None:
        if isinstance(n_trials, bool) or not isinstance(n_trials, int | np.integer):
            raise TypeError(f"n_trials must be an int, got {type(n_trials).__name__}")
        if not 1 <= n_trials <= MAX_TRIALS:
            raise ValueError(f"n_trials must be in 1..{MAX_TRIALS}, got {n_trials}")
        if not trial_timeout > 0:
            raise ValueError(f"trial_timeout must be > 0 s, got {trial_timeout}")
        EzPickle.__init__(
            self, sensors, n_trials, noise, ambient_temperature, trial_timeout, render_mode,
            width, height,
        )  # fmt: skip
        self.sensors = resolve_sensors(sensors)
        self.n_trials = int(n_trials)
        self.trial_timeout = float(trial_timeout)
        low, high = signal_bounds(self.sensors)
        MujocoEnv.__init__(
            self,
            str(MODEL_PATH),
            frame_skip=FRAME_SKIP,
            observation_space=spaces.Box(low, high, dtype=np.float64),
            render_mode=render_mode,
            width=width,
            height=height,
            default_camera_config=_DEFAULT_CAMERA,
        )
        self._select = np.array([SIGNALS.index(s) for s in self.sensors])
        self._obs_low, self._obs_high = low, high
        m = self.model
        self.action_space = spaces.Box(-1.0, 1.0, shape=(m.nu,), dtype=np.float32)
        self._dt = self.dt
        self._sensors = ServoSensors(
            SERVOS, m.actuator_forcerange[:, 1].copy(), self._dt, ambient_temperature, noise
        )
        self._goal_centre = m.actuator_ctrlrange.mean(axis=1)
        self._goal_half = 0.5 * (m.actuator_ctrlrange[:, 1] - m.actuator_ctrlrange[:, 0])
        self._touch = (m.sensor("fixed_pad_touch").adr[0], m.sensor("moving_pad_touch").adr[0])
        self._object_body = m.body("object").id
        self._object_geom = m.geom("object").id
        self._object_qpos = m.jnt_qposadr[m.joint("object").id]
        self._object_qvel = m.jnt_dofadr[m.joint("object").id]
        self._object_start = self.init_qpos[self._object_qpos : self._object_qpos + 7].copy()
        self._unit_inertia = m.body_inertia[self._object_body] / m.body_mass[self._object_body]
        self._bins = {name: _bin_frame(m.body(f"bin_{name}")) for name in BIN_SHOULDER}
        self._scratch = mujoco.MjData(m)
        self._readings = np.zeros((len(JOINTS), 5))
        self._signals = self._readings.reshape(-1)  # a view in SIGNALS order
        self._objects: list[str] = []
        self._steps = 0
        self.time = 0.0

    @property
    def readings(self) -> np.ndarray:
        """A copy of the last reading of all 25 signals, in ``SIGNALS`` order."""
        return self._signals.copy()

    # -- session bookkeeping -------------------------------------------------------------

    def _start_trial(self, trial: int) -> None:
        self.trial = trial
        self.object = self._objects[trial]
        self.phase = _REACH
        self.landed: str | None = None
        self.trial_start = self.time
        spec = OBJECTS[self.object]
        m, d = self.model, self.data
        m.body_mass[self._object_body] = spec.mass
        m.body_inertia[self._object_body] = self._unit_inertia * spec.mass
        m.geom_rgba[self._object_geom] = spec.rgba
        mujoco.mj_setConst(m, self._scratch)  # constraint scaling follows the new mass
        d.qpos[self._object_qpos : self._object_qpos + 7] = self._object_start
        d.qvel[self._object_qvel : self._object_qvel + 6] = 0.0

    def _pads_touching(self) -> bool:
        # Touch sensors on both pads (pads collide with the object only, see the MJCF).
        data = self.data.sensordata
        return data[self._touch[0]] > 0.0 and data[self._touch[1]] > 0.0

    def _landing_bin(self, xyz: np.ndarray) -> str:
        for name, (centre, floor, to_bin) in self._bins.items():
            inside = np.abs(to_bin @ (xyz[:2] - centre)).max() <= _BIN_HALF_WIDTH
            if inside and floor <= xyz[2] < floor + 0.1:
                return name
        return "none"

    def _advance_phase(self) -> bool:
        """Move the trial's phase on from what the object does; True when the trial ended."""
        d = self.data
        if self.phase == _REACH:
            if self._pads_touching():
                self.phase = _GRASP
        elif self.phase == _GRASP:
            lift = d.qpos[self._object_qpos + 2] - self._object_start[2]
            if lift > _LIFTED and self._pads_touching():
                self.phase = _CARRY
        elif self.phase == _CARRY:
            if not self._pads_touching():
                self.phase = _RELEASE
        elif self.phase == _RELEASE:
            speed = np.abs(d.qvel[self._object_qvel : self._object_qvel + 3]).max()
            if speed < _AT_REST:
                self.landed = self._landing_bin(d.qpos[self._object_qpos : self._object_qpos + 3])
                self.phase = _RETURN
        else:
            home = np.abs(d.qpos[:5] - HOME).max() < _HOME_TOLERANCE
            if home and np.abs(d.qvel[:5]).max() < _HOME_SPEED:
                return True
        return self.time - self.trial_start > self.trial_timeout

    # -- gymnasium API -------------------------------------------------------------------

    def reset_model(self) -> np.ndarray:
        """Start a session: shuffle the trials, put the arm at its start pose, cool the servos."""
        self._objects = session_objects(self.n_trials, self.np_random)
        qpos = self.init_qpos.copy()
        qpos[:5] = HOME
        self.data.ctrl[:] = HOME
        self.set_state(qpos, self.init_qvel)
        self._steps = 0
        self.time = 0.0
        self._sensors.reset()
        self._start_trial(0)
        self._next_trial = False
        self._ended = False
        self._read_sensors()
        return self._get_obs()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Send the five goal positions, simulate 1/30 s, read the sensors."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (5,):
            raise ValueError(f"action must have shape (5,), got {action.shape}")
        if not np.isfinite(action).all():
            raise ValueError(f"action must be finite, got {action}")
        if self._ended:
            raise RuntimeError("the session has ended (truncated): call reset() first")
        if self._next_trial:
            self._start_trial(self.trial + 1)
            self._next_trial = False
        self.data.ctrl[:] = self._goal_centre + self._goal_half * np.minimum(
            np.maximum(action, -1.0), 1.0
        )
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        self._steps += 1
        self.time = self._steps * self._dt
        ended = self._advance_phase()
        truncated = ended and self.trial == self.n_trials - 1
        self._next_trial = ended and not truncated
        self._ended = truncated
        self._read_sensors()
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), 0.0, False, truncated, self._get_info()

    def _read_sensors(self) -> None:
        d = self.data
        self._sensors.read(d.qpos, d.qvel, d.actuator_force, self.np_random, self._readings)

    def _get_obs(self) -> np.ndarray:
        obs = self._signals[self._select]
        np.maximum(obs, self._obs_low, out=obs)
        return np.minimum(obs, self._obs_high, out=obs)

    def _get_info(self) -> dict[str, Any]:
        return {
            "signals": dict(zip(SIGNALS, self._signals.tolist(), strict=True)),
            "time": self.time,
            "trial": self.trial,
            "object": self.object,
            "bin_shoulder": BIN_SHOULDER[self.object],
            "phase": PHASES[self.phase],
            "trial_time": self.time - self.trial_start,
            "landed": self.landed,
        }

    def _get_reset_info(self) -> dict[str, Any]:
        return self._get_info()
