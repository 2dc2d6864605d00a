"""Dynamixel-like sensor readings of the five servos, as the Bento Arm software reads them.

Per servo and control step: position quantised to the 12-bit encoder, velocity at the
Present Speed resolution, load as the signed fraction of maximum torque inferred from the
actuator's output, temperature from a two-node (winding, case) thermal model heated by the
copper loss of the servo's current, and the supply voltage sagging with the total current.
Noise comes only from the generator passed in (the env's seeded one).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bento_gym.arm import TICK, VELOCITY_UNIT, ServoSpec

__all__ = ["LOAD_UNIT", "VOLTAGE_UNIT", "ServoSensors"]

LOAD_UNIT: float = 0.001  # Present Load: ~0.1 % of maximum torque per count [EM]
VOLTAGE_UNIT: float = 0.1  # Present Voltage: 0.1 V per unit [EM]

SUPPLY_VOLTAGE = 12.0  # nominal supply [EM]
SUPPLY_RESISTANCE = 0.25  # ohm, supply and harness shared by all servos [EST]
LEAD_RESISTANCE = 0.05  # ohm, each servo's own lead [EST]
IDLE_CURRENT = 0.05  # A per servo, electronics only, does not heat the winding [EST]

# Noise standard deviations in sensor units [EST]: the lab's software treats +-9 load counts
# as noise; the encoder and the speed reading flicker by about one unit.
POSITION_NOISE = 0.4 * TICK
VELOCITY_NOISE = 1.0 * VELOCITY_UNIT
LOAD_NOISE = 3.0 * LOAD_UNIT
VOLTAGE_NOISE = 0.03
TEMPERATURE_NOISE = 0.05


def _quantise(x: np.ndarray, unit: float) -> np.ndarray:
    return np.round(x / unit) * unit + 0.0  # + 0.0 turns -0.0 into 0.0


class ServoSensors:
    """Sensor model of a chain of servos; :meth:`read` returns one reading per servo.

    Args:
        servos: The servos' specifications, one per joint.
        force_limits: Each actuator's maximum torque (N m), the denominator of the load.
        ambient: Ambient temperature, deg C.
        noise: Scale of every noise term (0 gives noiseless, still quantised readings).
    """

    def __init__(
        self,
        servos: Sequence[ServoSpec],
        force_limits: np.ndarray,
        ambient: float = 25.0,
        noise: float = 1.0,
    ) -> None:
        if not np.isfinite(ambient) or not -5.0 <= ambient <= 60.0:
            raise ValueError(f"ambient must be in [-5, 60] deg C, got {ambient}")
        if not np.isfinite(noise) or noise < 0.0:
            raise ValueError(f"noise must be a finite scale >= 0, got {noise}")
        self.ambient = float(ambient)
        self.noise = float(noise)
        self._force_limits = np.asarray(force_limits, dtype=np.float64)
        self._stall_current = np.array([s.stall_current for s in servos])
        self._stall_torque = np.array([s.stall_torque for s in servos])
        self._resistance = np.array([s.winding_resistance for s in servos])
        self._r_wc = np.array([s.r_winding_case for s in servos])
        self._r_ca = np.array([s.r_case_ambient for s in servos])
        self._c_w = np.array([s.tau_winding / s.r_winding_case for s in servos])
        self._c_c = np.array([s.tau_case / s.r_case_ambient for s in servos])
        self.winding = np.full(len(servos), self.ambient)
        self.case = np.full(len(servos), self.ambient)
        self.current = np.zeros(len(servos))

    def reset(self) -> None:
        """Cool every servo to ambient."""
        self.winding[:] = self.ambient
        self.case[:] = self.ambient
        self.current[:] = 0.0

    def read(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        force: np.ndarray,
        dt: float,
        rng: np.random.Generator,
        out: np.ndarray,
    ) -> np.ndarray:
        """Advance the thermal model by ``dt`` and write one reading per servo into ``out``.

        Args:
            qpos: Joint angles, rad.
            qvel: Joint velocities, rad/s.
            force: Actuator torques, N m.
            dt: Time since the previous reading, s.
            rng: The generator all noise is drawn from.
            out: A (n_servos, 5) array: position, velocity, load, temperature, voltage.

        Returns:
            ``out``.
        """
        # Current follows torque (I = I_stall * tau / tau_stall); copper loss heats the winding.
        self.current = self._stall_current * np.abs(force) / self._stall_torque
        heat = self.current**2 * self._resistance
        flow = (self.winding - self.case) / self._r_wc
        self.winding += dt * (heat - flow) / self._c_w
        self.case += dt * (flow - (self.case - self.ambient) / self._r_ca) / self._c_c
        total = float(self.current.sum()) + IDLE_CURRENT * self.current.size
        volts = SUPPLY_VOLTAGE - SUPPLY_RESISTANCE * total - LEAD_RESISTANCE * self.current

        noise = rng.standard_normal((5, self.current.size)) * self.noise
        out[:, 0] = _quantise(qpos + POSITION_NOISE * noise[0], TICK)
        out[:, 1] = _quantise(qvel + VELOCITY_NOISE * noise[1], VELOCITY_UNIT)
        load = force / self._force_limits + LOAD_NOISE * noise[2]
        out[:, 2] = _quantise(np.clip(load, -1.0, 1.0), LOAD_UNIT)
        out[:, 3] = np.round(self.case + TEMPERATURE_NOISE * noise[3])
        out[:, 4] = _quantise(volts + VOLTAGE_NOISE * noise[4], VOLTAGE_UNIT)
        return out
