"""TileCoder against the reference tiles3 and the documented tile coordinates."""

import math

import numpy as np
import pytest
from references.knight import KnightTileCoderReference
from references.tiles3 import (
    ReferenceIHT,
    dense_index,
    reference_tiles,
    splitmix64,
    tile_coder_coordinates,
)

from representations import TileCoder

RNG = np.random.default_rng(11)


def _reference_dense(coder, x):
    coords = tile_coder_coordinates(
        x, coder.low, coder.high, coder.tiles, coder.tilings, coder.wrap, coder.offsets
    )
    return [dense_index(c, coder.tiles, coder.wrap) for c in coords]


@pytest.mark.parametrize(
    ("low", "high", "tiles", "tilings", "wrap", "offsets"),
    [
        ([0.0], [1.0], 4, 4, False, "asymmetric"),
        ([-1.0, 2.0], [1.0, 7.5], (3, 5), 8, False, "asymmetric"),
        ([-1.0, 2.0], [1.0, 7.5], (3, 5), 8, (True, False), "asymmetric"),
        ([0.0, 0.0, -5.0], [1.0, 2.0, 5.0], 2, 5, True, "uniform"),
        ([0.0] * 12, [1.0] * 12, 3, 16, False, "asymmetric"),
    ],
)
def test_dense_indices_match_documented_coordinates(low, high, tiles, tilings, wrap, offsets):
    coder = TileCoder(low, high, tiles, tilings, wrap=wrap, offsets=offsets)
    radix = [t if w else t + 1 for t, w in zip(coder.tiles, coder.wrap, strict=True)]
    assert coder.n_features == tilings * math.prod(radix)
    assert coder.n_active == tilings
    lo, hi = np.array(low), np.array(high)
    span = hi - lo
    X = np.vstack([RNG.uniform(lo - 0.2 * span, hi + 0.2 * span, size=(60, len(low))), lo, hi])
    for x in X:
        got = coder.encode(x)
        assert got.tolist() == _reference_dense(coder, x)
        assert ((got >= 0) & (got < coder.n_features)).all()
    assert np.array_equal(coder.encode_batch(X), np.array([coder.encode(x) for x in X]))


def test_table_hashing_gives_the_tiles3_iht_indices():
    # With low = 0 and high = tiles the coder's quantisation is tiles3's floor(f * tilings).
    coder = TileCoder([0.0, 0.0, 0.0], [4.0, 4.0, 6.0], (4, 4, 6), 8, memory=5000)
    ref = ReferenceIHT(5000)
    for x in RNG.uniform(0, [4, 4, 6], size=(150, 3)):
        assert coder.encode(x).tolist() == reference_tiles(ref, 8, x.tolist())
    assert coder.tiles_stored == len(ref.numbers)
    assert coder.collisions == 0


def test_wrapping_table_hashing_gives_tileswrap_indices():
    coder = TileCoder([0.0, 0.0], [5.0, 3.0], (5, 3), 4, memory=4000, wrap=(True, False))
    ref = ReferenceIHT(4000)
    for x in RNG.uniform(0, [5, 3], size=(100, 2)):
        expected = reference_tiles(ref, 4, x.tolist(), wrap_widths=[5, None])
        assert coder.encode(x).tolist() == expected


def test_wrapped_dimension_treats_high_as_low():
    coder = TileCoder([-math.pi], [math.pi], 6, 4, wrap=True)
    assert np.array_equal(coder.encode([-math.pi]), coder.encode([math.pi]))


def test_full_table_falls_back_to_counted_modular_hash():
    dense = TileCoder([0.0, 0.0], [1.0, 1.0], 10, 4)
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], 10, 4, memory=20)
    numbers, overfull = {}, 0
    for x in RNG.random((100, 2)):
        expected = []
        for key in dense.encode(x).tolist():
            if key not in numbers and len(numbers) >= 20:
                overfull += 1
                expected.append(splitmix64(key) % 20)
            else:
                expected.append(numbers.setdefault(key, len(numbers)))
        assert coder.encode(x).tolist() == expected
    assert coder.tiles_stored == 20
    assert coder.collisions == overfull > 0


@pytest.mark.parametrize("memory", [7, 1000, 2**20])
def test_modular_hashing_is_splitmix_of_the_dense_index(memory):
    dense = TileCoder([0.0, -1.0], [2.0, 1.0], (3, 7), 6)
    hashed = TileCoder([0.0, -1.0], [2.0, 1.0], (3, 7), 6, memory=memory, hashing="modular")
    assert hashed.n_features == memory
    for x in RNG.uniform([0, -1], [2, 1], size=(40, 2)):
        expected = [splitmix64(k) % memory for k in dense.encode(x).tolist()]
        assert hashed.encode(x).tolist() == expected


def test_same_partition_as_reference_coordinates():
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], 3, 4)
    X = np.round(RNG.random((80, 2)) * 24) / 24  # many points on tile boundaries
    codes = coder.encode_batch(X)
    for a in range(len(X)):
        ca = tile_coder_coordinates(X[a], coder.low, coder.high, coder.tiles, 4, coder.wrap)
        for b in range(a + 1, len(X)):
            cb = tile_coder_coordinates(X[b], coder.low, coder.high, coder.tiles, 4, coder.wrap)
            for t in range(4):
                assert (codes[a, t] == codes[b, t]) == (ca[t] == cb[t])


def test_out_of_range_and_infinite_values_are_clipped():
    coder = TileCoder([0.0, -2.0], [1.0, 2.0], 4, 8, memory=512)
    assert np.array_equal(coder.encode([-np.inf, 7.0]), coder.encode([0.0, 2.0]))
    assert np.array_equal(coder.encode([3.0, -np.inf]), coder.encode([1.0, -2.0]))


