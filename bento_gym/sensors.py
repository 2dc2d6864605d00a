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

from bento_gym.arm import TICK, VELOCITY_UNIT, ServoSpec

__all__ = ["LOAD_UNIT", "VOLTAGE_UNIT", "ServoSensors"]

_LOAD_COUNTS = 1000.0  # Present Load: ~0.1 % of maximum torque per count [EM]
_VOLTAGE_COUNTS = 10.0  # Present Voltage: 0.1 V per unit [EM]
LOAD_UNIT: float = 1.0 / _LOAD_COUNTS
VOLTAGE_UNIT: float = 1.0 / _VOLTAGE_COUNTS

SUPPLY_VOLTAGE = 12.0  # nominal supply [EM]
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
        # The kernel's parameters, one column per servo. Rows: force limit, stall current, stall
        # torque, winding resistance, R winding-case, R case-ambient, C winding, C case, then
        # the noise scale of position, velocity, load, temperature, voltage, then dt, ambient.
        n = len(servos)
        noise_sd = [POSITION_NOISE, VELOCITY_NOISE, LOAD_NOISE, TEMPERATURE_NOISE, VOLTAGE_NOISE]
        self._params = np.array(
            [
                np.asarray(force_limits, dtype=np.float64),
                [s.stall_current for s in servos],
                [s.stall_torque for s in servos],
                [s.winding_resistance for s in servos],
                [s.r_winding_case for s in servos],
                [s.r_case_ambient for s in servos],
                [s.tau_winding / s.r_winding_case for s in servos],
                [s.tau_case / s.r_case_ambient for s in servos],
                *([self.noise * sd] * n for sd in noise_sd),
                [float(dt)] * n,
                [self.ambient] * n,
            ]
        )
        # Rows: winding temperature, case temperature (deg C), current (A).
        self.state = np.zeros((3, n))
        self.reset()

    @property
    def winding(self) -> np.ndarray:
        """Winding temperatures, deg C."""
        return self.state[0]

    @property
    def case(self) -> np.ndarray:
        """Case temperatures, deg C (what the servo reports, in whole degrees)."""
        return self.state[1]

    @property
    def current(self) -> np.ndarray:
        """Currents drawn at the last reading, A."""
        return self.state[2]

    def reset(self) -> None:
        """Cool every servo to ambient."""
        self.state[:2] = self.ambient
        self.state[2] = 0.0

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
        if out.shape != (n, 5) or len(qpos) < n or len(qvel) < n or len(force) != n:
            raise ValueError(f"read: qpos, qvel need >= {n} entries, force {n}, out ({n}, 5)")
        _read(qpos, qvel, force, rng.standard_normal((n, 5)), self._params, self.state, out)
        return out


# Numba's cache ignores NUMBA_BOUNDSCHECK: never load unchecked code when checks are asked for.
@numba.njit(cache=not numba.config.BOUNDSCHECK, nogil=True)
def _read(qpos, qvel, force, noise, params, state, out):
    n = state.shape[1]
    dt = params[13, 0]
    ambient = params[14, 0]
    total = IDLE_CURRENT * n
    for i in range(n):
        # Current follows torque (I = I_stall tau / tau_stall); copper loss heats the winding.
        current = params[1, i] * abs(force[i]) / params[2, i]
        state[2, i] = current
        total += current
        flow = (state[0, i] - state[1, i]) / params[4, i]
        state[0, i] += dt * (current * current * params[3, i] - flow) / params[6, i]
        loss = (state[1, i] - ambient) / params[5, i]
        state[1, i] += dt * (flow + ELECTRONICS_HEAT - loss) / params[7, i]
    bus = SUPPLY_VOLTAGE - SUPPLY_RESISTANCE * total
    for i in range(n):
        position = qpos[i] + params[8, i] * noise[i, 0]
        velocity = qvel[i] + params[9, i] * noise[i, 1]
        load = min(max(force[i] / params[0, i] + params[10, i] * noise[i, 2], -1.0), 1.0)
        volts = bus - LEAD_RESISTANCE * state[2, i] + params[12, i] * noise[i, 4]
        # Whole units (+ 0.0 turns -0.0 into 0.0); load and voltage divide by their integer
        # counts per unit, so a reading is the float nearest its decimal value (11.1 V).
        out[i, 0] = np.rint(position / TICK) * TICK + 0.0
        out[i, 1] = np.rint(velocity / VELOCITY_UNIT) * VELOCITY_UNIT + 0.0
        out[i, 2] = np.rint(load * _LOAD_COUNTS) / _LOAD_COUNTS + 0.0
        out[i, 3] = np.rint(state[1, i] + params[11, i] * noise[i, 3]) + 0.0
        out[i, 4] = np.rint(volts * _VOLTAGE_COUNTS) / _VOLTAGE_COUNTS + 0.0
