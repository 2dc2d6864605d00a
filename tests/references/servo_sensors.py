"""Plain NumPy servo sensor model: one reading of every servo, written from the formulas."""

import numpy as np

from bento_gym import sensors as S
from bento_gym.servos import SUPPLY_VOLTAGE, TICK, VELOCITY_UNIT


def read_reference(
    servos, force_limits, dt, ambient, noise_scale, winding, case, qpos, qvel, force, noise
):
    """Return (readings (n, 5), winding, case, current) after one step of ``dt``."""
    n = len(servos)
    stall_current = np.array([s.stall_current for s in servos])
    stall_torque = np.array([s.stall_torque for s in servos])
    resistance = np.array([SUPPLY_VOLTAGE / s.stall_current for s in servos])
    r_wc = np.array([s.r_winding_case for s in servos])
    r_ca = np.array([s.r_case_ambient for s in servos])
    c_w = np.array([s.tau_winding for s in servos]) / r_wc
    c_c = np.array([s.tau_case for s in servos]) / r_ca

    current = stall_current * np.abs(force) / stall_torque
    heat = current**2 * resistance
    flow = (winding - case) / r_wc
    new_winding = winding + dt * (heat - flow) / c_w
    new_case = case + dt * (flow + S.ELECTRONICS_HEAT - (case - ambient) / r_ca) / c_c
    bus = S.SUPPLY_VOLTAGE - S.SUPPLY_RESISTANCE * (current.sum() + S.IDLE_CURRENT * n)

    sd = noise_scale * np.array(
        [S.POSITION_NOISE, S.VELOCITY_NOISE, S.LOAD_NOISE, S.TEMPERATURE_NOISE, S.VOLTAGE_NOISE]
    )
    out = np.empty((n, 5))
    out[:, 0] = np.round((qpos + sd[0] * noise[:, 0]) / TICK) * TICK
    out[:, 1] = np.round((qvel + sd[1] * noise[:, 1]) / VELOCITY_UNIT) * VELOCITY_UNIT
    load = np.clip(force / force_limits + sd[2] * noise[:, 2], -1.0, 1.0)
    out[:, 2] = np.round(load * 1000) / 1000
    out[:, 3] = np.round(new_case + sd[3] * noise[:, 3])
    volts = bus - S.LEAD_RESISTANCE * current + sd[4] * noise[:, 4]
    out[:, 4] = np.round(volts * 10) / 10
    return out + 0.0, new_winding, new_case, current
