"""The selection kernels under selective Kanerva coding, against numpy's sort.

``_quickselect`` must return the k-th smallest for any input, including the many-equal-values
inputs that exhaust its round limit and fall back to ``_heapsort`` on the remaining range.
"""

import numpy as np
import pytest
from numba import njit

from representations._kanerva_kernels import _heapsort
from representations._kanerva_kernels import _quickselect as _internal_quickselect

_quickselect = njit(lambda a, n, k: _internal_quickselect(a, n, k))  # only kernels may call it

RNG = np.random.default_rng(5)


def _inputs():
    yield "random", RNG.random(1000).astype(np.float32)
    yield "all equal", np.full(1000, 0.25, np.float32)  # one element per round: the fallback
    yield "two values", RNG.integers(0, 2, 777).astype(np.float32)  # the fallback, too
    mostly = np.where(RNG.random(1000) < 0.9, 0.5, RNG.random(1000))
    yield "mostly equal", mostly.astype(np.float32)  # the fallback with distinct values in it
    yield "sorted", np.arange(300, dtype=np.float32)
    yield "reversed", np.arange(300, dtype=np.float32)[::-1].copy()
    yield "short", RNG.random(9).astype(np.float32)


@pytest.mark.parametrize(("name", "a"), list(_inputs()), ids=[n for n, _ in _inputs()])
def test_quickselect_returns_the_kth_smallest(name, a):
    reference = np.sort(a)
    for k in sorted({0, 1, len(a) // 2, len(a) - 1}):
        work = a.copy()
        assert _quickselect(work, len(a), k) == reference[k]
        assert np.array_equal(np.sort(work), reference)  # a permutation, nothing lost


@pytest.mark.parametrize(("name", "a"), list(_inputs()), ids=[n for n, _ in _inputs()])
def test_heapsort_sorts_exactly_its_range(name, a):
    lo, hi = len(a) // 4, len(a) - len(a) // 4
    work = a.copy()
    _heapsort(work, lo, hi)
    assert np.array_equal(work[lo:hi], np.sort(a[lo:hi]))
    assert np.array_equal(work[:lo], a[:lo]) and np.array_equal(work[hi:], a[hi:])
