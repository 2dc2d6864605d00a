import numpy as np
import pytest

from bento_gym import SENSOR_SUBSETS, SIGNALS
from bento_gym.arm import SERVOS
from bento_gym.servos import JOINT_SERVOS
from bento_gym.signals import JOINTS, SIGNAL_BOUNDS


def test_twenty_five_unique_signals():
    assert len(SIGNALS) == 25
    assert len(set(SIGNALS)) == 25


def test_subsets_are_the_papers():
    assert SENSOR_SUBSETS["2d"] == ("elbow_position", "elbow_load")
    assert len(SENSOR_SUBSETS["8d"]) == 8
    assert len(SENSOR_SUBSETS["12d"]) == 12
    assert set(SENSOR_SUBSETS["2d"]) < set(SENSOR_SUBSETS["8d"]) < set(SENSOR_SUBSETS["12d"])
    joints_12d = {name.rsplit("_", 1)[0] for name in SENSOR_SUBSETS["12d"]}
    assert joints_12d == {"elbow", "wrist_rotation", "wrist_flexion"}
    assert all(name in SIGNALS for name in SENSOR_SUBSETS["12d"])


def test_bounds_are_finite_ordered_and_physical():
    import math

    from bento_gym.signals import JOINT_RANGES, SIGNAL_BOUNDS, SIGNAL_UNITS, signal_bounds

    assert set(SIGNAL_BOUNDS) == set(SIGNALS) == set(SIGNAL_UNITS)
    for name, (low, high) in SIGNAL_BOUNDS.items():
        assert math.isfinite(low) and math.isfinite(high) and low < high, name
    # Positions: the joint range (ticks 1028-3073 for the shoulder) plus a small margin.
    low, high = SIGNAL_BOUNDS["shoulder_position"]
    assert JOINT_RANGES["shoulder"][0] == (1028 - 2048) * 2 * math.pi / 4096
    assert low < JOINT_RANGES["shoulder"][0] < JOINT_RANGES["shoulder"][1] < high < math.pi
    # Velocities: the no-load speed (MX-106 elbow: 45 rpm).
    assert SIGNAL_BOUNDS["elbow_velocity"] == (-45 * 2 * math.pi / 60, 45 * 2 * math.pi / 60)
    assert SIGNAL_BOUNDS["gripper_load"] == (-1.0, 1.0)
    lo, hi = signal_bounds(SENSOR_SUBSETS["2d"])
    assert list(lo) == [SIGNAL_BOUNDS["elbow_position"][0], -1.0]
    assert list(hi) == [SIGNAL_BOUNDS["elbow_position"][1], 1.0]


def test_resolve_sensors():
    import pytest

    from bento_gym.signals import resolve_sensors

    assert resolve_sensors("all") == SIGNALS
    assert resolve_sensors("12d") == SENSOR_SUBSETS["12d"]
    assert resolve_sensors("elbow_load") == ("elbow_load",)
    assert resolve_sensors(["gripper_load", "elbow_load"]) == ("gripper_load", "elbow_load")
    with pytest.raises(ValueError, match="distinct"):
        resolve_sensors(["elbow_load", "elbow_load"])
    with pytest.raises(ValueError, match="non-empty"):
        resolve_sensors([])
    with pytest.raises(TypeError, match="sensors"):
        resolve_sensors([1, 2])
    with pytest.raises(ValueError, match=r"'elbow'.*valid subsets"):
        resolve_sensors("elbow")


def test_velocity_bounds_are_the_servos_no_load_speeds():
    assert [s.model for s in SERVOS] == ["MX-64", "MX-106", "MX-28", "MX-28", "MX-28"]
    assert SERVOS == tuple(JOINT_SERVOS[j] for j in JOINTS)
    for joint, servo in zip(JOINTS, SERVOS, strict=True):
        rpm_to_rad_s = 2.0 * np.pi / 60.0
        assert SIGNAL_BOUNDS[f"{joint}_velocity"] == pytest.approx(
            (-servo.no_load_rpm * rpm_to_rad_s, servo.no_load_rpm * rpm_to_rad_s), rel=1e-15
        )
