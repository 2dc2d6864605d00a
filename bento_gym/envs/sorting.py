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
import numba
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from gymnasium.utils import EzPickle

from bento_gym.arm import BIN_SHOULDER, FRAME_SKIP, HOME, MODEL_PATH, OBJECTS, SERVOS
from bento_gym.display import has_display
from bento_gym.jit import CACHE
from bento_gym.sensors import ServoSensors, read_servos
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
_NOISE_BLOCK = 64  # control steps of sensor noise drawn from the generator in one call


def _bin_frame(body) -> tuple[np.ndarray, float, np.ndarray]:
    """A bin's centre (x, y), floor height and the rotation taking world x-y into its frame.

    The bins are turned about z (see the MJCF), so a point is inside one when it lies within the
    inner half width along the bin's own axes, and above its floor.
    """
    yaw = 2.0 * np.arctan2(body.quat[3], body.quat[0])
    to_bin = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
    return body.pos[:2].copy(), float(body.pos[2]), to_bin


@numba.njit(cache=CACHE, nogil=True)
def _command(action, centre, half, ctrl):
    """Write the goal positions of a normalised action (clipped to [-1, 1]) into ``ctrl``.

    Returns False, writing nothing, when an entry of ``action`` is not finite.
    """
    for i in range(action.shape[0]):
        if not np.isfinite(action[i]):
            return False
    for i in range(action.shape[0]):
        ctrl[i] = centre[i] + half[i] * min(max(np.float64(action[i]), -1.0), 1.0)
    return True


@numba.njit(cache=CACHE, nogil=True, inline="always")
def _max_abs(x, start, stop, offset):
    """The largest ``|x[start + i] - offset[i]|`` below ``stop``; NaN if one of them is NaN.

    Inlined into :func:`_observe`: compiled apart, its three calls' argument types made three
    specializations (half a second on a cold cache).
    """
    top = 0.0
    for i in range(start, stop):
        a = abs(x[i] - offset[i - start])
        if a != a:
            return a
        top = max(top, a)
    return top


_ZEROS = np.zeros(max(len(HOME), 3))
"""The zero offsets of :func:`_max_abs` (a constant of the kernel: no allocation per step)."""

# Entries of the int array ``index`` of _observe: the pads' touch sensor addresses, the object's
# first qpos and qvel addresses, then the observed signals' indices.
_INDEX = _TOUCH_FIXED, _TOUCH_MOVING, _OBJECT_QPOS, _OBJECT_QVEL, _SELECT = range(5)


