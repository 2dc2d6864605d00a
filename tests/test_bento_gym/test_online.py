"""OnlineSKC: one fused compiled call per step, the same numbers as encode then step."""

import numpy as np
import pytest

from agents import TrueOnlineTD
from bento_gym.online import OnlineSKC
from representations import SelectiveKanervaCoder, TileCoder

RNG = np.random.default_rng(5)


def _pair(real_valued, precision="float32"):
    coder = SelectiveKanervaCoder(
        np.zeros(4), np.ones(4), 1500, 0.02, 3, real_valued=real_valued, precision=precision
    )
    return coder, TrueOnlineTD(coder.n_features, alpha=0.01, lam=0.9)


@pytest.mark.parametrize(("real_valued", "precision"), [(False, "float32"), (True, "float64")])
def test_fused_steps_equal_encode_then_step(real_valued, precision):
    X = RNG.uniform(-0.2, 1.2, (300, 4))
    cumulants = np.sin(np.arange(300) / 9.0)
    coder, learner = _pair(real_valued, precision)
    fused = OnlineSKC(*_pair(real_valued, precision))
    expected = [learner.start(*coder.features(X[0]))]
    got = [fused.start(X[0])]
    for t in range(1, 300):
        expected.append(learner.step(cumulants[t], 0.9, *coder.features(X[t])))
        got.append(fused.step(X[t], cumulants[t], 0.9))
        assert np.array_equal(fused.indices, coder.features(X[t])[0])
    assert got == expected
    assert np.array_equal(fused.learner.weights, learner.weights)
    assert fused.coder.fallbacks == coder.fallbacks


def test_a_nan_observation_is_refused_and_nothing_is_learned():
    fused = OnlineSKC(*_pair(False))
    fused.start(np.full(4, 0.5))
    before = fused.learner.weights
    with pytest.raises(ValueError, match="NaN"):
        fused.step(np.array([0.1, np.nan, 0.2, 0.3]), 1.0, 0.9)
    with pytest.raises(ValueError, match="shape"):
        fused.step(np.zeros(3), 1.0, 0.9)
    assert fused.learner.time == 0 and np.array_equal(fused.learner.weights, before)


def test_stepping_before_start_is_refused():
    with pytest.raises(ValueError, match="start"):
        OnlineSKC(*_pair(False)).step(np.zeros(4), 1.0, 0.9)


def test_bad_arguments():
    coder, learner = _pair(False)
    tile = TileCoder(np.zeros(2), np.ones(2), 4, 2)
    with pytest.raises(TypeError, match="coder must be a SelectiveKanervaCoder"):
        OnlineSKC(tile, learner)
    with pytest.raises(TypeError, match="learner must be a TrueOnlineTD"):
        OnlineSKC(coder, object())
    with pytest.raises(
        ValueError, match=r"learner.n_features must equal coder.n_features \(1500\)"
    ):
        OnlineSKC(coder, TrueOnlineTD(10, alpha=0.1, lam=0.9))
    fused = OnlineSKC(coder, learner)
    fused.start(np.zeros(4))
    with pytest.raises(ValueError, match="gamma"):
        fused.step(np.zeros(4), 1.0, 1.5)
