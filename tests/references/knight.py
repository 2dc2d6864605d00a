"""Plain-Python tile coder with knight's-move offsets, written from TileCoder's documented rule.

Tiling ``t`` shifts dimension ``i`` by ``(t * (i + 1)) % tilings`` quanta (the 2-D knight's move
(1, 2), continued by consecutive integers); the coordinates come from
:func:`references.tiles3.tile_coder_coordinates`. The index of a tile is its dense row-major
index, or, hashed into ``memory`` features, its number in order of first appearance
(``"table"``, splitmix64 modulo ``memory`` once full) or splitmix64 modulo ``memory``
(``"modular"``).
"""

from __future__ import annotations

from .tiles3 import dense_index, splitmix64, tile_coder_coordinates


class KnightTileCoderReference:
    """One slow coder: ``indices(x)`` returns a list of one index per tiling."""

    def __init__(self, low, high, tiles, tilings, memory=None, hashing="table", wrap=None):
        d = len(low)
        self.low, self.high, self.tilings = list(low), list(high), tilings
        self.tiles = [tiles] * d if isinstance(tiles, int) else list(tiles)
        self.wrap = [False] * d if wrap is None else list(wrap)
        self.memory, self.hashing = memory, hashing
        self.numbers = {}

    def indices(self, x):
        coords = tile_coder_coordinates(
            x, self.low, self.high, self.tiles, self.tilings, self.wrap, offsets="knight"
        )
        keys = [dense_index(c, self.tiles, self.wrap) for c in coords]
        if self.memory is None:
            return keys
        if self.hashing == "modular":
            return [splitmix64(k) % self.memory for k in keys]
        out = []
        for k in keys:
            if k not in self.numbers and len(self.numbers) >= self.memory:
                out.append(splitmix64(k) % self.memory)
            else:
                out.append(self.numbers.setdefault(k, len(self.numbers)))
        return out
