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
# Rows of the kernel's table, one column per servo (one array: a kernel call passes it at once).
# Parameters: force limit (N m), stall current (A), stall torque (N m), winding resistance
# (ohm), thermal resistances winding-case and case-ambient (K/W), heat capacities of winding and
# case (J/K); the noise standard deviation of each quantity, dt (s) and ambient (deg C), the same
# in every column. Then the state: winding and case temperature (deg C), current (A).
_ROWS = (
    _FORCE_LIMIT, _STALL_CURRENT, _STALL_TORQUE, _RESISTANCE, _R_WINDING_CASE, _R_CASE_AMBIENT,
    _C_WINDING, _C_CASE,
    _POSITION_SD, _VELOCITY_SD, _LOAD_SD, _TEMPERATURE_SD, _VOLTAGE_SD, _DT, _AMBIENT,
    _WINDING, _CASE, _CURRENT,
) = range(18)  # fmt: skip
N_ROWS = len(_ROWS)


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
        table = np.empty((N_ROWS, n))
        table[_FORCE_LIMIT] = np.asarray(force_limits, dtype=np.float64)
        table[_STALL_CURRENT] = [s.stall_current for s in servos]
        table[_STALL_TORQUE] = [s.stall_torque for s in servos]
        table[_RESISTANCE] = [s.winding_resistance for s in servos]
        table[_R_WINDING_CASE] = [s.r_winding_case for s in servos]
        table[_R_CASE_AMBIENT] = [s.r_case_ambient for s in servos]
        table[_C_WINDING] = [s.tau_winding / s.r_winding_case for s in servos]
        table[_C_CASE] = [s.tau_case / s.r_case_ambient for s in servos]
        table[_POSITION_SD] = self.noise * POSITION_NOISE
        table[_VELOCITY_SD] = self.noise * VELOCITY_NOISE
        table[_LOAD_SD] = self.noise * LOAD_NOISE
        table[_TEMPERATURE_SD] = self.noise * TEMPERATURE_NOISE
        table[_VOLTAGE_SD] = self.noise * VOLTAGE_NOISE
        table[_DT] = self.dt
        table[_AMBIENT] = self.ambient
        self._table = table
        self.state = table[_WINDING : _CURRENT + 1]
        """The thermal state, a view of the kernel's table: rows winding, case, current."""
        self.reset()

    @property
    def winding(self) -> np.ndarray:
        """Winding temperatures, deg C."""
        return self._table[_WINDING]

    @property
    def case(self) -> np.ndarray:
        """Case temperatures, deg C (what the servo reports, in whole degrees)."""
        return self._table[_CASE]

    @property
    def current(self) -> np.ndarray:
        """Currents drawn at the last reading, A."""
        return self._table[_CURRENT]

    @property
    def table(self) -> np.ndarray:
        """The kernel's table (parameters, then :attr:`state`): ``table`` of :func:`read_servos`.

        For callers that fuse a reading into a kernel of their own; :meth:`reset` acts on it.
        """
        return self._table

    def reset(self) -> None:
        """Cool every servo to ambient."""
        self._table[_WINDING] = self.ambient
        self._table[_CASE] = self.ambient
        self._table[_CURRENT] = 0.0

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
        read_servos(qpos, qvel, force, noise, self._table, out)
        return out


@numba.njit(cache=CACHE, nogil=True)
def read_servos(qpos, qvel, force, noise, table, out):
    """The kernel of :meth:`ServoSensors.read`, without its checks; callable from other kernels.

    ``noise`` holds standard normal draws shaped like ``out``; ``table`` is
    :attr:`ServoSensors.table` (the rows named in this module).
    """
    n = out.shape[0]
    dt = table[_DT, 0]
    ambient = table[_AMBIENT, 0]
    total = IDLE_CURRENT * n
    for i in range(n):
        # Current follows torque (I = I_stall tau / tau_stall); copper loss heats the winding.
        current = table[_STALL_CURRENT, i] * abs(force[i]) / table[_STALL_TORQUE, i]
        table[_CURRENT, i] = current
        total += current
        flow = (table[_WINDING, i] - table[_CASE, i]) / table[_R_WINDING_CASE, i]
        heat = current * current * table[_RESISTANCE, i]
        table[_WINDING, i] += dt * (heat - flow) / table[_C_WINDING, i]
        loss = (table[_CASE, i] - ambient) / table[_R_CASE_AMBIENT, i]
        table[_CASE, i] += dt * (flow + ELECTRONICS_HEAT - loss) / table[_C_CASE, i]
    bus = SUPPLY_VOLTAGE - SUPPLY_RESISTANCE * total
    for i in range(n):
        position = qpos[i] + table[_POSITION_SD, i] * noise[i, _POSITION]
        velocity = qvel[i] + table[_VELOCITY_SD, i] * noise[i, _VELOCITY]
        load = force[i] / table[_FORCE_LIMIT, i] + table[_LOAD_SD, i] * noise[i, _LOAD]
        load = min(max(load, -1.0), 1.0)
        temperature = table[_CASE, i] + table[_TEMPERATURE_SD, i] * noise[i, _TEMPERATURE]
        sag = LEAD_RESISTANCE * table[_CURRENT, i]
        volts = bus - sag + table[_VOLTAGE_SD, i] * noise[i, _VOLTAGE]
        # Whole units (+ 0.0 turns -0.0 into 0.0); load and voltage divide by their integer
        # counts per unit, so a reading is the float nearest its decimal value (11.1 V).
        out[i, _POSITION] = np.rint(position / TICK) * TICK + 0.0
        out[i, _VELOCITY] = np.rint(velocity / VELOCITY_UNIT) * VELOCITY_UNIT + 0.0
        out[i, _LOAD] = np.rint(load * LOAD_COUNTS) / LOAD_COUNTS + 0.0
        out[i, _TEMPERATURE] = np.rint(temperature) + 0.0
        out[i, _VOLTAGE] = np.rint(volts * VOLTAGE_COUNTS) / VOLTAGE_COUNTS + 0.0
