"""Kanerva coding (Algorithm 2) and selective Kanerva coding (Algorithm 3) of the paper.

Both scale an observation into the unit cube, ``u = clip((x - low) / (high - low), 0, 1)``
(out-of-range values and +-inf land on the bounds; NaN raises ``ValueError``), and compare it
with ``K`` prototypes drawn uniformly in that cube, ``prototypes =
np.random.default_rng(seed).random((d, K), dtype=np.float32).T`` (K, d). They are stored in
blocks of ``config.BLOCK`` prototypes, one dimension after the other, so that an encoding
streams through memory once. Distances are Euclidean, computed from the float32 prototype
values in float32 or float64 arithmetic (see ``_kanerva_kernels`` for the exact order).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numba import types

from ._entry import F64_ANY, I64_ANY, array, entry_point
from ._kanerva_kernels import (
    HEADER,
    _kanerva_batch,
    _kanerva_encode,
    _skc_encode,
    _skc_encode_real,
)
from ._validation import (
    as_batch,
    as_observation,
    check_bounds,
    check_int,
    check_out,
    raise_status,
)
from .config import BLOCK, SAMPLE_HITS, SAMPLE_MIN, SAMPLE_SIGMAS

__all__ = ["KanervaCoder", "SelectiveKanervaCoder"]

_PRECISIONS = {"float64": np.float64, "float32": np.float32}
_I64 = np.dtype(np.int64)


def _skc_signature(precision: str) -> tuple:
    """``_skc_encode``'s signature for scratch of ``precision`` (see ``_entry``)."""
    scratch = types.float64 if precision == "float64" else types.float32
    return (
        F64_ANY,
        array(types.float64, 2),
        array(types.float32, 1, readonly=True),
        array(types.int64, 1),
        array(scratch, 1),
        array(types.float32, 1),
        array(types.uint8, 1),
        array(types.uint64, 1),
        I64_ANY,
    )


def _rng(seed: object) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be an int or a numpy Generator, got {type(seed).__name__}")
    return np.random.default_rng(int(seed))


