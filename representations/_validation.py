"""Shared checks for coder parameters, bounds and observations (one place for every coder).

Observations are converted to C-contiguous float64 here; NaN detection and clipping of
out-of-range values happen inside the kernels so the online path makes a single pass.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = [
    "as_batch",
    "as_observation",
    "bounds_from_box",
    "check_bounds",
    "check_int",
    "check_out",
    "per_dim_ints",
    "raise_nan",
    "raise_status",
]

_F64 = np.dtype(np.float64)
_F64_MAX = float(np.finfo(np.float64).max)
_F64_TINY = float(np.finfo(np.float64).tiny)


def _normal(a: np.ndarray) -> np.ndarray:
    """Whether each entry of the positive float64 ``a`` is finite and normal (not subnormal)."""
    return np.isfinite(a) & (a >= _F64_TINY)


def check_int(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int, or raise if it is not an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def check_bounds(low: object, high: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate box bounds and return them as 1-D float64 arrays.

    Raises:
        ValueError: if the shapes differ, a bound is not finite, ``low >= high`` anywhere, or
            a width ``high - low`` or its inverse is not a finite normal float (the coders
            scale by ``1 / (high - low)``; an overflowing or subnormal width would give
            out-of-range indices).
    """
    lo = np.array(low, dtype=np.float64, ndmin=1)
    hi = np.array(high, dtype=np.float64, ndmin=1)
    if lo.ndim != 1 or hi.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
        raise ValueError(
            f"low and high must be 1-D with the same length >= 1, got shapes {lo.shape} "
            f"and {hi.shape}"
        )
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError(f"low and high must be finite, got low={lo}, high={hi}")
    if not (lo < hi).all():
        raise ValueError(f"low must be < high in every dimension, got low={lo}, high={hi}")
    with np.errstate(over="ignore", divide="ignore"):
        width = hi - lo
        inverse = 1.0 / width
    bad = ~(_normal(width) & _normal(inverse))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"high - low must be a finite normal float with a finite normal inverse (between "
            f"{1.0 / _F64_MAX:.3g} and {_F64_MAX:.3g}), got {width[i]:.3g} in dimension {i}"
        )
    lo.flags.writeable = False
    hi.flags.writeable = False
    return lo, hi


def per_dim_ints(name: str, value: object, d: int, minimum: int = 1) -> np.ndarray:
    """Broadcast an int or a length-``d`` sequence of ints to an int64 array, each >= minimum."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        values = [check_int(name, value, minimum)] * d
    else:
        values = list(value)  # type: ignore[call-overload]
        if len(values) != d:
            raise ValueError(f"{name} must be an int or {d} ints (one per dimension)")
        values = [check_int(name, v, minimum) for v in values]
    return np.array(values, dtype=np.int64)


def as_observation(x: object, d: int) -> np.ndarray:
    """Return ``x`` as a float64 vector (no copy when it is one).

    The fast path only checks the type: the kernels check the length and report it through
    ``raise_status``, which saves the online loop a few hundred nanoseconds.
    """
    if x.__class__ is np.ndarray and x.dtype is _F64 and x.ndim == 1:  # type: ignore[attr-defined]
        return x  # type: ignore[return-value]
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape != (d,):
        raise ValueError(f"x must have shape ({d},), got {x.shape}")
    return x


def as_batch(X: object, d: int) -> np.ndarray:
    """Return ``X`` as a C-contiguous float64 array of shape (T, d) without NaN.

    Checked before encoding so that a NaN row leaves a stateful coder (a tile table) untouched.
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != d:
        raise ValueError(f"X must have shape (T, {d}), got {X.shape}")
    nan_rows = np.isnan(X).any(axis=1)
    if nan_rows.any():
        raise_nan("X", int(np.flatnonzero(nan_rows)[0]))
    return X


def check_out(out: object, n: int) -> None:
    """Raise unless ``out`` is an int64 array of shape (n,), for ``encode_into``."""
    if not (type(out) is np.ndarray and out.dtype == np.int64 and out.shape == (n,)):
        raise ValueError(f"out must be an int64 array of shape ({n},)")


def raise_status(status: int, x: np.ndarray, d: int) -> None:
    """Raise the error a kernel reported for observation ``x``: -1 NaN, -2 wrong length.

    -3 is selective Kanerva's guard on its candidate buffers, which hold every prototype.
    """
    if status == -2:
        raise ValueError(f"x must have shape ({d},), got {x.shape}")
    if status == -3:
        raise RuntimeError("selective Kanerva candidates overflowed their buffers (a bug)")
    raise_nan("x")


def raise_nan(name: str, row: int | None = None) -> None:
    """Raise the ValueError for a NaN in the input ``name`` (optionally at batch row ``row``)."""
    where = "" if row is None else f" at row {row}"
    raise ValueError(f"{name} contains NaN{where}; NaN observations cannot be encoded")


def bounds_from_box(space: object, wrapper: str) -> tuple[np.ndarray, np.ndarray]:
    """Flattened finite bounds of a Gymnasium Box space, for the wrapper named ``wrapper``.

    Raises:
        TypeError: if ``space`` is not a ``gymnasium.spaces.Box``.
        ValueError: if a bound is infinite.
    """
    from gymnasium import spaces

    if not isinstance(space, spaces.Box):
        raise TypeError(f"{wrapper} needs a Box observation space, got {type(space).__name__}")
    low = np.ravel(space.low).astype(np.float64)
    high = np.ravel(space.high).astype(np.float64)
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise ValueError(f"{wrapper} needs a Box with finite bounds, got low={low}, high={high}")
    return low, high
