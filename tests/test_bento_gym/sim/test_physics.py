"""Physics of the arm, in the manner of dm_control's kinova test: drive each servo and check."""

import mujoco
import numpy as np
import pytest

from bento_gym.arm import (
    BIN_SHOULDER,
    CONTROL_HZ,
    DROP_ELBOW,
    FRAME_SKIP,
    HOME,
    PICK_ELBOW,
    goal_to_action,
)
from bento_gym.envs.sorting import SortingEnv
from bento_gym.signals import JOINT_RANGES, JOINTS

TARGETS = {
    "shoulder": 0.3,
    "elbow": 0.2,
    "wrist_rotation": 0.6,
    "wrist_flexion": -0.4,
    "gripper": 0.3,
}


@pytest.fixture
def env():
    env = SortingEnv(n_trials=1, trial_timeout=1e6)
    env.reset(seed=0)
    yield env
    env.close()


def test_model_runs_at_30_hz_and_matches_the_joint_ranges(env):
    assert env.model.opt.timestep * FRAME_SKIP == pytest.approx(1 / CONTROL_HZ, rel=1e-12)
    assert env.dt == pytest.approx(1 / 30)
    for i, joint in enumerate(JOINTS):
        np.testing.assert_allclose(env.model.jnt_range[i], JOINT_RANGES[joint], atol=1e-6)
        np.testing.assert_allclose(env.model.actuator_ctrlrange[i], JOINT_RANGES[joint], atol=1e-6)


@pytest.mark.parametrize("j", range(5), ids=JOINTS)
def test_each_servo_tracks_its_target(env, j):
    goal = HOME.copy()
    goal[j] = TARGETS[JOINTS[j]]
    for _ in range(3 * CONTROL_HZ):
        env.step(goal_to_action(goal))
    m, d = env.model, env.data
    # At rest the servo's spring balances gravity up to its friction: the error that leaves.
    kp = m.actuator_gainprm[j, 0]
    tolerance = (abs(d.qfrc_bias[j]) + m.dof_frictionloss[j]) / kp + 1e-3
    assert abs(d.qpos[j] - goal[j]) <= tolerance
    assert abs(d.qpos[j] - HOME[j]) > 0.1  # it moved
    reading = env.readings[5 * j]
    assert abs(reading - d.qpos[j]) <= 3 * 2 * np.pi / 4096  # encoder within a few ticks


@pytest.mark.parametrize("j", range(5), ids=JOINTS)
@pytest.mark.parametrize("end", [0, 1], ids=["lower", "upper"])
def test_each_servo_stops_at_its_joint_limit(env, j, end):
    action = goal_to_action(HOME)
    action[j] = (-1.0, 1.0)[end]
    stall = env.model.actuator_forcerange[j, 1]
    env.data.qfrc_applied[j] = (-1, 1)[end] * stall  # a hand pushing past the limit too
    for _ in range(2 * CONTROL_HZ):
        env.step(action)
    limit = env.model.jnt_range[j, end]
    overshoot = (env.data.qpos[j] - limit) * (-1, 1)[end]
    assert overshoot < 0.03  # the soft limit gives way by under 2 degrees
    assert abs(env.data.qpos[j] - limit) < 0.05


@pytest.mark.parametrize("j", range(5), ids=JOINTS)
def test_each_servo_saturates_at_its_torque_limit(env, j):
    lo, hi = JOINT_RANGES[JOINTS[j]]
    far = 1.0 if hi - HOME[j] > HOME[j] - lo else -1.0
    action = goal_to_action(HOME)
    action[j] = far
    env.step(action)
    m, d = env.model, env.data
    demanded = m.actuator_gainprm[j, 0] * (d.ctrl[j] - d.qpos[j])
    limit = m.actuator_forcerange[j, 1]
    assert abs(demanded) > limit
    assert d.actuator_force[j] == pytest.approx(np.sign(demanded) * limit)
    assert env.readings[5 * j + 2] == pytest.approx(np.sign(demanded), abs=0.02)  # load +-1


def test_twice_the_range_is_clipped_like_the_range():
    a, b = SortingEnv(n_trials=1), SortingEnv(n_trials=1)
    a.reset(seed=1)
    b.reset(seed=1)
    action = np.array([1.0, -1.0, 1.0, -1.0, 1.0], dtype=np.float32)
    for _ in range(10):
        a.step(action)
        b.step(2 * action)
    assert np.array_equal(a.data.qpos, b.data.qpos)
    ends = [JOINT_RANGES[j][k] for j, k in zip(JOINTS, (1, 0, 1, 0, 1), strict=True)]
    np.testing.assert_allclose(a.data.ctrl, ends, atol=1e-6)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_action_is_an_error(env, bad):
    action = np.zeros(5, dtype=np.float32)
    action[2] = bad
    with pytest.raises(ValueError, match="finite"):
        env.step(action)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(4))


def _grasp_point(env, shoulder, elbow):
    d = mujoco.MjData(env.model)
    d.qpos[:5] = [shoulder, elbow, 0.0, -elbow, 1.0]
    mujoco.mj_kinematics(env.model, d)
    return d.site("grasp").xpos.copy()


def test_layout_matches_the_operator_poses(env):
    # The object starts where the pads close at the pick pose; each bin lies under the pads at
    # its drop pose.
    start = env.data.body("object").xpos
    np.testing.assert_allclose(_grasp_point(env, HOME[0], PICK_ELBOW), start, atol=2e-3)
    for name, shoulder in BIN_SHOULDER.items():
        xy = _grasp_point(env, shoulder, DROP_ELBOW)[:2]
        np.testing.assert_allclose(xy, env.model.body(f"bin_{name}").pos[:2], atol=2e-3)


@pytest.mark.parametrize("j", [1, 3], ids=["elbow", "wrist_flexion"])
def test_heaviest_object_is_within_the_servos_limits(env, j):
    # Arm level (the longest lever), heaviest object at the grasp point: the static torque the
    # servo must hold is gravity on the arm plus the object's weight times its lever.
    from bento_gym.arm import OBJECTS, SERVOS

    d = mujoco.MjData(env.model)
    d.qpos[:5] = [0.0, 0.0, 0.0, 0.0, 1.0]
    mujoco.mj_forward(env.model, d)
    arm = abs(d.qfrc_bias[j])
    axis = d.xanchor[env.model.jnt_bodyid[j]]
    lever = np.linalg.norm((d.site("grasp").xpos - axis)[:2])
    heavy = max(o.mass for o in OBJECTS.values())
    assert arm + heavy * 9.81 * lever < 0.5 * SERVOS[j].stall_torque
    assert len({o.mass for o in OBJECTS.values()}) == 3
