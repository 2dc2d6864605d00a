"""KanervaCoder against brute-force prototypes within the radius."""

import numpy as np
import pytest
from references.nearest import unit_scale, within_radius

from representations import KanervaCoder

RNG = np.random.default_rng(5)


@pytest.mark.parametrize(("K", "d", "radius"), [(5000, 12, 0.8), (1000, 2, 0.1), (3000, 8, 0.5)])
def test_active_set_is_every_prototype_within_radius(K, d, radius):
    low, high = np.full(d, -1.0), np.full(d, 4.0)
    coder = KanervaCoder(low, high, K, radius, seed=d)
    assert coder.n_active is None and coder.n_features == K
    X = np.vstack([RNG.uniform(-2, 5, size=(15, d)), low, high])
    for x in X:
        expected = within_radius(coder.prototypes, unit_scale(x, low, high), radius)
        assert np.array_equal(coder.encode(x), expected)


def test_empty_active_set_is_an_empty_array():
    coder = KanervaCoder(np.zeros(12), np.ones(12), 200, 1e-3, 0)
    got = coder.encode(np.full(12, 0.5))
    assert got.shape == (0,) and got.dtype == np.int64


def test_ragged_batch_and_mean_activity():
    coder = KanervaCoder(np.zeros(3), np.ones(3), 2000, 0.3, 1)
    X = RNG.random((25, 3))
    flat, offsets = coder.encode_batch(X)
    assert offsets.shape == (26,) and offsets[0] == 0 and offsets[-1] == flat.size
    rows = [within_radius(coder.prototypes, x, 0.3) for x in X]
    for t, row in enumerate(rows):
        assert np.array_equal(flat[offsets[t] : offsets[t + 1]], row)
    assert coder.mean_activity(X) == pytest.approx(sum(map(len, rows)) / (25 * 2000))


def test_batch_grows_past_its_initial_buffer():
    coder = KanervaCoder(np.zeros(2), np.ones(2), 3000, 2.0, 0)  # everything is active
    flat, offsets = coder.encode_batch(RNG.random((7, 2)))
    assert np.array_equal(offsets, np.arange(8) * 3000)
    assert np.array_equal(flat, np.tile(np.arange(3000), 7))


def test_same_seed_same_prototypes():
    a = KanervaCoder([0.0], [1.0], 100, 0.1, 3)
    b = KanervaCoder([0.0], [1.0], 100, 0.1, 3)
    assert np.array_equal(a.prototypes, b.prototypes)


@pytest.mark.parametrize("radius", [0.0, -1.0, np.inf, np.nan, "1"])
def test_bad_radius(radius):
    with pytest.raises(ValueError, match="radius"):
        KanervaCoder([0.0], [1.0], 10, radius, 0)


def test_bad_observations():
    coder = KanervaCoder([0.0, 0.0], [1.0, 1.0], 10, 0.5, 0)
    with pytest.raises(ValueError, match="x contains NaN"):
        coder.encode([0.0, np.nan])
    with pytest.raises(ValueError, match="x must have shape"):
        coder.encode([0.0])
    with pytest.raises(ValueError, match="X contains NaN at row 0"):
        coder.encode_batch([[np.nan, 0.0]])
