"""Property tests: whatever the finite or infinite input, indices stay in range and match the
references (also run with NUMBA_BOUNDSCHECK=1, so an out-of-bounds access would raise)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from references.nearest import nearest, unit_scale, within_radius
from references.tiles3 import dense_index, reference_tiles, tile_coder_coordinates

from representations import KanervaCoder, SelectiveKanervaCoder, TileCoder

SETTINGS = settings(max_examples=60, deadline=None)
values = st.floats(allow_nan=False, allow_infinity=True, width=64)


def vectors(d):
    return st.lists(values, min_size=d, max_size=d).map(lambda v: np.array(v, dtype=np.float64))


@st.composite
def tile_setups(draw):
    d = draw(st.integers(1, 4))
    low = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=d, max_size=d)))
    width = np.array(draw(st.lists(st.floats(1e-3, 1e3), min_size=d, max_size=d)))
    tiles = draw(st.lists(st.integers(1, 6), min_size=d, max_size=d))
    tilings = draw(st.integers(1, 9))
    wrap = draw(st.lists(st.booleans(), min_size=d, max_size=d))
    memory = draw(st.sampled_from([None, 1, 13, 4096]))
    hashing = draw(st.sampled_from(["table", "modular"]))
    offsets = draw(st.sampled_from(["asymmetric", "uniform", "knight"]))
    xs = draw(st.lists(vectors(d), min_size=1, max_size=4))
    return low, low + width, tiles, tilings, wrap, memory, hashing, offsets, xs


@SETTINGS
@given(tile_setups())
def test_tile_coder_indices_in_range_and_match_reference(setup):
    low, high, tiles, tilings, wrap, memory, hashing, offsets, xs = setup
    coder = TileCoder(low, high, tiles, tilings, memory, hashing, wrap, offsets)
    for x in xs:
        got = coder.encode(x)
        assert got.shape == (tilings,)
        assert ((got >= 0) & (got < coder.n_features)).all()
        if memory is None:
            coords = tile_coder_coordinates(
                x, coder.low, coder.high, coder.tiles, tilings, coder.wrap, offsets
            )
            assert got.tolist() == [dense_index(c, coder.tiles, coder.wrap) for c in coords]


@st.composite
def prototype_setups(draw):
    d = draw(st.integers(1, 5))
    K = draw(st.integers(1, 700))
    c = draw(st.integers(1, K))
    eta = (c + 0.5) / K if c < K else (K - 0.5) / K
    xs = draw(st.lists(vectors(d), min_size=1, max_size=3))
    return d, K, eta, draw(st.integers(0, 2**32)), xs


@SETTINGS
@given(prototype_setups(), st.booleans(), st.sampled_from(["float32", "float64"]))
def test_selective_kanerva_matches_brute_force(setup, real_valued, precision):
    d, K, eta, seed, xs = setup
    if int(K * eta) < 1:
        return
    low, high = np.full(d, -1.0), np.full(d, 1.0)
    coder = SelectiveKanervaCoder(low, high, K, eta, seed, real_valued, precision)
    dtype = np.float32 if precision == "float32" else np.float64
    for x in xs:
        got = coder.encode(x)
        expected = nearest(coder.prototypes, unit_scale(x, low, high), coder.c, dtype)
        if real_valued:
            assert np.array_equal(got[0], expected)
        else:
            assert np.array_equal(got, np.sort(expected))


@SETTINGS
@given(prototype_setups(), st.floats(1e-3, 3.0))
def test_kanerva_matches_brute_force(setup, radius):
    d, K, _, seed, xs = setup
    low, high = np.zeros(d), np.full(d, 10.0)
    coder = KanervaCoder(low, high, K, radius, seed)
    for x in xs:
        expected = within_radius(coder.prototypes, unit_scale(x, low, high), radius)
        assert np.array_equal(coder.encode(x), expected)


@st.composite
def grid_pairs(draw):
    # Points on a fine grid hit the tile boundaries exactly, where partitions can disagree.
    d = draw(st.integers(1, 3))
    tiles = draw(st.integers(1, 5))
    tilings = draw(st.integers(1, 8))
    grid = st.integers(0, 4 * tiles * tilings)
    a = [draw(grid) / (4 * tilings) for _ in range(d)]
    b = [draw(grid) / (4 * tilings) for _ in range(d)]
    return d, tiles, tilings, a, b


@SETTINGS
@given(grid_pairs())
def test_tile_coder_partition_is_tiles3s(setup):
    d, tiles, tilings, a, b = setup
    coder = TileCoder(np.zeros(d), np.full(d, float(tiles)), tiles, tilings)
    same = coder.encode(np.array(a)) == coder.encode(np.array(b))
    ref_a = reference_tiles(None, tilings, a)
    ref_b = reference_tiles(None, tilings, b)
    assert same.tolist() == [ta == tb for ta, tb in zip(ref_a, ref_b, strict=True)]
