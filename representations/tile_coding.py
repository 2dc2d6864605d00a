"""Tile coding: the fast ``TileCoder`` and the plain-Python tiles3 functional API.

``TileCoder`` maps an observation in a box to one active tile per tiling. Per dimension ``i``
the clipped observation is quantised to ``q_i = floor((x_i - low_i) * tiles_i * tilings /
(high_i - low_i))`` in ``[0, tiles_i * tilings]``; tiling ``t`` puts it in tile
``(q_i + o_ti) // tilings`` with offset ``o_ti = (t * disp_i) % tilings`` and displacement

- ``offsets="asymmetric"``: ``disp_i = 2 i + 1`` (tiles3's 1, 3, 5, ...);
- ``offsets="uniform"``: ``disp_i = 1`` (every tiling shifted along the diagonal);
- ``offsets="knight"``: ``disp_i = i + 1`` (1, 2, 3, ...). In two dimensions this is exactly
  the knight's move (1, 2) of Miller & Glanz's CMAC that the paper's footnote 2 cites: tiling
  ``t`` is shifted ``t`` knight's moves, one quantum along the first dimension and two along
  the second. The footnote does not say how the move extends to more dimensions; consecutive
  integers keep the 2-D move as the first two components and give every dimension its own
  displacement (while ``d <= tilings``), so no two dimensions are shifted in lock-step along
  their diagonal as with uniform offsets. An even ``disp_i`` reaches only
  ``tilings / gcd(disp_i, tilings)`` distinct offsets along dimension ``i`` (half of them for
  the knight's second dimension with an even number of tilings), as the chess move does.

These tiles partition the
space exactly as tiles3's ``tiles(...)`` on the floats ``(x - low) / (high - low) * tiles``,
and ``tileswrap`` when a dimension wraps (tile ``tiles_i`` is then tile 0).

``IHT``, ``tiles`` and ``tileswrap`` are a faithful plain-Python copy of Sutton's tiles3
reference (same offsets, same raw coordinates for size None, same IHT index order, Python's
``hash`` for integer sizes and for a full IHT).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import zip_longest
from typing import Any, ClassVar

import numpy as np
from numba import types

from ._entry import F64_ANY, I64_ANY, array, batch_signature, entry_point
from ._tile_kernels import MODE_DENSE, MODE_MODULAR, MODE_TABLE, _tc_encode, _tc_encode_batch
from ._validation import (
    as_batch,
    as_observation,
    check_bounds,
    check_int,
    check_out,
    per_dim_ints,
    raise_status,
)
from .config import TABLE_LOAD

__all__ = ["IHT", "TileCoder", "tiles", "tileswrap"]

_MODES = {"table": MODE_TABLE, "modular": MODE_MODULAR}
_DISPLACEMENTS = {
    "asymmetric": lambda i: 2 * i + 1,
    "uniform": lambda i: np.ones_like(i),
    "knight": lambda i: i + 1,
}
_MAX_DENSE = 2**62
_F64 = np.dtype(np.float64)
_I64 = np.dtype(np.int64)
# The one signature every encode calls through its entry point (see ``_entry``).
_SIGNATURE = (
    F64_ANY,
    array(types.float64, 2),
    array(types.int64, 2),
    array(types.int64, 1),
    types.int64,
    types.int64,
    I64_ANY,
)


class TileCoder:
    """Tile coder with ``tilings`` offset tilings of ``tiles`` tiles per dimension.

    Feature indices (``n_features`` of them):

    - ``memory=None``: every tile has its own feature, the dense index
      ``t * prod(radix) + row-major tile coordinates`` with ``radix_i = tiles_i + 1`` (the
      offsets push the top tiles one further) or ``tiles_i`` for a wrapping dimension, so
      ``n_features = tilings * prod(radix)``.
    - ``memory=M, hashing="table"``: tiles get consecutive indices 0, 1, 2, ... in the order
      they are first seen (collision-free, exactly tiles3's IHT order); once ``M`` tiles are
      stored, unseen tiles fall back to the modular hash below and are counted in
      ``collisions``. ``n_features = M``. The table makes the coder stateful: encoding order
      matters, as with tiles3.
    - ``memory=M, hashing="modular"``: ``splitmix64(dense index) % M``, stateless and fast,
      with pseudo-random collisions. ``n_features = M``.

    ``encode`` returns a fresh array; ``encode_into`` writes into a caller's buffer and
    allocates nothing. Observations outside ``[low, high]`` (including +-inf) are clipped to
    the bounds; NaN raises ``ValueError``.
    """

    kernels: ClassVar[tuple[Any, ...]] = (_tc_encode, _tc_encode_batch)
    """The numba kernels it calls, roots of their call trees (compiled on first use, cached)."""

    def __init__(
        self,
        low: Sequence[float] | np.ndarray,
        high: Sequence[float] | np.ndarray,
        tiles: int | Sequence[int],
        tilings: int,
        memory: int | None = None,
        hashing: str = "table",
        wrap: bool | Sequence[bool] = False,
        offsets: str = "asymmetric",
    ) -> None:
        """Build the coder (cheap: O(tilings * d) plus the hash table).

        Args:
            low: Lower bound of each dimension (finite).
            high: Upper bound of each dimension (finite, > low).
            tiles: Tiles per dimension per tiling, an int or one per dimension (>= 1).
            tilings: Number of tilings (>= 1), also the number of active features.
            memory: Hashing memory size, or None for one feature per tile.
            hashing: ``"table"`` (collision-free until full) or ``"modular"``.
            wrap: Whether each dimension wraps around (a bool or one per dimension).
            offsets: Displacement of the tilings: ``"asymmetric"`` (1, 3, 5, ...),
                ``"uniform"`` (1, 1, 1, ...) or ``"knight"`` (1, 2, 3, ...; the module
                docstring gives the rule and why).
        """
        self.low, self.high = check_bounds(low, high)
        d = self.low.size
        self.tiles = per_dim_ints("tiles", tiles, d)
        self.tilings = check_int("tilings", tilings)
        if isinstance(wrap, (bool, np.bool_)):
            wrap = [bool(wrap)] * d
        self.wrap = np.array(wrap, dtype=bool)
        if self.wrap.shape != (d,):
            raise ValueError(f"wrap must be a bool or {d} bools (one per dimension)")
        if offsets not in _DISPLACEMENTS:
            raise ValueError(f"offsets must be one of {tuple(_DISPLACEMENTS)}, got {offsets!r}")
        if hashing not in _MODES:
            raise ValueError(f"hashing must be one of {tuple(_MODES)}, got {hashing!r}")
        self.offsets = offsets
        n = self.tilings
        radix = np.where(self.wrap, self.tiles, self.tiles + 1)
        dense = n * math.prod(int(r) for r in radix)
        self._table = np.zeros(2, dtype=np.int64)  # unused unless hashing="table"
        if memory is None:
            if dense > _MAX_DENSE:
                raise ValueError(
                    f"memory=None would need {dense} features; pass a hashing memory size"
                )
            self.memory = None
            self.hashing = None
            self._mode = MODE_DENSE
            self.n_features = dense
        else:
            self.memory = check_int("memory", memory)
            self.hashing = hashing
            self._mode = _MODES[hashing]
            self.n_features = self.memory
            if self._mode == MODE_TABLE:
                cap = 1 << max(1, (TABLE_LOAD * self.memory - 1).bit_length())
                self._table = np.full(2 + 2 * cap, -1, dtype=np.int64)
                self._table[:2] = 0
        self.n_active = n
        self._mem = self.memory or 0
        self._encode = entry_point(_tc_encode, _SIGNATURE)
        disp = _DISPLACEMENTS[offsets](np.arange(d, dtype=np.int64))
        t = np.arange(n, dtype=np.int64)[:, None]
        self._geom = np.ascontiguousarray(
            np.vstack([self.tiles, radix, self.wrap, (t * disp[None, :]) % n]).astype(np.int64)
        )
        top = (self.tiles * n).astype(np.float64)
        self._fparams = np.ascontiguousarray(
            np.vstack([self.low, top / (self.high - self.low), top])
        )

    @property
    def n_dims(self) -> int:
        """Number of input dimensions."""
        return self.low.size

    @property
    def collisions(self) -> int:
        """Lookups of unseen tiles after the table filled up (tiles3's ``overfullCount``)."""
        return int(self._table[1]) if self._mode == MODE_TABLE else 0

    @property
    def tiles_stored(self) -> int:
        """Distinct tiles stored in the table (``hashing="table"``), else 0."""
        return int(self._table[0]) if self._mode == MODE_TABLE else 0

    def encode_into(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the active feature of each tiling for ``x`` into ``out`` (int64, tilings).

        Args:
            x: One observation, shape (d,).
            out: C-contiguous int64 buffer of shape (tilings,), overwritten and returned.

        Raises:
            ValueError: if ``x`` has the wrong length or contains NaN, or ``out`` is wrong.
        """
        x = as_observation(x, self.low.size)
        check_out(out, self.tilings)
        status = self._encode(x, self._fparams, self._geom, self._table, self._mode, self._mem, out)
        if status:
            raise_status(status, x, self.low.size)
        return out

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Active feature indices of one observation: a fresh int64 array of length tilings."""
        # as_observation's fast path, inlined: a Python call is ~7% of this method's budget.
        if x.__class__ is not np.ndarray or x.dtype is not _F64 or x.ndim != 1:
            x = as_observation(x, self.low.size)
        out = np.empty(self.tilings, _I64)
        status = self._encode(x, self._fparams, self._geom, self._table, self._mode, self._mem, out)
        if status:
            raise_status(status, x, self.low.size)
        return out

    def encode_batch(self, X: np.ndarray) -> np.ndarray:
        """Active features of each row of ``X`` (T, d): int64 (T, tilings), encoded in order."""
        X = as_batch(X, self.low.size)
        out = np.empty((X.shape[0], self.tilings), dtype=np.int64)
        encode_batch = entry_point(_tc_encode_batch, batch_signature(_SIGNATURE))
        encode_batch(X, self._fparams, self._geom, self._table, self._mode, self._mem, out)
        return out

    def out_buffer(self) -> np.ndarray:
        """A buffer for :meth:`encode_into`: int64, shape (tilings,)."""
        return np.empty(self.tilings, dtype=np.int64)

    def features(self, x: np.ndarray, out: np.ndarray | None = None) -> tuple[np.ndarray, None]:
        """``(indices, None)`` for one observation (binary features; into ``out`` if given)."""
        return (self.encode(x) if out is None else self.encode_into(x, out)), None

    def features_batch(self, X: np.ndarray) -> tuple[np.ndarray, None]:
        """``(indices, None)`` for each row of ``X`` (T, d)."""
        return self.encode_batch(X), None

    def __repr__(self) -> str:
        return (
            f"TileCoder(d={self.low.size}, tiles={self.tiles.tolist()}, tilings={self.tilings}, "
            f"memory={self.memory}, hashing={self.hashing!r}, offsets={self.offsets!r})"
        )


class IHT:
    """tiles3's index hash table: consecutive indices for new keys until ``size`` are stored."""

    def __init__(self, size: int) -> None:
        """Create an empty table of ``size`` entries."""
        self.size = check_int("size", size)
        self.overfull_count = 0
        self.dictionary: dict[tuple, int] = {}

    def count(self) -> int:
        """Number of stored keys."""
        return len(self.dictionary)

    def fullp(self) -> bool:
        """Whether the table is full."""
        return len(self.dictionary) >= self.size

    def getindex(self, obj: tuple, readonly: bool = False) -> int | None:
        """Index of ``obj``: stored, newly assigned, None (readonly miss) or a hash when full."""
        d = self.dictionary
        if obj in d:
            return d[obj]
        if readonly:
            return None
        count = len(d)
        if count >= self.size:
            self.overfull_count += 1
            return hash(obj) % self.size
        d[obj] = count
        return count


def _hashcoords(coordinates: list[int], m: IHT | int | None, readonly: bool) -> object:
    if isinstance(m, IHT):
        return m.getindex(tuple(coordinates), readonly)
    if m is None:
        return coordinates
    if isinstance(m, int) and not isinstance(m, bool):
        return hash(tuple(coordinates)) % m
    raise TypeError(f"iht_or_size must be an IHT, an int or None, got {type(m).__name__}")


def tiles(
    iht_or_size: IHT | int | None,
    num_tilings: int,
    floats: Sequence[float],
    ints: Sequence[int] = (),
    readonly: bool = False,
) -> list:
    """tiles3 ``tiles``: one tile per tiling for ``floats`` (in tile units) and ``ints``.

    Returns a list of ``num_tilings`` indices (IHT or int size) or coordinate lists (None).
    """
    num_tilings = check_int("num_tilings", num_tilings)
    qfloats = [math.floor(f * num_tilings) for f in floats]
    result = []
    for tiling in range(num_tilings):
        tiling_x2 = tiling * 2
        coords = [tiling]
        b = tiling
        for q in qfloats:
            coords.append((q + b) // num_tilings)
            b += tiling_x2
        coords.extend(ints)
        result.append(_hashcoords(coords, iht_or_size, readonly))
    return result


def tileswrap(
    iht_or_size: IHT | int | None,
    num_tilings: int,
    floats: Sequence[float],
    wrap_widths: Sequence[int | None],
    ints: Sequence[int] = (),
    readonly: bool = False,
) -> list:
    """tiles3 ``tileswrap``: like ``tiles`` but float ``i`` wraps at ``wrap_widths[i]`` tiles.

    A falsy width (0 or None) leaves that float unwrapped.
    """
    num_tilings = check_int("num_tilings", num_tilings)
    qfloats = [math.floor(f * num_tilings) for f in floats]
    result = []
    for tiling in range(num_tilings):
        tiling_x2 = tiling * 2
        coords = [tiling]
        b = tiling
        for q, width in zip_longest(qfloats, wrap_widths):
            c = (q + b % num_tilings) // num_tilings
            coords.append(c % width if width else c)
            b += tiling_x2
        coords.extend(ints)
        result.append(_hashcoords(coords, iht_or_size, readonly))
    return result