@numba.njit(cache=CACHE, nogil=True)
def _observe(qpos, qvel, force, sensordata, readings, noise, table, bounds, index):
    """Read the servos into ``readings`` with the draws ``noise``; measure what a step returns.

    ``table`` is the sensors' :attr:`~bento_gym.sensors.ServoSensors.table`, ``bounds`` the
    observation's (low, high) rows, ``index`` laid out as ``_INDEX``.

    Returns:
        The observation (the selected signals clipped to their bounds, a new array), whether
        both pads touch the object, the object's height, its largest speed along x, y, z, the
        arm's largest joint offset from ``HOME`` and its largest joint speed.
    """
    read_servos(qpos, qvel, force, noise, table, readings)
    select = index[_SELECT:]
    obs = np.empty(select.shape[0])
    per_servo = readings.shape[1]
    for k in range(select.shape[0]):
        # the signal's index in the flattened readings; clipped as np.maximum / np.minimum
        # would (NaN stays NaN)
        v = readings[select[k] // per_servo, select[k] % per_servo]
        if v < bounds[0, k]:
            v = bounds[0, k]
        elif v > bounds[1, k]:
            v = bounds[1, k]
        obs[k] = v
    n = HOME.shape[0]
    touching = sensordata[index[_TOUCH_FIXED]] > 0.0 and sensordata[index[_TOUCH_MOVING]] > 0.0
    object_qvel = index[_OBJECT_QVEL]
    return (
        obs,
        touching,
        qpos[index[_OBJECT_QPOS] + 2],
        _max_abs(qvel, object_qvel, object_qvel + 3, _ZEROS),
        _max_abs(qpos, 0, n, HOME),
        _max_abs(qvel, 0, n, _ZEROS),
    )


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
        render_mode: ``None``, ``"rgb_array"``, ``"depth_array"`` or ``"human"`` (a window:
            needs a display; without one ``"human"`` raises ``RuntimeError`` and is left out of
            the instance's ``metadata["render_modes"]``).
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
        if render_mode == "human" and not has_display():
            raise RuntimeError(
                "render_mode='human' needs a display (DISPLAY and WAYLAND_DISPLAY are unset): "
                "use render_mode='rgb_array' and save the frames, or `bento-gym render`"
            )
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
        if not has_display():  # what this instance can render (check_env tries each mode)
            modes = [mode for mode in self.metadata["render_modes"] if mode != "human"]
            self.metadata = {**self.metadata, "render_modes": modes}
        self._select = np.array([SIGNALS.index(s) for s in self.sensors])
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
        # Sensor noise for _NOISE_BLOCK steps, drawn at once; see np_random for the exactness.
        self._noise = np.zeros((_NOISE_BLOCK, len(JOINTS), 5))
        self._noise_used = _NOISE_BLOCK
        self._noise_source: tuple[np.random.Generator, dict] | None = None
        self._signals = self._readings.reshape(-1)  # a view in SIGNALS order
        d = self.data  # views into MjData, which lives as long as the env
        self._ctrl, self._qpos, self._qvel = d.ctrl, d.qpos, d.qvel
        self._force, self._sensordata = d.actuator_force, d.sensordata
        index = (*self._touch, self._object_qpos, self._object_qvel)
        self._index = np.array([*index, *self._select], dtype=np.int64)
        self._bounds = np.stack([low, high])
        self._objects: list[str] = []
        self._steps = 0
        self.time = 0.0

    @property
    def np_random(self) -> np.random.Generator:
        """The env's generator, in the state it would have had with the noise drawn step by step.

        The sensor noise is drawn ``_NOISE_BLOCK`` steps at a time; before the generator is
        handed out, it is set back to where it was before the current block and the block's
        used part is drawn again, so it ends where per-step draws would have left it.
        """
        self._settle_noise()
        return MujocoEnv.np_random.fget(self)

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._noise_used = _NOISE_BLOCK  # the block came from the old generator
        MujocoEnv.np_random.fset(self, value)

    def _settle_noise(self) -> None:
        if self._noise_used < _NOISE_BLOCK and self._noise_source is not None:
            rng, state = self._noise_source
            if rng is self._np_random:
                rng.bit_generator.state = state
                rng.standard_normal(out=self._noise[: self._noise_used])
        self._noise_used = _NOISE_BLOCK

    def _next_noise(self) -> np.ndarray:
        if self._noise_used == _NOISE_BLOCK:
            rng = MujocoEnv.np_random.fget(self)
            self._noise_source = (rng, rng.bit_generator.state)
            rng.standard_normal(out=self._noise)
            self._noise_used = 0
        self._noise_used += 1
        return self._noise[self._noise_used - 1]

    @property
    def readings(self) -> np.ndarray:
        """A copy of the last reading of all 25 signals, in ``SIGNALS`` order."""
        return self._signals.copy()

    @property
    def servo_current(self) -> np.ndarray:
        """Each servo's current draw now (A), as the thermal and supply models see it (a copy)."""
        return self._sensors.current.copy()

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

    def _landing_bin(self, xyz: np.ndarray) -> str:
        for name, (centre, floor, to_bin) in self._bins.items():
            inside = np.abs(to_bin @ (xyz[:2] - centre)).max() <= _BIN_HALF_WIDTH
            if inside and floor <= xyz[2] < floor + 0.1:
                return name
        return "none"

    def _advance_phase(self) -> bool:
        """Move the trial's phase on from what the object does; True when the trial ended.

        Reads the physics through what :meth:`_observe` measured of it.
        """
        # Touch sensors on both pads (pads collide with the object only, see the MJCF).
        touching, height, speed, home_offset, joint_speed = self._measured
        if self.phase == _REACH:
            if touching:
                self.phase = _GRASP
        elif self.phase == _GRASP:
            if height - self._object_start[2] > _LIFTED and touching:
                self.phase = _CARRY
        elif self.phase == _CARRY:
            if not touching:
                self.phase = _RELEASE
        elif self.phase == _RELEASE:
            if speed < _AT_REST:
                xyz = self._qpos[self._object_qpos : self._object_qpos + 3]
                self.landed = self._landing_bin(xyz)
                self.phase = _RETURN
        elif home_offset < _HOME_TOLERANCE and joint_speed < _HOME_SPEED:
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
        return self._observe()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Send the five goal positions, simulate 1/30 s, read the sensors."""
        if not (isinstance(action, np.ndarray) and action.dtype.char in "fd"):
            action = np.asarray(action, dtype=np.float64)
        if action.shape != (5,):
            raise ValueError(f"action must have shape (5,), got {action.shape}")
        # Clipped to [-1, 1] and written into ctrl, or nothing written if not finite.
        if not _command(action, self._goal_centre, self._goal_half, self._ctrl):
            raise ValueError(f"action must be finite, got {action}")
        if self._ended:
            raise RuntimeError("the session has ended (truncated): call reset() first")
        if self._next_trial:
            self._start_trial(self.trial + 1)
            self._next_trial = False
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        self._steps += 1
        self.time = self._steps * self._dt
        obs = self._observe()
        ended = self._advance_phase()
        truncated = ended and self.trial == self.n_trials - 1
        self._next_trial = ended and not truncated
        self._ended = truncated
        if self.render_mode == "human":
            self.render()
        return obs, 0.0, False, truncated, self._get_info()

    def _observe(self) -> np.ndarray:
        """Read the sensors; return the observation and keep what the phase logic needs.

        Does what ``ServoSensors.read`` does (same noise draws), fused with the observation.
        """
        obs, *self._measured = _observe(
            self._qpos, self._qvel, self._force, self._sensordata, self._readings,
            self._next_noise(), self._sensors.table, self._bounds, self._index,
        )  # fmt: skip
        return obs

    def _get_info(self) -> dict[str, Any]:
        return {
            "signals": dict(zip(SIGNALS, self._signals.tolist(), strict=False)),  # both 25 long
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
