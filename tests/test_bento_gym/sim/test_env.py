import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bento_gym
from bento_gym.envs.sorting import PHASES, SortingEnv, session_objects
from bento_gym.signals import SENSOR_SUBSETS, SIGNAL_BOUNDS, SIGNALS

SUBSETS = ["2d", "8d", "12d", "all", ["shoulder_position", "gripper_load", "elbow_voltage"]]


@pytest.mark.parametrize("sensors", SUBSETS, ids=str)
def test_check_env_passes_without_warnings(sensors):
    env = gym.make("BentoArm/Sorting-v0", sensors=sensors, n_trials=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    if isinstance(sensors, list):
        expected = sensors
    else:
        expected = list(SIGNALS) if sensors == "all" else list(SENSOR_SUBSETS[sensors])
    assert env.observation_space.shape == (len(expected),)
    np.testing.assert_array_equal(
        env.observation_space.low, [SIGNAL_BOUNDS[s][0] for s in expected]
    )
    assert np.all(np.isfinite(env.observation_space.high))
    env.close()


def test_namespaced_make_needs_no_import():
    env = gym.make("bento_gym:BentoArm/Sorting-v0", sensors="2d", n_trials=1)
    assert env.observation_space.shape == (2,)
    env.close()


@pytest.mark.parametrize("bad", ["elbow_positon", ["elbow_position", "shouldr_load"], "13d"])
def test_misspelt_sensor_names_it_and_lists_the_valid_ones(bad):
    with pytest.raises(ValueError) as info:
        gym.make("BentoArm/Sorting-v0", sensors=bad)
    message = str(info.value)
    wrong = bad if isinstance(bad, str) else bad[1]
    assert repr(wrong) in message
    assert "elbow_position" in message and "gripper_voltage" in message


def test_bad_kwargs():
    with pytest.raises(TypeError, match="sensors"):
        SortingEnv(sensors=3)
    with pytest.raises(ValueError, match="n_trials"):
        SortingEnv(n_trials=0)
    with pytest.raises(TypeError, match="n_trials"):
        SortingEnv(n_trials=2.5)


def test_observations_info_and_phases_along_a_trial():
    env = gym.make("BentoArm/Sorting-v0", sensors="12d", n_trials=1)
    operator = bento_gym.SortingOperator(seed=0)
    obs, info = env.reset(seed=0)
    phases = [info["phase"]]
    truncated, steps = False, 0
    while not truncated:
        obs, _, terminated, truncated, info = env.step(operator(obs, info))
        assert env.observation_space.contains(obs)
        assert not terminated
        if info["phase"] != phases[-1]:
            phases.append(info["phase"])
        steps += 1
    assert phases == list(PHASES)  # reach, grasp, carry, release, return, in order
    assert set(info["signals"]) == set(SIGNALS)
    assert info["trial"] == 0 and info["landed"] == info["object"]
    assert 9.0 < info["time"] < 13.5
    with pytest.raises(RuntimeError, match="reset"):
        env.step(operator(obs, info))
    env.close()


def test_session_objects_are_balanced_and_shuffled():
    rng = np.random.default_rng(0)
    objects = session_objects(90, rng)
    assert {o: objects.count(o) for o in set(objects)} == {"light": 30, "medium": 30, "heavy": 30}
    assert objects != session_objects(90, np.random.default_rng(1))
    counts = sorted(session_objects(16, rng).count(o) for o in ("light", "medium", "heavy"))
    assert counts == [5, 5, 6]


def test_render_rgb_array_headless():
    env = gym.make("BentoArm/Sorting-v0", n_trials=1, render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    env.close()


def test_import_is_cheap():
    code = "import sys, bento_gym; print(sorted({'mujoco', 'pandas', 'numba'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_simulation_benchmark_reports_a_speed():
    import os

    from bento_gym.bench import simulation

    cores = os.sched_getaffinity(0)
    try:
        result = simulation.run(quick=True)  # pins this process to one core
    finally:
        os.sched_setaffinity(0, cores)
    assert result["speed_x"] > 0 and result["target_x"] == 100.0
    assert all(r["simulated_s"] > 20 for r in result["runs"])
    assert "x real time" in simulation.report(result)


def test_env_pickles_with_its_arguments():
    import pickle

    env = SortingEnv(sensors="8d", n_trials=3, noise=0.5)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.sensors == SENSOR_SUBSETS["8d"] and clone.n_trials == 3
    a, _ = env.reset(seed=9)
    b, _ = clone.reset(seed=9)
    np.testing.assert_array_equal(a, b)


def test_fused_step_path_matches_the_sensor_model_and_numpy():
    """The step's kernels against ServoSensors.read and plain NumPy, bit for bit."""
    import copy

    from bento_gym.arm import SERVOS
    from bento_gym.operator import SortingOperator
    from bento_gym.sensors import ServoSensors

    env = SortingEnv(sensors="12d", n_trials=1)
    obs, info = env.reset(seed=5)
    m = env.model
    reference = ServoSensors(SERVOS, m.actuator_forcerange[:, 1].copy(), env.dt)
    reference.state[:] = env._sensors.state
    select = [SIGNALS.index(s) for s in SENSOR_SUBSETS["12d"]]
    low, high = env.observation_space.low, env.observation_space.high
    centre = m.actuator_ctrlrange.mean(axis=1)
    half = 0.5 * (m.actuator_ctrlrange[:, 1] - m.actuator_ctrlrange[:, 0])
    operator, rng = SortingOperator(seed=5), np.random.default_rng(1)
    out = np.empty((5, 5))
    for step in range(400):
        action = operator(obs, info)
        if step % 7 == 0:  # also actions beyond [-1, 1], and float64 ones
            action = rng.uniform(-1.5, 1.5, 5)
        generator = copy.deepcopy(env.np_random)
        obs, _, _, _, info = env.step(action)
        expected_ctrl = centre + half * np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        np.testing.assert_array_equal(env.data.ctrl, expected_ctrl)
        d = env.data
        reference.read(d.qpos, d.qvel, d.actuator_force, generator, out)
        np.testing.assert_array_equal(env.readings, out.reshape(-1))
        np.testing.assert_array_equal(obs, np.clip(out.reshape(-1)[select], low, high))
        assert generator.bit_generator.state == env.np_random.bit_generator.state
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0, 0.0], dtype=np.float32))
    np.testing.assert_array_equal(env.data.ctrl, expected_ctrl)  # nothing written


def test_noise_drawn_in_blocks_leaves_the_generator_as_per_step_draws():
    from gymnasium.utils import seeding

    from bento_gym.operator import SortingOperator

    env = SortingEnv(sensors="all", n_trials=2)
    obs, info = env.reset(seed=11)
    operator = SortingOperator(seed=11)
    steps = 150  # more than two blocks, not a multiple of one
    for _ in range(steps):
        obs, _, _, _, info = env.step(operator(obs, info))
    # Per-step draws: the session's shuffle, then one (5, 5) draw per reading (reset + steps).
    reference, _ = seeding.np_random(11)
    session_objects(2, reference)
    for _ in range(1 + steps):
        reference.standard_normal((5, 5))
    assert env.np_random.bit_generator.state == reference.bit_generator.state
    env.reset()  # no seed: the next session continues the generator
    assert env._objects == session_objects(2, reference)
    reference.standard_normal((5, 5))  # the new session's first reading
    assert env.np_random.bit_generator.state == reference.bit_generator.state