def test_encode_into_writes_the_buffer():
    coder = TileCoder([0.0], [1.0], 5, 3)
    out = np.full(3, -7, dtype=np.int64)
    assert coder.encode_into([0.4], out) is out
    assert np.array_equal(out, coder.encode([0.4]))
    with pytest.raises(ValueError, match="out"):
        coder.encode_into([0.4], np.empty(2, dtype=np.int64))


def test_bad_observations():
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], 4, 4, memory=64)
    with pytest.raises(ValueError, match="x contains NaN"):
        coder.encode([0.5, np.nan])
    with pytest.raises(ValueError, match="x must have shape"):
        coder.encode([0.5])
    with pytest.raises(ValueError, match="X contains NaN at row 1"):
        coder.encode_batch([[0.1, 0.2], [np.nan, 0.0]])
    with pytest.raises(ValueError, match="X must have shape"):
        coder.encode_batch(np.zeros((3, 3)))
    assert coder.tiles_stored == 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tiles": 0}, "tiles"),
        ({"tiles": (2, 0)}, "tiles"),
        ({"tiles": (2, 2, 2)}, "tiles"),
        ({"tilings": 0}, "tilings"),
        ({"low": [0.0, 1.0]}, "low must be < high"),
        ({"high": [1.0, np.inf]}, "finite"),
        ({"memory": 0}, "memory"),
        ({"hashing": "md5", "memory": 8}, "hashing"),
        ({"offsets": "king"}, "offsets"),
        ({"wrap": (True,)}, "wrap"),
        ({"tiles": 1000, "tilings": 1000}, "memory=None"),
    ],
)
def test_bad_parameters(kwargs, match):
    args = {"low": [0.0, 0.0], "high": [1.0, 1.0], "tiles": 4, "tilings": 4} | kwargs
    if args["tiles"] == 1000:
        args |= {"low": [0.0] * 12, "high": [1.0] * 12}
    with pytest.raises(ValueError, match=match):
        TileCoder(**args)


def test_tilings_must_be_an_integer():
    with pytest.raises(TypeError, match="tilings"):
        TileCoder([0.0], [1.0], 4, 2.5)


def test_lists_and_strided_vectors_encode_like_contiguous_arrays():
    coder = TileCoder([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 4, 4)
    strided = np.array([[0.2, 9.0], [0.5, 9.0], [0.7, 9.0]])[:, 0]
    expected = coder.encode(np.array([0.2, 0.5, 0.7]))
    assert np.array_equal(coder.encode(strided), expected)
    assert np.array_equal(coder.encode([0.2, 0.5, 0.7]), expected)
    with pytest.raises(ValueError, match="x must have shape"):
        coder.encode(np.zeros(4))


@pytest.mark.parametrize(
    ("dims", "tiles", "tilings", "memory", "hashing"),
    [
        (1, 5, 4, None, "table"),
        (2, 4, 8, None, "table"),
        (3, (2, 7, 3), 5, None, "table"),
        (12, 3, 16, None, "table"),
        (2, 6, 8, 200, "table"),  # fills up: the modular fallback is exercised
        (8, 4, 16, 2**16, "table"),
        (5, 4, 6, 1000, "modular"),
    ],
)
def test_knight_offsets_match_the_plain_python_reference(dims, tiles, tilings, memory, hashing):
    rng = np.random.default_rng(dims * 100 + tilings)
    low = rng.uniform(-3, 0, dims)
    high = low + rng.uniform(0.5, 4, dims)
    coder = TileCoder(low, high, tiles, tilings, memory=memory, hashing=hashing, offsets="knight")
    ref = KnightTileCoderReference(low, high, tiles, tilings, memory=memory, hashing=hashing)
    span = high - low
    X = rng.uniform(low - 0.1 * span, high + 0.1 * span, size=(400, dims))
    X[::5] = X[1]  # revisits
    X[3] = low
    X[4] = high
    got = [coder.encode(x).tolist() for x in X]
    assert got == [ref.indices(x) for x in X]
    n = coder.n_features
    assert all(0 <= i < n for row in got for i in row)


def test_knight_offsets_shift_tiling_t_by_t_knight_moves_in_2d():
    # A point just above the origin, in quanta of 1 / (tiles * tilings): tiling t's tile is
    # (floor((qx + t) / n), floor((qy + 2 t mod n) / n)), the knight's move (1, 2) per tiling.
    tiles, n = 4, 8
    coder = TileCoder([0.0, 0.0], [1.0, 1.0], tiles, n, offsets="knight")
    for qx, qy in [(0, 0), (3, 5), (7, 6), (12, 1)]:
        x = (np.array([qx, qy]) + 0.5) / (tiles * n)
        cells = np.stack(np.unravel_index(coder.encode(x) % (tiles + 1) ** 2, (tiles + 1,) * 2))
        t = np.arange(n)
        np.testing.assert_array_equal(cells[0], (qx + t) // n)
        np.testing.assert_array_equal(cells[1], (qy + (2 * t) % n) // n)


def test_knight_batch_equals_online_and_differs_from_other_offsets():
    X = RNG.random((200, 3))
    knight = TileCoder(np.zeros(3), np.ones(3), 4, 8, offsets="knight")
    np.testing.assert_array_equal(knight.encode_batch(X), [knight.encode(x) for x in X])
    for other in ("asymmetric", "uniform"):
        coder = TileCoder(np.zeros(3), np.ones(3), 4, 8, offsets=other)
        assert not np.array_equal(coder.encode_batch(X), knight.encode_batch(X))
