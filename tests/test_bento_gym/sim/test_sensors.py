import numpy as np
import pytest
from references.servo_sensors import read_reference

from bento_gym import sensors as S
from bento_gym.arm import HOME, SERVOS, TICK, VELOCITY_UNIT, goal_to_action
from bento_gym.envs.sorting import SortingEnv
from bento_gym.signals import JOINTS, SIGNALS

LIMITS = np.array([4.9, 8.9, 2.5, 2.5, 2.5])
DT = 1 / 30


@pytest.mark.parametrize("noise_scale", [0.0, 1.0, 3.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kernel_matches_reference(noise_scale, seed):
    rng = np.random.default_rng(seed)
    sensors = S.ServoSensors(SERVOS, LIMITS, DT, ambient=22.0, noise=noise_scale)
    sensors.state[0] = 22.0 + rng.uniform(0, 30, 5)  # winding hotter than case
    sensors.state[1] = 22.0 + rng.uniform(0, 10, 5)
    winding, case = sensors.winding.copy(), sensors.case.copy()
    qpos = rng.uniform(-1.5, 1.5, 5)
    qvel = rng.uniform(-3, 3, 5)
    force = rng.uniform(-1.2, 1.2, 5) * LIMITS  # includes saturated loads beyond +-1
    out = np.empty((5, 5))
    sensors.read(qpos, qvel, force, np.random.default_rng(seed + 100), out)
    noise = np.random.default_rng(seed + 100).standard_normal((5, 5))
    expected, w, c, current = read_reference(
        SERVOS, LIMITS, DT, 22.0, noise_scale, winding, case, qpos, qvel, force, noise
    )
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sensors.winding, w, rtol=1e-13)
    np.testing.assert_allclose(sensors.case, c, rtol=1e-13)
    np.testing.assert_allclose(sensors.current, current, rtol=1e-13)


def test_readings_are_quantised():
    rng = np.random.default_rng(3)
    sensors = S.ServoSensors(SERVOS, LIMITS, DT)
    out = np.empty((5, 5))
    for _ in range(50):
        sensors.read(rng.uniform(-1, 1, 5), rng.uniform(-2, 2, 5), rng.uniform(-2, 2, 5), rng, out)
        np.testing.assert_allclose(out[:, 0] / TICK, np.round(out[:, 0] / TICK), atol=1e-9)
        np.testing.assert_allclose(
            out[:, 1] / VELOCITY_UNIT, np.round(out[:, 1] / VELOCITY_UNIT), atol=1e-9
        )
        assert np.all(np.round(out[:, 2] * 1000) / 1000 == out[:, 2])
        assert np.all(np.abs(out[:, 2]) <= 1.0)
        assert np.all(out[:, 3] == np.round(out[:, 3]))
        assert np.all(np.round(out[:, 4] * 10) / 10 == out[:, 4])  # e.g. exactly 11.1


def test_bad_sensor_parameters():
    with pytest.raises(ValueError, match="ambient"):
        S.ServoSensors(SERVOS, LIMITS, DT, ambient=float("nan"))
    with pytest.raises(ValueError, match="noise"):
        S.ServoSensors(SERVOS, LIMITS, DT, noise=-1.0)
    with pytest.raises(ValueError, match="dt"):
        S.ServoSensors(SERVOS, LIMITS, 0.0)
    with pytest.raises(ValueError, match="force_limits"):
        S.ServoSensors(SERVOS, LIMITS[:3], DT)
    sensors = S.ServoSensors(SERVOS, LIMITS, DT)
    with pytest.raises(ValueError, match="out"):
        sensors.read(np.zeros(5), np.zeros(5), np.zeros(5), np.random.default_rng(0), np.zeros(5))


def _column(env, joint, quantity):
    return env.unwrapped.readings[SIGNALS.index(f"{joint}_{quantity}")]


def _hold(env, steps, torque=0.0):
    """Hold the current goal with an external torque on the elbow for ``steps`` steps."""
    action = goal_to_action(HOME)
    env.unwrapped.data.qfrc_applied[1] = torque
    temps, volts, loads, currents = [], [], [], []
    for _ in range(steps):
        env.step(action)
        temps.append(_column(env, "elbow", "temperature"))
        volts.append(_column(env, "elbow", "voltage"))
        loads.append(_column(env, "elbow", "load"))
        current = env.unwrapped.servo_current
        currents.append((current.sum(), current[1]))
    return np.array(temps), np.array(volts), np.array(loads), np.array(currents)


@pytest.fixture
def env():
    env = SortingEnv(n_trials=1, trial_timeout=1e6)
    env.reset(seed=0)
    yield env
    env.close()


def test_temperature_rises_under_load_and_falls_at_rest(env):
    rest_temps, rest_volts, _, rest_current = _hold(env, 30 * 10)
    # A hand pushing the forearm down with 4 N m for 60 s: the servo resists, heats up.
    hot, load_volts, loads, load_current = _hold(env, 30 * 60, torque=4.0)
    assert hot[-1] >= rest_temps[-1] + 2
    assert np.all(np.diff(hot) >= -1)  # whole degrees, noise flickers at most one degree
    assert np.median(loads) < -0.3  # resisting a downward push: negative load
    # The bus sags by the supply resistance times the extra current, the lead by its own.
    extra_total, extra_elbow = np.median(load_current, axis=0) - np.median(rest_current, axis=0)
    sag = S.SUPPLY_RESISTANCE * extra_total + S.LEAD_RESISTANCE * extra_elbow
    assert np.median(rest_volts) - np.median(load_volts) == pytest.approx(sag, abs=0.1)
    assert sag > 0.2


def _run(sensors, forces, steps):
    rng = np.random.default_rng(0)
    out = np.empty((5, 5))
    zeros = np.zeros(5)
    temps = []
    for _ in range(steps):
        sensors.read(zeros, zeros, forces, rng, out)
        temps.append(out[:, 3].copy())
    return np.array(temps)


def test_thermal_model_heats_under_torque_and_cools_at_rest():
    loaded, idle = (S.ServoSensors(SERVOS, LIMITS, DT, ambient=25.0, noise=0.0) for _ in range(2))
    torque = np.array([0.0, 4.0, 0.0, 0.0, 0.0])  # the elbow holds 4 N m, the others nothing
    hot = _run(loaded, torque, 30 * 120)
    warm = _run(idle, np.zeros(5), 30 * 120)
    assert loaded.winding[1] > loaded.case[1] > idle.case[1] > 25.0
    assert hot[-1, 1] >= warm[-1, 1] + 2  # sustained load heats beyond the electronics alone
    np.testing.assert_array_equal(hot[:, [0, 2, 3, 4]], warm[:, [0, 2, 3, 4]])
    assert np.all(np.diff(hot[:, 1]) >= 0)
    # At rest a hot servo cools toward the equilibrium of its electronics' heat.
    equilibrium = 25.0 + S.ELECTRONICS_HEAT * SERVOS[1].r_case_ambient
    cool = _run(loaded, np.zeros(5), 30 * 1200)
    assert cool[-1, 1] <= cool[:, 1].max() - 1
    assert equilibrium - 1 <= cool[-1, 1] < cool[:, 1].max()
    assert np.all(np.diff(cool[np.argmax(cool[:, 1]) :, 1]) <= 0)


def test_readings_follow_the_seed():
    a, b, c = (SortingEnv(n_trials=1) for _ in range(3))
    obs = [e.reset(seed=s)[0] for e, s in ((a, 5), (b, 5), (c, 6))]
    action = np.zeros(5, dtype=np.float32)
    for _ in range(20):
        obs = [e.step(action)[0] for e in (a, b, c)]
    assert np.array_equal(obs[0], obs[1])
    assert not np.array_equal(obs[0], obs[2])


def test_noiseless_readings_are_exact_quantisations():
    env = SortingEnv(n_trials=1, noise=0.0)
    env.reset(seed=0)
    env.step(np.zeros(5, dtype=np.float32))
    d = env.data
    readings = env.readings.reshape(len(JOINTS), 5)
    np.testing.assert_allclose(readings[:, 0], np.round(d.qpos[:5] / TICK) * TICK, atol=1e-12)
    limits = env.model.actuator_forcerange[:, 1]
    expected = np.round(np.clip(d.actuator_force / limits, -1, 1) * 1000) / 1000
    np.testing.assert_allclose(readings[:, 2], expected, atol=1e-12)
