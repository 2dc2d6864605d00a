"""The four observation wrappers on a tiny stub Box env (no simulator)."""

import gymnasium as gym
import numpy as np
import pytest

from representations import (
    KanervaCoding,
    RealValuedSelectiveKanervaCoding,
    SelectiveKanervaCoding,
    TileCoding,
)


class BoxEnv(gym.Env):
    """Random observations in a Box; info carries a step counter and the raw observation."""

    def __init__(self, low=(-1.0, 0.0, 2.0), high=(1.0, 5.0, 3.0), space=None):
        self.observation_space = space or gym.spaces.Box(
            np.array(low, dtype=np.float32), np.array(high, dtype=np.float32)
        )
        self.action_space = gym.spaces.Discrete(2)
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._obs(), {"t": self.t, "raw": self._last}

    def step(self, action):
        self.t += 1
        return self._obs(), 1.0, False, self.t >= 20, {"t": self.t, "raw": self._last}

    def _obs(self):
        # Sometimes outside the bounds, to exercise the coders' clipping.
        space = self.observation_space
        span = space.high - space.low
        self._last = space.low - 0.1 * span + 1.2 * span * self.np_random.random(space.shape)
        return self._last.astype(np.float32)


WRAPPERS = [
    (TileCoding, {"tiles": 4, "tilings": 8}),
    (TileCoding, {"tiles": (2, 3, 4), "tilings": 4, "memory": 64, "hashing": "modular"}),
    (KanervaCoding, {"n_prototypes": 500, "radius": 0.3, "seed": 1}),
    (SelectiveKanervaCoding, {"n_prototypes": 1000, "eta": 0.025, "seed": 2}),
    (RealValuedSelectiveKanervaCoding, {"n_prototypes": 400, "eta": 0.05, "seed": 3}),
]


@pytest.mark.parametrize(("wrapper", "kwargs"), WRAPPERS)
def test_observations_belong_to_the_declared_space_and_info_passes(wrapper, kwargs):
    env = wrapper(BoxEnv(), **kwargs)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert info["t"] == 0
    for t in range(1, 21):
        obs, _, _, truncated, info = env.step(0)
        assert env.observation_space.contains(obs)
        assert info["t"] == t
        expected = env.coder.encode(np.ravel(info["raw"].astype(np.float32)))
        if isinstance(obs, dict):
            assert np.array_equal(obs["indices"], expected[0])
            assert np.array_equal(obs["values"], expected[1])
        else:
            assert np.array_equal(obs, expected)
    assert truncated


@pytest.mark.parametrize(("wrapper", "kwargs"), WRAPPERS)
def test_constructor_args_are_recorded(wrapper, kwargs):
    env = wrapper(BoxEnv(), **kwargs)
    for key, value in kwargs.items():
        assert env._saved_kwargs[key] == value


@pytest.mark.parametrize(("wrapper", "kwargs"), WRAPPERS)
def test_bounds_come_from_the_box(wrapper, kwargs):
    env = wrapper(BoxEnv(low=(-3.0, 1.0, 0.0), high=(3.0, 2.0, 9.0)), **kwargs)
    assert np.array_equal(env.coder.low, [-3.0, 1.0, 0.0])
    assert np.array_equal(env.coder.high, [3.0, 2.0, 9.0])


def test_space_sizes_describe_the_output():
    tc = TileCoding(BoxEnv(), tiles=4, tilings=8)
    assert tc.observation_space.shape == (8,)
    assert tc.observation_space.high.max() == tc.coder.n_features - 1
    skc = SelectiveKanervaCoding(BoxEnv(), n_prototypes=1000, eta=0.025, seed=0)
    assert skc.observation_space.shape == (25,)
    real = RealValuedSelectiveKanervaCoding(BoxEnv(), n_prototypes=1000, eta=0.025, seed=0)
    assert real.observation_space["values"].low.min() == pytest.approx(1 / 25)


@pytest.mark.parametrize(("wrapper", "kwargs"), WRAPPERS)
def test_non_box_space_is_a_type_error(wrapper, kwargs):
    with pytest.raises(TypeError, match="Box"):
        wrapper(BoxEnv(space=gym.spaces.Discrete(3)), **kwargs)


@pytest.mark.parametrize(("wrapper", "kwargs"), WRAPPERS)
def test_infinite_bounds_are_a_value_error(wrapper, kwargs):
    with pytest.raises(ValueError, match="finite"):
        wrapper(BoxEnv(low=(-np.inf, 0.0, 0.0), high=(1.0, 1.0, np.inf)), **kwargs)
