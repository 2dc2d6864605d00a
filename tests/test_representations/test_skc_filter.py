"""The selective Kanerva float32 filter: its rounding margin, and rankings at its edges.

The filter may misjudge a distance by at most ``_filter_margin(d)``; the selection stays exact
only if that bound holds, so it is checked against the reference distances directly, and the
encodings are checked against brute force where the margin matters: near-ties at the c-th
distance, points on prototypes, the cube's corners, tiny and huge K, d = 1 and d = 48.
"""

import numpy as np
import pytest
from references.nearest import nearest, squared_distances, unit_scale

from representations import SelectiveKanervaCoder
from representations._kanerva_kernels import _filter_all, _filter_margin, _query

RNG = np.random.default_rng(17)
DTYPES = {"float32": np.float32, "float64": np.float64}


def _extreme_points(prototypes, n_random):
    """Random points, points on prototypes, the corners 0 and 1, and mixed 0/1 corners."""
    K, d = prototypes.shape
    on = prototypes[RNG.integers(0, K, 4)].astype(np.float64)
    corners = np.vstack([np.zeros(d), np.ones(d), RNG.integers(0, 2, (2, d)).astype(float)])
    return np.vstack([RNG.random((n_random, d)), on, corners])


def _filter_values(coder, u, dtype):
    q = np.empty(coder.n_dims, dtype=np.float32)
    g = np.empty(coder.n_features, dtype=np.float32)
    _filter_all(coder._flat, q, _query(u.astype(dtype), q), coder.n_features, g)
    return g.astype(np.float64)


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("d", [1, 5, 12, 48])
def test_filter_error_is_within_the_margin(d, precision):
    coder = SelectiveKanervaCoder(np.zeros(d), np.ones(d), 3000, 0.02, d, precision=precision)
    margin = _filter_margin(d)
    assert margin < 1e-4 * d  # tight enough to leave only a few extra candidates
    for u in _extreme_points(coder.prototypes, 6):
        exact = squared_distances(coder.prototypes, u, DTYPES[precision]).astype(np.float64)
        error = np.abs(_filter_values(coder, u, DTYPES[precision]) - exact)
        assert error.max() <= margin


def _shell_prototypes(K, d, c, u, seed):
    """Random prototypes, then 150 of the far ones moved onto the sphere through the c-th
    nearest distance (float32 rounding leaves them within a few ulps of each other)."""
    rng = np.random.default_rng(seed)
    prototypes = rng.random((K, d)).astype(np.float32)
    dist = squared_distances(prototypes, u, np.float64)
    order = np.argsort(dist, kind="stable")
    radius = np.sqrt(dist[order[c - 1]])
    signs = rng.choice([-1.0, 1.0], size=(150, d))
    moved = order[-150:]
    prototypes[moved] = (u + radius * signs / np.sqrt(d)).astype(np.float32)
    assert prototypes.min() >= 0.0 and prototypes.max() <= 1.0
    return prototypes


@pytest.mark.parametrize("real_valued", [False, True])
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_near_ties_at_the_cth_distance_rank_like_the_reference(precision, real_valued):
    K, d, eta = 8000, 12, 0.025
    u = np.full(d, 0.5)
    coder = SelectiveKanervaCoder(
        np.zeros(d), np.ones(d), K, eta, 0, real_valued=real_valued, precision=precision
    )
    prototypes = _shell_prototypes(K, d, coder.c, u, seed=4)
    coder.prototypes = prototypes
    exact = squared_distances(prototypes, u, DTYPES[precision])
    boundary = np.sort(exact)[coder.c - 1]
    assert np.sum(np.abs(exact - boundary) <= 2 * _filter_margin(d)) > 100  # adversarial
    expected = nearest(prototypes, u, coder.c, DTYPES[precision])
    if real_valued:
        assert np.array_equal(coder.encode(u)[0], expected)
        assert np.array_equal(coder.encode_batch(u[None])[0][0], expected)
    else:
        assert np.array_equal(coder.encode(u), np.sort(expected))
        assert np.array_equal(coder.encode_batch(u[None])[0], np.sort(expected))


@pytest.mark.parametrize(
    ("K", "d", "eta"),
    [(2, 1, 0.5), (7, 48, 0.3), (3000, 1, 0.01), (6000, 48, 0.02), (100_000, 3, 0.001)],
)
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_extreme_points_tiny_and_huge_k_rank_like_the_reference(K, d, eta, precision):
    low, high = np.zeros(d), np.ones(d)
    coder = SelectiveKanervaCoder(low, high, K, eta, K + d, real_valued=True, precision=precision)
    points = _extreme_points(coder.prototypes, 2)
    points = np.vstack([points, points[-1] * 3.0 - 1.0])  # beyond the bounds: clipped
    for x in points:
        expected = nearest(coder.prototypes, unit_scale(x, low, high), coder.c, DTYPES[precision])
        assert np.array_equal(coder.encode(x)[0], expected)
    assert np.array_equal(coder.encode_batch(points)[0][-1], expected)