class _PrototypeCoder:
    """Bounds, unit-cube scaling and the (d, K) float32 prototypes shared by both coders."""

    def __init__(self, low: object, high: object, n_prototypes: int, seed: object) -> None:
        self.low, self.high = check_bounds(low, high)
        d = self.low.size
        K = check_int("n_prototypes", n_prototypes)
        self.n_features = K
        self.seed = seed
        self._set_prototypes(_rng(seed).random((d, K), dtype=np.float32).T)
        self._fparams = np.ascontiguousarray(np.vstack([self.low, 1.0 / (self.high - self.low)]))

    @property
    def n_dims(self) -> int:
        """Number of input dimensions."""
        return self.low.size

    @property
    def n_prototypes(self) -> int:
        """Number of prototypes K (= ``n_features``)."""
        return self.n_features

    def _set_prototypes(self, prototypes: np.ndarray) -> None:
        """Store (K, d) prototypes in the blocked layout of the kernels, zero-padded.

        Each block (2 d + 1, BLOCK) holds one row per dimension, then the squared norms
        (summed in float64, rounded to float32) for the selective Kanerva filter, then the
        block's prototypes one after the other (d rows' worth, for gathering candidates).
        """
        K, d = prototypes.shape
        n_blocks = -(-K // BLOCK)
        norms = np.square(prototypes.astype(np.float64)).sum(axis=1).astype(np.float32)
        blocked = np.zeros((n_blocks, 2 * d + 1, BLOCK), dtype=np.float32)
        for b in range(n_blocks):
            rows = prototypes[b * BLOCK : (b + 1) * BLOCK]
            n = rows.shape[0]
            blocked[b, :d, :n] = rows.T
            blocked[b, d, :n] = norms[b * BLOCK : b * BLOCK + n]
            blocked[b, d + 1 :].reshape(-1)[: n * d] = rows.reshape(-1)
        blocked.flags.writeable = False
        self._protos = blocked

    @property
    def prototypes(self) -> np.ndarray:
        """The (K, d) float32 prototype matrix in the unit cube (a new array on every access)."""
        n_blocks, _, B = self._protos.shape
        d = self.n_dims
        rows = self._protos[:, :d].transpose(0, 2, 1).reshape(n_blocks * B, d)
        return rows[: self.n_features].copy()

    @prototypes.setter
    def prototypes(self, prototypes: np.ndarray) -> None:
        """Replace the prototypes with a (K, d) matrix of points in the unit cube.

        For constructing ties or chosen layouts; values are stored as float32.

        Raises:
            ValueError: The shape is not (n_features, n_dims), or a value is not in [0, 1].
        """
        array = np.asarray(prototypes, dtype=np.float32)
        if array.shape != (self.n_features, self.n_dims):
            raise ValueError(
                f"prototypes must have shape ({self.n_features}, {self.n_dims}), got {array.shape}"
            )
        if not (np.isfinite(array).all() and (array >= 0).all() and (array <= 1).all()):
            raise ValueError("prototypes must lie in the unit cube [0, 1]")
        self._set_prototypes(np.ascontiguousarray(array))

    def scale(self, x: np.ndarray) -> np.ndarray:
        """The unit-cube point that ``x`` (d,) or a batch (T, d) is compared with."""
        u = (np.asarray(x, dtype=np.float64) - self.low) * self._fparams[1]
        return np.clip(u, 0.0, 1.0)


class KanervaCoder(_PrototypeCoder):
    """Kanerva coding: every prototype within Euclidean ``radius`` of the scaled input is active.

    Active means ``squared distance < radius ** 2`` in the unit cube. The count varies with the
    input and can be zero (an empty array), so ``n_active`` is None; ``mean_activity`` reports
    the mean active fraction over a batch. ``encode`` returns a fresh ascending int64 array;
    ``encode_batch`` the ragged form ``(indices_flat, offsets)`` where row ``t`` is
    ``indices_flat[offsets[t]:offsets[t + 1]]``.
    """

    kernels: ClassVar[tuple[Any, ...]] = (_kanerva_encode, _kanerva_batch)
    """The numba kernels it calls, roots of their call trees (compiled on first use, cached)."""

    n_active = None

    def __init__(
        self,
        low: Sequence[float] | np.ndarray,
        high: Sequence[float] | np.ndarray,
        n_prototypes: int,
        radius: float,
        seed: int | np.random.Generator,
    ) -> None:
        """Draw the prototypes.

        Args:
            low: Lower bound of each dimension (finite).
            high: Upper bound of each dimension (finite, > low).
            n_prototypes: Number of prototypes K (>= 1).
            radius: Activation radius in the unit cube (finite, > 0).
            seed: Seed (int) or numpy Generator for the prototypes.
        """
        if not isinstance(radius, numbers.Real) or not (0.0 < float(radius) < math.inf):
            raise ValueError(f"radius must be a finite number > 0, got {radius!r}")
        super().__init__(low, high, n_prototypes, seed)
        self.radius = float(radius)
        self._r2 = self.radius * self.radius
        self._fbuf = np.empty(self.low.size + BLOCK, dtype=np.float64)
        self._out = np.empty(self.n_features, dtype=np.int64)

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Ascending indices of the active prototypes for one observation (a fresh array)."""
        x = as_observation(x, self.low.size)
        n = _kanerva_encode(x, self._fparams, self._protos, self._r2, self._fbuf, self._out)
        if n < 0:
            raise_status(n, x, self.low.size)
        return self._out[:n].copy()

    def encode_into(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the active indices for ``x`` into ``out`` (int64, shape (n_features,)).

        Returns the view ``out[:n]`` of the ``n`` active indices (the count varies).
        """
        x = as_observation(x, self.low.size)
        check_out(out, self.n_features)
        n = _kanerva_encode(x, self._fparams, self._protos, self._r2, self._fbuf, out)
        if n < 0:
            raise_status(n, x, self.low.size)
        return out[:n]

    def encode_batch(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ragged active sets of each row of ``X`` (T, d): ``(indices_flat, offsets)``."""
        X = as_batch(X, self.low.size)
        return _kanerva_batch(X, self._fparams, self._protos, self._r2, self._fbuf, self._out)

    def out_buffer(self) -> np.ndarray:
        """A buffer for :meth:`encode_into`: int64, shape (n_features,), room for all prototypes."""
        return np.empty(self.n_features, dtype=np.int64)

    def features(self, x: np.ndarray, out: np.ndarray | None = None) -> tuple[np.ndarray, None]:
        """``(indices, None)`` for one observation (binary features; into ``out`` if given)."""
        return (self.encode(x) if out is None else self.encode_into(x, out)), None

    def features_batch(self, X: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], None]:
        """``((indices_flat, offsets), None)`` for the rows of ``X`` (T, d): the ragged form."""
        return self.encode_batch(X), None

    def mean_activity(self, X: np.ndarray) -> float:
        """Mean fraction of prototypes active over the rows of ``X`` (T, d)."""
        _, offsets = self.encode_batch(X)
        return float(offsets[-1]) / (max(len(offsets) - 1, 1) * self.n_features)

    def __repr__(self) -> str:
        return f"KanervaCoder(d={self.low.size}, K={self.n_features}, radius={self.radius})"


class SelectiveKanervaCoder(_PrototypeCoder):
    """Selective Kanerva coding: the ``c = floor(K * eta)`` nearest prototypes are active.

    Nearest is by Euclidean distance in the unit cube, ties broken by the lower prototype index,
    so the active set is unique. Binary (``real_valued=False``): ``encode`` returns the ``c``
    indices in ascending index order. Real-valued: ``encode`` returns ``(indices, values)``
    ordered by (distance, index), nearest first, with ``values[r] = (c - r) / c`` (1 for the
    nearest down to 1/c for the c-th, linear in rank; the same for every input, also
    available as ``values``). ``encode`` returns fresh arrays; ``encode_into`` writes into a
    caller's buffer without allocating.

    The selection is exact whatever the input; its speed relies on a threshold estimated from
    the first prototypes, and ``fallbacks`` counts the encodings (rare) where that estimate
    failed and every prototype became a candidate. Memory: 8 d K + 4 K bytes of prototypes
    (two layouts and their norms), 4 K bytes of filter values, and candidate buffers sized
    for all K prototypes (16 bytes each in float32 precision, 24 in float64) but touched
    only as far as the candidates reach: a few times c, all K only when the estimate failed.
    """

    kernels: ClassVar[tuple[Any, ...]] = (_skc_encode, _skc_encode_real)
    """The numba kernels it calls, roots of their call trees (compiled on first use, cached):
    binary coders the first, real-valued ones the second (see :meth:`kernels_for`)."""

    def __init__(
        self,
        low: Sequence[float] | np.ndarray,
        high: Sequence[float] | np.ndarray,
        n_prototypes: int,
        eta: float,
        seed: int | np.random.Generator,
        real_valued: bool = False,
        precision: str = "float32",
    ) -> None:
        """Draw the prototypes and the scratch buffers of the selection.

        Args:
            low: Lower bound of each dimension (finite).
            high: Upper bound of each dimension (finite, > low).
            n_prototypes: Number of prototypes K (>= 1).
            eta: Active fraction, in (0, 1); ``c = floor(K * eta)`` must be >= 1.
            seed: Seed (int) or numpy Generator for the prototypes.
            real_valued: Return ``(indices, values)`` ranked by distance instead of a set.
            precision: Distance arithmetic, ``"float64"`` (float32 prototypes converted
                exactly) or ``"float32"`` (about twice as fast; rankings can differ from
                float64 only between prototypes whose distances agree to ~1e-6 relative).
        """
        K = check_int("n_prototypes", n_prototypes)
        if not isinstance(eta, numbers.Real) or not (0.0 < float(eta) < 1.0):
            raise ValueError(f"eta must be in (0, 1), got {eta!r}")
        c = math.floor(K * float(eta))
        if c < 1:
            raise ValueError(
                f"eta * n_prototypes must be >= 1 (c = floor(K * eta) = 0 for K={K}, eta={eta})"
            )
        if precision not in _PRECISIONS:
            raise ValueError(f"precision must be one of {tuple(_PRECISIONS)}, got {precision!r}")
        super().__init__(low, high, K, seed)
        self.precision = precision
        dtype = _PRECISIONS[precision]
        self.eta = float(eta)
        self.real_valued = bool(real_valued)
        self.c = self.n_active = c
        self.values = (c - np.arange(c, dtype=np.float64)) / c
        self.values.flags.writeable = False
        self._sizes(K, c)
        d = self.low.size
        # Candidate buffers for all K prototypes: untouched pages of np.empty cost no memory.
        self._fbuf = np.empty(d + 2 * c + 2 * K, dtype=dtype)
        self._ibuf = np.empty(HEADER + c + K, dtype=np.int64)
        self._ibuf[:HEADER] = [K, c, self._n_sample, self._rank, int(self.real_valued)]
        self._gbuf = np.empty(d + K, dtype=np.float32)
        self._flags = np.empty(64 * -(-max(self._n_sample, BLOCK) // 64), dtype=np.uint8)
        self._words = self._flags.view(np.uint64)
        self.fallbacks = 0
        self._encode = entry_point(self.kernels_for(self.real_valued)[0], _skc_signature(precision))

    @classmethod
    def kernels_for(cls, real_valued: bool) -> tuple[Any, ...]:
        """The kernels a binary (or real-valued) coder calls: a real-valued one also sorts."""
        return cls.kernels[1:] if real_valued else cls.kernels[:1]

    def _set_prototypes(self, prototypes: np.ndarray) -> None:
        super()._set_prototypes(prototypes)
        self._flat = self._protos.reshape(-1)  # the kernels' view (no reshape to compile)

    def _sizes(self, K: int, c: int) -> None:
        """Threshold sample size and its rank (see the kernels)."""
        p = c / K
        n_sample = max(SAMPLE_MIN, math.ceil(SAMPLE_HITS / p), K // 64)
        if n_sample >= K // 2:
            n_sample = K
        hits = n_sample * p
        self._n_sample = n_sample
        self._rank = min(n_sample, math.ceil(hits + SAMPLE_SIGMAS * math.sqrt(hits)) + 1)

    def _run(self, x: np.ndarray, out: np.ndarray) -> None:
        status = self._encode(
            x, self._fparams, self._flat, self._ibuf, self._fbuf, self._gbuf, self._flags,
            self._words, out,
        )  # fmt: skip
        if status < 0:
            raise_status(status, x, self.low.size)
        self.fallbacks += status

    def encode_into(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the active indices for ``x`` into ``out`` (C-contiguous int64, shape (c,)).

        Returns ``out`` (real-valued coders: their fixed ``values`` are in ``self.values``).
        """
        x = as_observation(x, self.low.size)
        check_out(out, self.c)
        if not out.flags.c_contiguous:
            raise ValueError("out must be C-contiguous")
        self._run(x, out)
        return out

    def encode(self, x: np.ndarray) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Active indices of one observation, or ``(indices, values)`` when real-valued."""
        x = as_observation(x, self.low.size)
        out = np.empty(self.c, _I64)
        self._run(x, out)
        if self.real_valued:
            return out, self.values.copy()
        return out

    def encode_batch(self, X: np.ndarray) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Active indices of each row of ``X`` (T, d) as (T, c), or ``(indices, values)``."""
        X = as_batch(X, self.low.size)
        out = np.empty((X.shape[0], self.c), dtype=np.int64)
        # Row by row through the online entry point: a compiled batch kernel would be a second
        # entry point over the whole SKC tree (a second or more of compiling on a cold cache)
        # to save about a microsecond per row, a few percent of an encode.
        for r in range(X.shape[0]):
            self._run(X[r], out[r])
        if self.real_valued:
            return out, np.broadcast_to(self.values, out.shape).copy()
        return out

    def out_buffer(self) -> np.ndarray:
        """A buffer for :meth:`encode_into`: int64, shape (c,)."""
        return np.empty(self.c, dtype=np.int64)

    def features(
        self, x: np.ndarray, out: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """``(indices, values or None)`` for one observation (into ``out`` if given).

        Real-valued: ``values`` is the coder's fixed per-rank :attr:`values` (not a copy).
        """
        indices = self.encode_into(x, self.out_buffer() if out is None else out)
        return indices, self.values if self.real_valued else None

    def features_batch(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """``(indices, values or None)`` for each row of ``X`` (T, d), both (T, c)."""
        encoded = self.encode_batch(X)
        return encoded if self.real_valued else (encoded, None)

    def __repr__(self) -> str:
        return (
            f"SelectiveKanervaCoder(d={self.low.size}, K={self.n_features}, eta={self.eta}, "
            f"c={self.c}, real_valued={self.real_valued}, precision={self.precision!r})"
        )
