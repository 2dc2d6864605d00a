import numpy as np
import pytest

from bento_gym import SortingOperator
from bento_gym.arm import BIN_SHOULDER, HOME, action_to_goal


def _info(trial, t, bin_name="medium"):
    return {"trial": trial, "trial_time": t, "bin_shoulder": BIN_SHOULDER[bin_name]}


def _trajectory(operator, trial, bin_name="medium", seconds=14.0):
    steps = np.arange(int(seconds * 30)) / 30
    return np.array([action_to_goal(operator(None, _info(trial, t, bin_name))) for t in steps])


def test_same_seed_same_actions_other_seed_other_actions():
    a, b, c = SortingOperator(seed=3), SortingOperator(seed=3), SortingOperator(seed=4)
    ta, tb, tc = (_trajectory(op, 0) for op in (a, b, c))
    assert np.array_equal(ta, tb)
    assert not np.allclose(ta, tc)


def test_no_two_trials_alike_and_each_goes_home():
    operator = SortingOperator(seed=0)
    trials = [_trajectory(operator, i) for i in range(5)]
    for i in range(5):
        np.testing.assert_allclose(trials[i][0], HOME, atol=1e-6)  # starts at the start pose
        np.testing.assert_allclose(trials[i][-1], HOME, atol=1e-6)  # and returns to it
        for j in range(i):
            assert not np.allclose(trials[i], trials[j])


@pytest.mark.parametrize("bin_name", list(BIN_SHOULDER))
def test_the_shoulder_swings_to_the_objects_bin(bin_name):
    trajectory = _trajectory(SortingOperator(seed=1), 0, bin_name)
    assert trajectory[:, 0].max() == pytest.approx(BIN_SHOULDER[bin_name], abs=1e-6)
    # The gripper closes (on the object) before the shoulder starts to swing.
    closed = np.argmax(trajectory[:, 4] < 0.7)
    swinging = np.argmax(trajectory[:, 0] > HOME[0] + 0.01)
    assert 0 < closed < swinging


def test_goals_are_smooth_and_within_the_ranges():
    trajectory = _trajectory(SortingOperator(seed=2), 0, "heavy")
    speed = np.abs(np.diff(trajectory, axis=0)) * 30
    assert speed.max() < 3.0  # rad/s: human-paced, below every servo's no-load speed
    actions = np.array([SortingOperator(seed=2)(None, _info(0, t)) for t in np.arange(300) / 30])
    assert actions.dtype == np.float32 and np.all(np.abs(actions) <= 1)


def test_info_without_the_envs_keys_is_a_clear_error():
    with pytest.raises(ValueError, match="'bin_shoulder'"):
        SortingOperator(seed=0)(None, {"trial": 0, "trial_time": 0.0})
