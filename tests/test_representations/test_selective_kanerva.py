"""SelectiveKanervaCoder (binary and real-valued) against brute-force nearest prototypes."""

import math

import numpy as np
import pytest
from references.nearest import nearest, squared_distances, unit_scale

from representations import SelectiveKanervaCoder

RNG = np.random.default_rng(3)
DTYPES = {"float32": np.float32, "float64": np.float64}
CONFIGS = [(8000, 12, 0.025), (1000, 2, 0.025), (20000, 8, 0.01), (300, 3, 0.5), (4000, 1, 0.2)]


def _inputs(low, high, n):
    span = high - low
    X = RNG.uniform(low - 0.3 * span, high + 0.3 * span, size=(n, low.size))
    return np.vstack([X, low, high, (low + high) / 2])


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize(("K", "d", "eta"), CONFIGS)
def test_binary_is_the_brute_force_nearest_set(K, d, eta, precision):
    low, high = np.full(d, -2.0), np.linspace(1.0, 3.0, d)
    coder = SelectiveKanervaCoder(low, high, K, eta, seed=K + d, precision=precision)
    c = math.floor(K * eta)
    assert coder.n_active == coder.c == c
    for x in _inputs(low, high, 12):
        u = unit_scale(x, low, high)
        expected = np.sort(nearest(coder.prototypes, u, c, DTYPES[precision]))
        assert np.array_equal(coder.encode(x), expected)


@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize(("K", "d", "eta"), CONFIGS[:3])
def test_real_valued_is_ranked_by_distance_then_index(K, d, eta, precision):
    low, high = np.zeros(d), np.ones(d)
    coder = SelectiveKanervaCoder(low, high, K, eta, 5, real_valued=True, precision=precision)
    c = coder.c
    for x in _inputs(low, high, 8):
        indices, values = coder.encode(x)
        expected = nearest(coder.prototypes, x.clip(0, 1), c, DTYPES[precision])
        assert np.array_equal(indices, expected)
        assert values[0] == 1.0 and values[-1] == 1.0 / c
        assert np.allclose(np.diff(values), -1.0 / c)


def test_float32_ranking_agrees_with_float64_except_near_ties():
    coder = SelectiveKanervaCoder(np.zeros(12), np.ones(12), 8000, 0.025, 1)
    for u in RNG.random((20, 12)):
        got = set(coder.encode(u).tolist())
        exact = squared_distances(coder.prototypes, u, np.float64)
        order = np.lexsort((np.arange(8000), exact))
        boundary = exact[order[coder.c - 1]]
        for i in got.symmetric_difference(order[: coder.c].tolist()):
            assert abs(exact[i] - boundary) <= 1e-6 * boundary


def _with_prototypes(coder, prototypes):
    """Replace a coder's prototypes (K, d) to construct ties and unrepresentative samples."""
    coder.prototypes = prototypes
    return coder


