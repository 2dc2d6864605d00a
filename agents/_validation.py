"""Input checks of the agents package, in one place, with one rule.

A wrong type raises :class:`TypeError`, a value of the right type that is not allowed
raises :class:`ValueError`; every message is one line naming the argument and what is
allowed. The learners, GVFs and returns all validate through these functions.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "as_indices",
    "as_values",
    "check_alpha",
    "check_count",
    "check_flag",
    "check_gamma_like",
    "check_name",
    "check_real",
    "check_unit",
    "series",
    "stream_gamma",
    "stream_indices",
]

_REAL = int | float | np.floating | np.integer


def _is_real(x: object) -> bool:
    return not isinstance(x, bool) and isinstance(x, _REAL)


def check_count(name: str, x: object) -> int:
    """``x`` as an int >= 1 (TypeError if not an int, ValueError if < 1)."""
    if isinstance(x, bool) or not isinstance(x, int | np.integer):
        raise TypeError(f"{name} must be an int, got {type(x).__name__}")
    if x < 1:
        raise ValueError(f"{name} must be >= 1, got {x}")
    return int(x)


def check_real(name: str, x: object) -> float:
    """``x`` as a float (TypeError if not a real number; NaN is left to the kernels)."""
    if not _is_real(x):
        raise TypeError(f"{name} must be a real number, got {type(x).__name__}")
    return float(x)  # type: ignore[arg-type]


def check_unit(name: str, x: object) -> float:
    """``x`` as a float in [0, 1]."""
    if not _is_real(x):
        raise TypeError(f"{name} must be a real number, got {type(x).__name__}")
    if not 0.0 <= x <= 1.0:  # type: ignore[operator]
        raise ValueError(f"{name} must lie in [0, 1], got {x}")
    return float(x)  # type: ignore[arg-type]


def check_alpha(x: object) -> float:
    """A step size: a finite real number > 0."""
    if not _is_real(x):
        raise TypeError(f"alpha must be a real number, got {type(x).__name__}")
    if not (math.isfinite(x) and x > 0):  # type: ignore[arg-type,operator]
        raise ValueError(f"alpha must be a finite number > 0, got {x}")
    return float(x)  # type: ignore[arg-type]


def check_flag(name: str, x: object) -> bool:
    """A bool option."""
    if not isinstance(x, bool | np.bool_):
        raise TypeError(f"{name} must be a bool, got {type(x).__name__}")
    return bool(x)


def check_name(name: str, x: object) -> str:
    """A non-empty string (a signal or GVF name)."""
    if not isinstance(x, str):
        raise TypeError(f"{name} must be a str, got {type(x).__name__}")
    if not x:
        raise ValueError(f"{name} must be a non-empty str")
    return x


def check_gamma_like(x: object) -> object:
    """A continuation: a float in [0, 1] or a callable (returned unchanged)."""
    if callable(x):
        return x
    if not _is_real(x):
        raise TypeError(f"gamma must be a real number or a callable, got {type(x).__name__}")
    return check_unit("gamma", x)


def as_indices(indices: object, name: str = "indices") -> np.ndarray:
    """Integer indices as a contiguous int64 array (an empty input gives an empty one)."""
    arr = np.asarray(indices)
    if arr.size == 0:
        return np.zeros(arr.shape, dtype=np.int64)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must be integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def as_values(values: object, shape: tuple[int, ...]) -> np.ndarray:
    """Real feature values of the given shape as a contiguous float64 array."""
    arr = np.asarray(values)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"values must be real numbers, got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ValueError(f"values must have the shape of indices {shape}, got {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def series(x: object, name: str) -> np.ndarray:
    """A 1-D float64 array (one value per step)."""
    arr = np.asarray(x)
    if arr.dtype.kind not in "iufb":
        raise TypeError(f"{name} must be real numbers, got dtype {arr.dtype}")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one value per step), got shape {arr.shape}")
    return arr.astype(np.float64, copy=False)


def stream_indices(indices: object) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Flat int64 indices, int64 offsets and the shape ``values`` must have."""
    if isinstance(indices, tuple) and len(indices) == 2:
        flat = as_indices(indices[0], "indices_flat")
        offsets = as_indices(indices[1], "offsets")
        if flat.ndim != 1 or offsets.ndim != 1 or offsets.size < 1:
            raise ValueError("ragged indices must be (indices_flat 1-D, offsets 1-D, T + 1)")
        if offsets[0] != 0 or offsets[-1] != flat.size or (np.diff(offsets) < 0).any():
            raise ValueError("offsets must start at 0, never decrease and end at len(indices_flat)")
        return flat, offsets, flat.shape
    arr = as_indices(indices)
    if arr.ndim != 2:
        raise ValueError(f"indices must be (T, m) or (indices_flat, offsets), got {arr.shape}")
    n_steps, m = arr.shape
    offsets = np.arange(n_steps + 1, dtype=np.int64) * m
    return arr.reshape(-1), offsets, arr.shape


def stream_gamma(gamma: object, n_steps: int) -> np.ndarray:
    """Gamma (a scalar or one per step) as a validated (T,) float64 array."""
    if np.ndim(gamma) == 0:
        return np.full(n_steps, check_unit("gamma", gamma))
    g = series(gamma, "gamma")
    if g.shape != (n_steps,):
        raise ValueError(f"gamma must be a scalar or shape ({n_steps},), got {g.shape}")
    if not ((g >= 0.0) & (g <= 1.0)).all():
        raise ValueError("gamma must lie in [0, 1] at every step")
    return np.ascontiguousarray(g)
