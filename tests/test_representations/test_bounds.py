"""Bounds whose width (or inverse width) overflows or underflows are refused (issue 15 item 3).

Before the check, ``B = finfo(float).max`` bounds gave SKC indices outside [0, K) (uninitialised
scratch), negative tile indices and an always-empty Kanerva code.
"""

import gymnasium as gym
import numpy as np
import pytest

from representations import (
    KanervaCoder,
    KanervaCoding,
    SelectiveKanervaCoder,
    SelectiveKanervaCoding,
    TileCoder,
    TileCoding,
)
from representations._validation import check_bounds

BIG = np.finfo(np.float64).max
TINY = np.finfo(np.float64).tiny

# (low, high) whose width is inf, subnormal, or whose inverse is inf or subnormal
BAD = [
    ([-BIG], [BIG]),  # width overflows to inf
    ([0.0, -BIG / 2], [1.0, BIG / 2 * 1.5]),  # finite bounds, width inf in dimension 1
    ([0.0], [BIG / 2]),  # width finite, inverse subnormal
    ([0.0], [5e-324]),  # width subnormal, inverse inf
    ([1.0], [1.0 + 2**-52]),  # fine: a tiny but normal width
]
CODERS = {
    "skc": lambda lo, hi: SelectiveKanervaCoder(lo, hi, 1000, 0.025, 0),
    "tc": lambda lo, hi: TileCoder(lo, hi, 4, 8),
    "tc hashed": lambda lo, hi: TileCoder(lo, hi, 4, 8, memory=4096),
    "kanerva": lambda lo, hi: KanervaCoder(lo, hi, 1000, 0.5, 0),
}


@pytest.mark.parametrize(("low", "high"), BAD[:-1])
@pytest.mark.parametrize("coder", CODERS)
def test_coders_refuse_overflowing_or_underflowing_widths(coder, low, high):
    with pytest.raises(ValueError, match=r"^high - low must be a finite normal float") as exc:
        CODERS[coder](low, high)
    assert "\n" not in str(exc.value)
    assert f"dimension {len(low) - 1}" in str(exc.value)


@pytest.mark.parametrize("coder", CODERS)
def test_a_tiny_normal_width_still_encodes_in_range(coder):
    low, high = BAD[-1]
    enc = CODERS[coder](low, high)
    for x in (low[0], high[0], (low[0] + high[0]) / 2, -1e300, 1e300):
        got = np.asarray(enc.encode(np.array([x])))
        assert ((got >= 0) & (got < enc.n_features)).all()


def test_check_bounds_limits_are_the_normal_range():
    check_bounds([0.0], [TINY * 4])  # inverse 1 / (4 tiny) is finite and normal
    check_bounds([0.0], [1.0 / TINY / 2])
    with pytest.raises(ValueError, match="high - low"):
        check_bounds([0.0], [TINY / 2])
    with pytest.raises(ValueError, match="high - low"):
        check_bounds([0.0], [1.0 / TINY * 2])


class _BoxEnv(gym.Env):
    def __init__(self, low, high):
        self.observation_space = gym.spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self.action_space = gym.spaces.Discrete(2)


@pytest.mark.parametrize(
    ("wrapper", "kwargs"),
    [
        (TileCoding, {"tiles": 4, "tilings": 8}),
        (KanervaCoding, {"n_prototypes": 100, "radius": 0.5, "seed": 0}),
        (SelectiveKanervaCoding, {"n_prototypes": 1000, "eta": 0.025, "seed": 0}),
    ],
)
def test_wrappers_refuse_a_box_with_an_overflowing_width(wrapper, kwargs):
    with pytest.raises(ValueError, match="high - low must be a finite normal float"):
        wrapper(_BoxEnv([-BIG], [BIG]), **kwargs)