@pytest.mark.parametrize("real_valued", [False, True])
def test_ties_go_to_the_lower_index(real_valued):
    K, d = 2000, 2
    base = RNG.random((K // 4, d)).astype(np.float32)
    prototypes = np.tile(base, (4, 1))  # every distance occurs four times
    coder = SelectiveKanervaCoder(np.zeros(d), np.ones(d), K, 0.051, 0, real_valued=real_valued)
    coder = _with_prototypes(coder, prototypes)
    for u in RNG.random((10, d)):
        expected = nearest(prototypes, u, coder.c, np.float32)
        got = coder.encode(u)
        if real_valued:
            assert np.array_equal(got[0], expected)
        else:
            assert np.array_equal(got, np.sort(expected))


@pytest.mark.parametrize("too", ["many", "few"])
def test_unrepresentative_sample_still_gives_the_exact_answer(too):
    K, d = 20000, 3
    coder = SelectiveKanervaCoder(np.zeros(d), np.ones(d), K, 0.01, 0)
    prototypes = RNG.random((K, d)).astype(np.float32)
    u = np.full(d, 0.5)
    # A far sample sets a loose threshold (many candidates: only slower); a sample whose
    # nearest prototypes sit exactly on u sets a zero threshold (fewer than c candidates:
    # every prototype becomes one, counted as a fallback).
    prototypes[: coder._n_sample] = 1.0
    if too == "few":
        prototypes[: coder._rank] = 0.5
    coder = _with_prototypes(coder, prototypes)
    assert np.array_equal(coder.encode(u), np.sort(nearest(prototypes, u, coder.c, np.float32)))
    assert coder.fallbacks == (1 if too == "few" else 0)


def test_all_prototypes_equal_selects_the_first_c():
    coder = SelectiveKanervaCoder([0.0], [1.0], 5000, 0.1, 0)
    coder = _with_prototypes(coder, np.full((5000, 1), 0.25))
    assert np.array_equal(coder.encode([0.9]), np.arange(500))


def test_batch_equals_rows_and_encode_into_equals_encode():
    coder = SelectiveKanervaCoder(np.zeros(4), np.ones(4), 3000, 0.02, 9)
    X = RNG.random((30, 4))
    batch = coder.encode_batch(X)
    assert batch.shape == (30, coder.c) and batch.dtype == np.int64
    assert np.array_equal(batch, np.array([coder.encode(x) for x in X]))
    out = np.empty(coder.c, dtype=np.int64)
    assert coder.encode_into(X[0], out) is out
    assert np.array_equal(out, batch[0])
    real = SelectiveKanervaCoder(np.zeros(4), np.ones(4), 3000, 0.02, 9, real_valued=True)
    indices, values = real.encode_batch(X)
    assert np.array_equal(indices[4], real.encode(X[4])[0])
    assert np.array_equal(values, np.tile(real.values, (30, 1)))


def test_encode_returns_fresh_arrays():
    coder = SelectiveKanervaCoder(np.zeros(2), np.ones(2), 1000, 0.05, 0)
    first = coder.encode([0.1, 0.1])
    kept = first.copy()
    coder.encode([0.9, 0.9])
    assert np.array_equal(first, kept)


def test_same_seed_same_prototypes():
    a = SelectiveKanervaCoder(np.zeros(3), np.ones(3), 500, 0.1, seed=42)
    b = SelectiveKanervaCoder(np.zeros(3), np.ones(3), 500, 0.1, seed=42)
    c = SelectiveKanervaCoder(np.zeros(3), np.ones(3), 500, 0.1, seed=43)
    assert np.array_equal(a.prototypes, b.prototypes)
    assert not np.array_equal(a.prototypes, c.prototypes)
    expected = np.random.default_rng(42).random((3, 500), dtype=np.float32).T
    assert np.array_equal(a.prototypes, expected)
    assert a.prototypes.shape == (500, 3)
    assert ((a.prototypes >= 0) & (a.prototypes < 1)).all()
    a.prototypes[0, 0] = 0.5  # a copy: the coder's prototypes stay as drawn
    assert np.array_equal(a.prototypes, expected)
    gen = SelectiveKanervaCoder(np.zeros(3), np.ones(3), 500, 0.1, np.random.default_rng(42))
    assert np.array_equal(gen.prototypes, a.prototypes)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"eta": 0.0}, ValueError, "eta"),
        ({"eta": 1.0}, ValueError, "eta"),
        ({"eta": 0.001}, ValueError, "floor"),
        ({"n_prototypes": 0}, ValueError, "n_prototypes"),
        ({"low": [0.0, 1.0]}, ValueError, "low"),
        ({"high": [np.inf, 1.0]}, ValueError, "finite"),
        ({"precision": "float16"}, ValueError, "precision"),
        ({"seed": 1.5}, TypeError, "seed"),
        ({"n_prototypes": 10.0}, TypeError, "n_prototypes"),
    ],
)
def test_bad_parameters(kwargs, error, match):
    args = {"low": [0.0, 0.0], "high": [1.0, 1.0], "n_prototypes": 100, "eta": 0.1, "seed": 0}
    with pytest.raises(error, match=match):
        SelectiveKanervaCoder(**(args | kwargs))


def test_bad_observations():
    coder = SelectiveKanervaCoder(np.zeros(2), np.ones(2), 100, 0.1, 0)
    with pytest.raises(ValueError, match="x contains NaN"):
        coder.encode([np.nan, 0.0])
    with pytest.raises(ValueError, match="x must have shape"):
        coder.encode([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="X contains NaN at row 2"):
        coder.encode_batch([[0, 0], [0, 0], [0, np.nan]])
    with pytest.raises(ValueError, match="out"):
        coder.encode_into([0.0, 0.0], np.empty(3, dtype=np.int64))
    assert np.array_equal(coder.encode([np.inf, -np.inf]), coder.encode([1.0, 0.0]))


def test_lists_and_strided_vectors_encode_like_contiguous_arrays():
    coder = SelectiveKanervaCoder(np.zeros(3), np.ones(3), 500, 0.05, 0)
    strided = np.array([[0.2, 9.0], [0.5, 9.0], [0.7, 9.0]])[:, 0]
    expected = coder.encode(np.array([0.2, 0.5, 0.7]))
    assert np.array_equal(coder.encode(strided), expected)
    assert np.array_equal(coder.encode([0.2, 0.5, 0.7]), expected)
    with pytest.raises(ValueError, match="x must have shape"):
        coder.encode(np.zeros(2))


def test_prototypes_can_be_set_through_the_public_property():
    coder = SelectiveKanervaCoder(np.zeros(2), np.ones(2), 4, 0.5, 0)
    chosen = np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5], [0.25, 0.75]])
    coder.prototypes = chosen
    np.testing.assert_array_equal(coder.prototypes, chosen.astype(np.float32))
    np.testing.assert_array_equal(np.sort(coder.encode(np.array([0.1, 0.1]))), [0, 2])
    with pytest.raises(ValueError, match=r"prototypes must have shape \(4, 2\)"):
        coder.prototypes = chosen[:3]
    with pytest.raises(ValueError, match="unit cube"):
        coder.prototypes = chosen + 1.0
