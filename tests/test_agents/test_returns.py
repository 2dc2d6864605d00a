"""Realised returns, the incomplete tail and the paper's metric."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from references.td import realised_return as reference_return

from agents import complete_returns, mae_last_fraction, realised_return, signal_range


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 60),
    gamma=st.sampled_from([0.0, 0.5, 0.9, 1.0, "per-step"]),
)
def test_backward_recursion_equals_the_forward_sum(seed, n, gamma):
    rng = np.random.default_rng(seed)
    c = rng.normal(size=n)
    g = rng.uniform(0, 1, size=n) if gamma == "per-step" else np.full(n, gamma)
    np.testing.assert_allclose(realised_return(c, g, tol=None), reference_return(c, g), atol=1e-12)


def test_incomplete_tail_is_nan_and_sized_by_gamma():
    n = 1000
    r = realised_return(np.ones(n), 0.9)
    tail = math.ceil(math.log(1e-9) / math.log(0.9))  # 197 steps
    assert np.isnan(r[n - tail :]).all() and np.isfinite(r[: n - tail]).all()
    np.testing.assert_allclose(r[: n - tail], 1.0 / (1.0 - 0.9), rtol=0, atol=1e-7)
    assert complete_returns(0.9, n).sum() == n - tail
    gam = np.full(n, 0.9)
    gam[990] = 0.0  # an episode end: everything before it is complete
    assert complete_returns(gam, n).sum() == 990


def test_mae_scores_the_last_fraction_of_complete_returns():
    n = 5000
    rng = np.random.default_rng(3)
    c = rng.normal(size=n)
    r = realised_return(c, 0.9)
    p = np.nan_to_num(r) + 0.25
    known = n - 197  # complete returns at gamma = 0.9, tol = 1e-9
    p[: known - math.ceil(0.1 * known)] += 100.0  # errors before the last 10% do not count
    assert mae_last_fraction(p, r, 0.1) == pytest.approx(0.25)
    span = signal_range(c)
    assert span == pytest.approx(c.max() - c.min())
    assert mae_last_fraction(p, r, 0.1, span=span) == pytest.approx(0.25 / span)
    p[-100] = np.nan  # an incomplete return: not scored
    assert mae_last_fraction(p, r, 0.1) == pytest.approx(0.25)
    p[known - 10] = np.nan
    assert mae_last_fraction(p, r, 0.1) == math.inf


def test_metric_input_errors_name_the_argument():
    with pytest.raises(ValueError, match="fraction"):
        mae_last_fraction(np.zeros(10), np.zeros(10), 0.0)
    with pytest.raises(ValueError, match="shape"):
        mae_last_fraction(np.zeros(10), np.zeros(9))
    with pytest.raises(ValueError, match="complete"):
        mae_last_fraction(np.zeros(100), realised_return(np.zeros(100), 0.9))
    assert mae_last_fraction(np.ones(300), realised_return(np.zeros(300), 0.9)) == 1.0
    with pytest.raises(ValueError, match="gamma"):
        realised_return(np.zeros(5), 1.1)
    with pytest.raises(ValueError, match="cumulants"):
        realised_return([0.0, np.nan], 0.9)
    with pytest.raises(ValueError, match="constant"):
        signal_range(np.ones(4))


def test_signal_range_ignores_the_incomplete_tail_of_a_realised_return():
    rng = np.random.default_rng(7)
    c = rng.normal(size=400)
    r = realised_return(c, 0.9)
    assert np.isnan(r[-1]) and np.isfinite(r[0])
    known = r[~np.isnan(r)]
    assert signal_range(r) == known.max() - known.min()
    with pytest.raises(ValueError, match="signal"):
        signal_range(np.full(5, np.nan))  # nothing finite left
    with pytest.raises(ValueError, match="signal"):
        signal_range(np.array([0.0, np.inf, np.nan]))
    with pytest.raises(TypeError, match="signal"):
        signal_range(np.array(["a", "b"]))
