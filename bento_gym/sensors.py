"""Dynamixel-like sensor readings of the five servos, as the Bento Arm software reads them.

Per servo and control step: position quantised to the 12-bit encoder, velocity at the
Present Speed resolution, load as the signed fraction of maximum torque inferred from the
actuator's output, temperature from a two-node (winding, case) thermal model heated by the
copper loss of the servo's current and by its electronics, and the supply voltage sagging with
the total current.
Noise comes only from the generator passed in (the env's seeded one).
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from bento_gym.jit import CACHE
from bento_gym.servos import (
    LOAD_COUNTS,
    LOAD_UNIT,
    SUPPLY_VOLTAGE,
    TICK,
    VELOCITY_UNIT,
    VOLTAGE_COUNTS,
    ServoSpec,
)
from bento_gym.signals import QUANTITIES

__all__ = ["ServoSensors", "read_servos"]

SUPPLY_RESISTANCE = 0.15  # ohm, supply and harness shared by all servos [EST]
LEAD_RESISTANCE = 0.05  # ohm, each servo's own lead [EST]
IDLE_CURRENT = 0.1  # A per servo: standby current of the electronics [EM]
# W per servo: the electronics' share of the standby power (12 V x 0.1 A) spent inside the case,
# by the temperature sensor [EST: half]; it warms an idle servo a few degrees over a session.
ELECTRONICS_HEAT = 0.6

# Noise standard deviations in sensor units [EST]: the lab's software treats +-9 load counts
# as noise; the encoder and the speed reading flicker by about one unit.
POSITION_NOISE = 0.4 * TICK
VELOCITY_NOISE = 1.0 * VELOCITY_UNIT
LOAD_NOISE = 3.0 * LOAD_UNIT
VOLTAGE_NOISE = 0.03
TEMPERATURE_NOISE = 0.05

# Columns of a reading (and of its noise draws), in bento_gym.signals.QUANTITIES order.
_POSITION, _VELOCITY, _LOAD, _TEMPERATURE, _VOLTAGE = (
    QUANTITIES.index(q) for q in ("position", "velocity", "load", "temperature", "voltage")
)
N_QUANTITIES = len(QUANTITIES)
# Rows of the kernel's per-servo parameters (one column per servo): force limit (N m), stall
# current (A), stall torque (N m), winding resistance (ohm), thermal resistances winding-case
# and case-ambient (K/W), heat capacities of winding and case (J/K).
_PARAM_ROWS = (
    _FORCE_LIMIT, _STALL_CURRENT, _STALL_TORQUE, _RESISTANCE, _R_WINDING_CASE,
    _R_CASE_AMBIENT, _C_WINDING, _C_CASE,
) = range(8)  # fmt: skip
N_PARAM_ROWS = len(_PARAM_ROWS)
# Rows of the thermal state: winding and case temperature (deg C), current (A).
_STATE_ROWS = _WINDING, _CASE, _CURRENT = range(3)
N_STATE_ROWS = len(_STATE_ROWS)


class ServoSensors:
    """Sensor model of a chain of servos; :meth:`read` returns one reading per servo.

    Args:
        servos: The servos' specifications, one per joint.
        force_limits: Each actuator's maximum torque (N m), the denominator of the load.
        dt: Time between readings, s.
        ambient: Ambient temperature, deg C.
        noise: Scale of every noise term (0 gives noiseless, still quantised readings).
    """

    def __init__(
        self,
        servos: Sequence[ServoSpec],
        force_limits: np.ndarray,
        dt: float,
        ambient: float = 25.0,
        noise: float = 1.0,
    ) -> None:
        if not np.isfinite(ambient) or not -5.0 <= ambient <= 60.0:
            raise ValueError(f"ambient must be in [-5, 60] deg C, got {ambient}")
        if not np.isfinite(dt) or not 0.0 < dt <= 1.0:
            raise ValueError(f"dt must be in (0, 1] s, got {dt}")
        if not np.isfinite(noise) or noise < 0.0:
            raise ValueError(f"noise must be a finite scale >= 0, got {noise}")
        self.ambient = float(ambient)
        self.noise = float(noise)
        if len(force_limits) != len(servos):
            raise ValueError(f"force_limits must have one value per servo ({len(servos)})")
        self.dt = float(dt)
        n = len(servos)
        self._params = np.empty((N_PARAM_ROWS, n))
        self._params[_FORCE_LIMIT] = np.asarray(force_limits, dtype=np.float64)
        self._params[_STALL_CURRENT] = [s.stall_current for s in servos]
        self._params[_STALL_TORQUE] = [s.stall_torque for s in servos]
        self._params[_RESISTANCE] = [s.winding_resistance for s in servos]
        self._params[_R_WINDING_CASE] = [s.r_winding_case for s in servos]
        self._params[_R_CASE_AMBIENT] = [s.r_case_ambient for s in servos]
        self._params[_C_WINDING] = [s.tau_winding / s.r_winding_case for s in servos]
        self._params[_C_CASE] = [s.tau_case / s.r_case_ambient for s in servos]
        # Noise standard deviation of each column of a reading.
        self._noise_sd = np.empty(N_QUANTITIES)
        self._noise_sd[_POSITION] = self.noise * POSITION_NOISE
        self._noise_sd[_VELOCITY] = self.noise * VELOCITY_NOISE
        self._noise_sd[_LOAD] = self.noise * LOAD_NOISE
        self._noise_sd[_TEMPERATURE] = self.noise * TEMPERATURE_NOISE
        self._noise_sd[_VOLTAGE] = self.noise * VOLTAGE_NOISE
        self.state = np.zeros((N_STATE_ROWS, n))
        self.reset()

    @property
    def winding(self) -> np.ndarray:
        """Winding temperatures, deg C."""
        return self.state[_WINDING]

    @property
    def case(self) -> np.ndarray:
        """Case temperatures, deg C (what the servo reports, in whole degrees)."""
        return self.state[_CASE]

    @property
    def current(self) -> np.ndarray:
        """Currents drawn at the last reading, A."""
        return self.state[_CURRENT]

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, float, float, np.ndarray]:
        """The model's own arguments of :func:`read_servos`, the ones after ``noise``.

        For callers that fuse a reading into a kernel of their own: ``(noise_sd, params, dt,
        ambient, state)``; the arrays are the model's, so :meth:`reset` acts on them.
        """
        return self._noise_sd, self._params, self.dt, self.ambient, self.state

    def reset(self) -> None:
        """Cool every servo to ambient."""
        self.state[_WINDING] = self.ambient
        self.state[_CASE] = self.ambient
        self.state[_CURRENT] = 0.0

    def read(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        force: np.ndarray,
        rng: np.random.Generator,
        out: np.ndarray,
    ) -> np.ndarray:
        """Advance the thermal model by ``dt`` and write one reading per servo into ``out``.

        Args:
            qpos: Joint angles, rad; the first n_servos entries are read.
            qvel: Joint velocities, rad/s; the first n_servos entries are read.
            force: Actuator torques, N m (n_servos,).
            rng: The generator all noise is drawn from.
            out: A (n_servos, 5) float64 array: position, velocity, load, temperature, voltage.

        Returns:
            ``out``.
        """
        n = self.state.shape[1]
        if out.shape != (n, N_QUANTITIES) or len(qpos) < n or len(qvel) < n or len(force) != n:
            raise ValueError(
                f"read: qpos, qvel need >= {n} entries, force {n}, out ({n}, {N_QUANTITIES})"
            )
        noise = rng.standard_normal((n, N_QUANTITIES))
        read_servos(qpos, qvel, force, noise, *self.kernel_args(), out)
        return out


@numba.njit(cache=CACHE, nogil=True)
def read_servos(qpos, qvel, force, noise, noise_sd, params, dt, ambient, state, out):
    """The kernel of :meth:`ServoSensors.read`, without its checks; callable from other kernels.

    ``noise`` holds standard normal draws shaped like ``out``; the arguments after it are
    :meth:`ServoSensors.kernel_args` (``params`` and ``state`` have the rows named in this
    module).
    """
    n = state.shape[1]
    total = IDLE_CURRENT * n
    for i in range(n):
        # Current follows torque (I = I_stall tau / tau_stall); copper loss heats the winding.
        current = params[_STALL_CURRENT, i] * abs(force[i]) / params[_STALL_TORQUE, i]
        state[_CURRENT, i] = current
        total += current
        flow = (state[_WINDING, i] - state[_CASE, i]) / params[_R_WINDING_CASE, i]
        heat = current * current * params[_RESISTANCE, i]
        state[_WINDING, i] += dt * (heat - flow) / params[_C_WINDING, i]
        loss = (state[_CASE, i] - ambient) / params[_R_CASE_AMBIENT, i]
        state[_CASE, i] += dt * (flow + ELECTRONICS_HEAT - loss) / params[_C_CASE, i]
    bus = SUPPLY_VOLTAGE - SUPPLY_RESISTANCE * total
    for i in range(n):
        position = qpos[i] + noise_sd[_POSITION] * noise[i, _POSITION]
        velocity = qvel[i] + noise_sd[_VELOCITY] * noise[i, _VELOCITY]
        load = force[i] / params[_FORCE_LIMIT, i] + noise_sd[_LOAD] * noise[i, _LOAD]
        load = min(max(load, -1.0), 1.0)
        temperature = state[_CASE, i] + noise_sd[_TEMPERATURE] * noise[i, _TEMPERATURE]
        volts = bus - LEAD_RESISTANCE * state[_CURRENT, i] + noise_sd[_VOLTAGE] * noise[i, _VOLTAGE]
        # Whole units (+ 0.0 turns -0.0 into 0.0); load and voltage divide by their integer
        # counts per unit, so a reading is the float nearest its decimal value (11.1 V).
        out[i, _POSITION] = np.rint(position / TICK) * TICK + 0.0
        out[i, _VELOCITY] = np.rint(velocity / VELOCITY_UNIT) * VELOCITY_UNIT + 0.0
        out[i, _LOAD] = np.rint(load * LOAD_COUNTS) / LOAD_COUNTS + 0.0
        out[i, _TEMPERATURE] = np.rint(temperature) + 0.0
        out[i, _VOLTAGE] = np.rint(volts * VOLTAGE_COUNTS) / VOLTAGE_COUNTS + 0.0
