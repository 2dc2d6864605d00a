"""Long streams: the lazy trace against the plain dense algorithm at the paper's settings.

Features a learner never sees stay exactly 0 in the dense algorithm (trace and weights), so
the dense reference runs on the features the stream uses, remapped to 0..u-1; the sparse
learner runs on the full 10^6-feature vector.
"""

import numpy as np
import pytest
from references.td import dense_features, true_online_td

from agents import TrueOnlineTD

N = 1_000_000


class _Rows:
    """Dense feature vectors built on demand (the whole (T, u) matrix would not fit)."""

    def __init__(self, n, idx, vals):
        self.shape = (len(idx), n)
        self._idx, self._vals = idx, vals

    def __getitem__(self, t):
        return dense_features(
            self.shape[1], self._idx[t], None if self._vals is None else self._vals[t]
        )


def _tile_stream(rng, n_steps, tilings=32, tiles=10):
    """A random walk in the unit square, tile coded with offset tilings hashed into N."""
    walk = np.cumsum(rng.normal(scale=0.02, size=(n_steps, 2)), axis=0)
    pos = np.abs((walk + 0.5) % 2.0 - 1.0)  # reflect into [0, 1]
    offsets = np.arange(tilings)[:, None] * np.array([1.0, 3.0]) / (tilings * tiles)
    cells = np.floor((pos[:, None, :] + offsets) * tiles).astype(np.int64)  # (T, tilings, 2)
    flat = np.arange(tilings) * (tiles + 1) ** 2 + cells[..., 0] * (tiles + 1) + cells[..., 1]
    idx = (flat * 2_654_435_761) % N
    cumulant = np.sin(pos[:, 0] * 3.0) + 0.5 * pos[:, 1]
    return idx, cumulant


def _compare(idx, cum, gam, alpha, lam, vals=None):
    learner = TrueOnlineTD(N, alpha=alpha, lam=lam)
    preds = learner.run(idx, cum, gam, vals)
    used, compact = np.unique(idx, return_inverse=True)
    rows = _Rows(used.size, compact.reshape(idx.shape), vals)
    ref_preds, ref_theta = true_online_td(
        rows, cum, gam, np.full(len(idx), alpha), lam, keep_weights=False
    )
    np.testing.assert_allclose(preds, ref_preds, rtol=0, atol=1e-9)
    weights = learner.weights
    np.testing.assert_allclose(weights[used], ref_theta, rtol=0, atol=1e-9)
    assert np.count_nonzero(weights) <= used.size
    return learner


@pytest.mark.slow
def test_paper_setting_matches_dense_over_1e5_steps():
    rng = np.random.default_rng(7)
    idx, cum = _tile_stream(rng, 100_000)
    learner = _compare(idx, cum, np.full(len(idx), 0.9), 0.001, 0.99)
    assert not learner.diverged


@pytest.mark.slow
def test_state_dependent_gamma_matches_dense_over_1e5_steps():
    rng = np.random.default_rng(8)
    idx, cum = _tile_stream(rng, 100_000)
    gam = rng.choice([0.9, 0.95, 0.5], size=len(idx))
    gam[rng.random(len(idx)) < 0.003] = 0.0  # episode ends
    _compare(idx, cum, gam, 0.001, 0.99)


@pytest.mark.slow
def test_many_real_valued_active_features_match_dense():
    rng = np.random.default_rng(9)
    n_steps, c = 20_000, 200
    centre = np.cumsum(rng.integers(-3, 4, size=n_steps)) % 8000
    idx = (centre[:, None] + rng.integers(0, 400, size=(n_steps, c))) % 8000
    vals = np.tile(np.linspace(1.0, 1.0 / c, c), (n_steps, 1))
    cum = np.sin(centre / 500.0)
    _compare(idx, cum, np.full(n_steps, 0.9), 0.1 / c, 0.99, vals)
