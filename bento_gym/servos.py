"""The Bento Arm's Dynamixel servos: datasheet, thermal constants and sensor units, in one place.

Every number names its source: [EM] the ROBOTIS e-manual, [EST] an estimate (placeholder for
proper system identification). The arm (:mod:`bento_gym.arm`), the signal bounds
(:mod:`bento_gym.signals`) and the sensor model (:mod:`bento_gym.sensors`) import them from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "JOINT_SERVOS",
    "LOAD_COUNTS",
    "LOAD_UNIT",
    "OPERATING_TEMPERATURE",
    "OPERATING_VOLTAGE",
    "SUPPLY_VOLTAGE",
    "TICK",
    "VELOCITY_UNIT",
    "VOLTAGE_COUNTS",
    "VOLTAGE_UNIT",
    "ServoSpec",
]

SUPPLY_VOLTAGE: float = 12.0  # nominal supply, V; the datasheet values below are at 12 V [EM]
OPERATING_TEMPERATURE: tuple[float, float] = (-5.0, 80.0)  # deg C [EM]
OPERATING_VOLTAGE: tuple[float, float] = (10.0, 14.8)  # V [EM]

# Sensor units of the servos' registers [EM].
TICK: float = 2.0 * math.pi / 4096.0  # Present Position: 12-bit absolute encoder, rad
VELOCITY_UNIT: float = 0.114 * 2.0 * math.pi / 60.0  # Present Speed: 0.114 rpm per unit, rad/s
LOAD_COUNTS: float = 1000.0  # Present Load: ~0.1 % of maximum torque per count
VOLTAGE_COUNTS: float = 10.0  # Present Voltage: 0.1 V per unit
LOAD_UNIT: float = 1.0 / LOAD_COUNTS
VOLTAGE_UNIT: float = 1.0 / VOLTAGE_COUNTS


@dataclass(frozen=True)
class ServoSpec:
    """Datasheet and thermal constants of one Dynamixel servo at :data:`SUPPLY_VOLTAGE`.

    Attributes:
        model: Servo model name.
        stall_torque: Stall torque, N m [EM].
        stall_current: Stall current, A [EM].
        no_load_rpm: No-load speed, rpm [EM]; bounds the velocity reading.
        r_winding_case: Thermal resistance winding to case, K/W [EST].
        r_case_ambient: Thermal resistance case to ambient, K/W [EST].
        tau_winding: Thermal time constant of the winding, s [EST].
        tau_case: Thermal time constant of the case, s [EST].
    """

    model: str
    stall_torque: float
    stall_current: float
    no_load_rpm: float
    r_winding_case: float
    r_case_ambient: float
    tau_winding: float
    tau_case: float

    @property
    def winding_resistance(self) -> float:
        """Winding resistance, ohm: the supply voltage over the stall current."""
        return SUPPLY_VOLTAGE / self.stall_current

    @property
    def no_load_speed(self) -> float:
        """No-load speed, rad/s."""
        return self.no_load_rpm * 2.0 * math.pi / 60.0


_MX28 = ServoSpec("MX-28", 2.5, 1.4, 55.0, 4.0, 14.0, 25.0, 600.0)
_MX64 = ServoSpec("MX-64", 6.0, 4.1, 63.0, 3.0, 11.0, 30.0, 700.0)
_MX106 = ServoSpec("MX-106", 8.4, 5.2, 45.0, 2.5, 9.0, 35.0, 800.0)

JOINT_SERVOS: dict[str, ServoSpec] = {
    "shoulder": _MX64,
    "elbow": _MX106,
    "wrist_rotation": _MX28,
    "wrist_flexion": _MX28,
    "gripper": _MX28,
}
"""The servo driving each joint (the arm's bill of materials)."""
