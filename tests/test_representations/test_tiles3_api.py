"""The tiles3 functional API against the plain reference written from the algorithm."""

import numpy as np
import pytest
from references.tiles3 import ReferenceIHT, coordinates, reference_tiles

from representations.tile_coding import IHT, tiles, tileswrap

RNG = np.random.default_rng(7)
CASES = [
    (num_tilings, [float(f) for f in RNG.uniform(-3, 12, size=d)], ints)
    for num_tilings in (1, 3, 8)
    for d in (1, 2, 5)
    for ints in ((), (4,), (1, 9))
]


@pytest.mark.parametrize(("num_tilings", "floats", "ints"), CASES)
def test_raw_coordinates_match_reference(num_tilings, floats, ints):
    expected = reference_tiles(None, num_tilings, floats, ints)
    assert tiles(None, num_tilings, floats, ints) == expected


@pytest.mark.parametrize(("num_tilings", "floats", "ints"), CASES)
def test_int_size_hashes_the_coordinates(num_tilings, floats, ints):
    assert tiles(1021, num_tilings, floats, ints) == [
        hash(k) % 1021 for k in coordinates(num_tilings, floats, ints)
    ]


def test_iht_indices_follow_first_appearance_like_reference():
    iht, ref = IHT(4096), ReferenceIHT(4096)
    for floats in RNG.uniform(0, 6, size=(200, 3)).tolist():
        assert tiles(iht, 8, floats, [2]) == reference_tiles(ref, 8, floats, [2])
    assert iht.count() == len(ref.numbers)
    assert not iht.fullp()


def test_readonly_returns_none_for_unseen_and_stores_nothing():
    iht = IHT(64)
    seen = tiles(iht, 4, [1.3, 2.2])
    assert tiles(iht, 4, [1.3, 2.2], readonly=True) == seen
    assert tiles(iht, 4, [100.0, -50.0], readonly=True) == [None] * 4
    assert iht.count() == 4


def test_full_iht_hashes_and_counts_overflow():
    iht, ref = IHT(10), ReferenceIHT(10)
    for floats in RNG.uniform(0, 20, size=(30, 2)).tolist():
        assert tiles(iht, 4, floats) == reference_tiles(ref, 4, floats)
    assert iht.fullp()
    assert iht.overfull_count == ref.overfull > 0


@pytest.mark.parametrize("widths", [[5, None], [3, 4], [0, 7]])
def test_tileswrap_matches_reference(widths):
    iht, ref = IHT(2048), ReferenceIHT(2048)
    for floats in RNG.uniform(-8, 8, size=(50, 2)).tolist():
        assert tileswrap(None, 6, floats, widths) == reference_tiles(
            None, 6, floats, wrap_widths=widths
        )
        assert tileswrap(iht, 6, floats, widths, [1]) == reference_tiles(
            ref, 6, floats, [1], wrap_widths=widths
        )


def test_wrapped_coordinates_stay_below_width():
    for f in np.linspace(-10, 10, 101):
        for coords in tileswrap(None, 8, [float(f)], [5]):
            assert 0 <= coords[1] < 5


def test_bad_arguments():
    with pytest.raises(ValueError, match="num_tilings"):
        tiles(None, 0, [1.0])
    with pytest.raises(TypeError, match="iht_or_size"):
        tiles("big", 2, [1.0])
    with pytest.raises(ValueError, match="size"):
        IHT(0)
