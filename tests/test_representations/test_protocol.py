"""Every coder satisfies the Coder protocol; features/features_batch agree with encode."""

import numpy as np
import pytest

from representations import Coder, KanervaCoder, SelectiveKanervaCoder, TileCoder

LOW, HIGH = np.zeros(3), np.ones(3)
CODERS = {
    "tc": lambda: TileCoder(LOW, HIGH, tiles=4, tilings=8, memory=512),
    "skc": lambda: SelectiveKanervaCoder(LOW, HIGH, 300, 0.05, 1),
    "skc_real": lambda: SelectiveKanervaCoder(LOW, HIGH, 300, 0.05, 1, real_valued=True),
    "kanerva": lambda: KanervaCoder(LOW, HIGH, 300, 0.3, 2),
}


def _rows(indices, t):
    if isinstance(indices, tuple):  # the ragged batch form
        flat, offsets = indices
        return flat[offsets[t] : offsets[t + 1]]
    return indices[t]


@pytest.mark.parametrize("name", CODERS)
def test_features_agree_with_encode_for_every_coder(name, rng):
    coder = CODERS[name]()
    assert isinstance(coder, Coder)
    X = rng.random((25, 3))
    batch_indices, batch_values = coder.features_batch(X)
    out = coder.out_buffer()
    for t, x in enumerate(X):
        encoded = coder.encode(x)
        expected = encoded[0] if isinstance(encoded, tuple) else encoded
        indices, values = coder.features(x)
        into, values_into = coder.features(x, out)
        np.testing.assert_array_equal(indices, expected)
        np.testing.assert_array_equal(into, expected)
        np.testing.assert_array_equal(_rows(batch_indices, t), expected)
        if name == "skc_real":
            np.testing.assert_array_equal(values, encoded[1])
            np.testing.assert_array_equal(values_into, encoded[1])
            np.testing.assert_array_equal(batch_values[t], encoded[1])
        else:
            assert values is None and values_into is None and batch_values is None


def test_kanerva_encode_into_returns_the_active_prefix(rng):
    coder = CODERS["kanerva"]()
    out = coder.out_buffer()
    for x in rng.random((10, 3)):
        view = coder.encode_into(x, out)
        np.testing.assert_array_equal(view, coder.encode(x))
        assert view.base is out or view is out


def test_kanerva_encode_into_refuses_a_short_buffer():
    coder = CODERS["kanerva"]()
    with pytest.raises(ValueError, match="out must be an int64 array of shape"):
        coder.encode_into(np.full(3, 0.5), np.empty(5, np.int64))
