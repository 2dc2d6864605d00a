"""Plain-Python tile coding written straight from the tiles3 algorithm, for the tests.

tiles3 (Sutton): with ``n`` tilings, a float ``f`` (in tile units) is quantised to
``q = floor(f * n)``; tiling ``t`` shifts dimension ``i`` by ``t * (2 i + 1)`` quanta, so its
coordinate is ``floor((q + t * (2 i + 1)) / n)``; the tile's coordinates are
``(t, coord_0, ..., coord_{d-1}, *ints)``. The wrapping variant shifts every dimension by that
amount modulo ``n`` and takes a coordinate modulo its wrap width when it has one. An IHT numbers
new coordinate tuples 0, 1, 2, ... in order of first appearance; once full it returns
``hash(coords) % size``.
"""

from __future__ import annotations

import math

import numpy as np

MASK64 = (1 << 64) - 1


def coordinates(num_tilings, floats, ints=(), wrap_widths=None):
    """Coordinate tuple of every tiling."""
    out = []
    for t in range(num_tilings):
        coords = [t]
        for i, f in enumerate(floats):
            q = math.floor(f * num_tilings)
            shift = t * (2 * i + 1)
            if wrap_widths is None:
                coords.append((q + shift) // num_tilings)
            else:
                # tileswrap reduces every shift modulo n, wrapped dimension or not.
                c = (q + shift % num_tilings) // num_tilings
                width = wrap_widths[i]
                coords.append(c % width if width else c)
        coords.extend(ints)
        out.append(tuple(coords))
    return out


class ReferenceIHT:
    """Consecutive numbers for new keys, in order of first appearance, until full."""

    def __init__(self, size):
        self.size = size
        self.numbers = {}
        self.overfull = 0

    def index(self, key, readonly=False):
        if key in self.numbers:
            return self.numbers[key]
        if readonly:
            return None
        if len(self.numbers) >= self.size:
            self.overfull += 1
            return hash(key) % self.size
        self.numbers[key] = len(self.numbers)
        return self.numbers[key]


def reference_tiles(iht_or_size, num_tilings, floats, ints=(), wrap_widths=None, readonly=False):
    keys = coordinates(num_tilings, floats, ints, wrap_widths)
    if iht_or_size is None:
        return [list(k) for k in keys]
    if isinstance(iht_or_size, int):
        return [hash(k) % iht_or_size for k in keys]
    return [iht_or_size.index(k, readonly) for k in keys]


# Displacement of dimension i per tiling, for each of TileCoder's ``offsets``: tiles3's odd
# numbers, the diagonal, and the knight's move (1, 2) continued by consecutive integers.
DISPLACEMENTS = {
    "asymmetric": lambda i: 2 * i + 1,
    "uniform": lambda i: 1,
    "knight": lambda i: i + 1,
}


def tile_coder_coordinates(x, low, high, tiles, tilings, wrap, offsets="asymmetric"):
    """TileCoder's documented tile coordinates of every tiling, as tuples (t, c_0, ...)."""
    out = []
    for t in range(tilings):
        coords = [t]
        for i in range(len(x)):
            top = float(tiles[i] * tilings)
            s = (float(x[i]) - float(low[i])) * (top / (float(high[i]) - float(low[i])))
            s = min(max(s, 0.0), top)
            q = min(math.floor(s), tiles[i] * tilings)
            displacement = DISPLACEMENTS[offsets](i)
            c = (q + (t * displacement) % tilings) // tilings
            coords.append(c % tiles[i] if wrap[i] else c)
        out.append(tuple(coords))
    return out


def dense_index(coords, tiles, wrap):
    """Row-major index of a coordinate tuple (t, c_0, ...) with radix tiles (+1 unless wrapped)."""
    index = coords[0]
    for i, c in enumerate(coords[1:]):
        index = index * (tiles[i] if wrap[i] else tiles[i] + 1) + c
    return index


def splitmix64(key):
    """The splitmix64 finalizer on a 64-bit unsigned integer."""
    z = key & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def as_array(rows):
    return np.array(rows, dtype=np.int64)
