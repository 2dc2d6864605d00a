"""Units a log's signals may be in, converted to the SI units of the stream schema.

=========  ==========================  =================================================
unit       allowed for                 conversion to SI
=========  ==========================  =================================================
si         every signal                none (rad, rad/s, fraction of max torque, degC, V)
rad        position, velocity          none (rad, rad/s)
deg        position, velocity          ``value * pi / 180`` (deg -> rad, deg/s -> rad/s)
ticks      position                    Dynamixel MX 12-bit Present Position, 0..4095:
                                       ``(value - 2048) * 2 * pi / 4096`` rad (2048 = 0 rad)
raw-load   load                        Dynamixel Present Load, an integer 0..2047: bits 0-9
                                       are the magnitude, bit 10 the direction. 0..1023 is
                                       ``+value / 1023`` (counter-clockwise), 1024..2047 is
                                       ``-(value - 1024) / 1023`` (clockwise), a signed
                                       fraction of the maximum torque
=========  ==========================  =================================================

:func:`suggest_unit` guesses, from the values of a signal that falls mostly outside its
physical bounds (:data:`bento_gym.signals.SIGNAL_BOUNDS`), which unit it was logged in.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from bento_gym.signals import SIGNAL_BOUNDS

__all__ = [
    "CLIP_WARNING_FRACTION",
    "UNITS",
    "clipped_fraction",
    "suggest_unit",
    "to_si",
    "warn_out_of_bounds",
]

UNITS: dict[str, tuple[str, ...]] = {
    "si": ("position", "velocity", "load", "temperature", "voltage"),
    "rad": ("position", "velocity"),
    "deg": ("position", "velocity"),
    "ticks": ("position",),
    "raw-load": ("load",),
}
"""Each unit -> the quantities (the part of a signal name after the joint) it may be used for."""

CLIP_WARNING_FRACTION = 0.01
"""A signal with more than this fraction of its values clipped by the bounds gets a warning."""

_TICKS_PER_TURN = 4096  # Dynamixel MX 12-bit absolute encoder [ROBOTIS e-manual]
_TICK_ZERO = 2048  # centre of the encoder range: 0 rad
_LOAD_FULL = 1023  # Present Load magnitude at maximum torque (bits 0-9)
_LOAD_SIGN = 1024  # bit 10: the clockwise direction


def _quantity(signal: str) -> str:
    return signal.rsplit("_", 1)[1]


def to_si(values: np.ndarray, signal: str, unit: str) -> tuple[np.ndarray, int | None]:
    """Convert a signal's raw values from ``unit`` to SI.

    Args:
        values: The raw values (float64).
        signal: A name of :data:`bento_gym.signals.SIGNALS`.
        unit: A key of :data:`UNITS`.

    Returns:
        The converted values and ``None``, or (for ``raw-load``) the values unchanged and the
        index of the first value that is not an integer in 0..2047.

    Raises:
        ValueError: For an unknown unit, or a unit not allowed for the signal's quantity.
    """
    if unit not in UNITS:
        raise ValueError(f"unknown unit {unit!r} for {signal}; allowed: {', '.join(UNITS)}")
    quantity = _quantity(signal)
    if quantity not in UNITS[unit]:
        allowed = [u for u, quantities in UNITS.items() if quantity in quantities]
        raise ValueError(
            f"unit {unit!r} is not for a {quantity} ({signal}); allowed: {', '.join(allowed)}"
        )
    values = np.asarray(values, dtype=np.float64)
    if unit == "deg":
        return values * (math.pi / 180.0), None
    if unit == "ticks":
        return (values - _TICK_ZERO) * (2.0 * math.pi / _TICKS_PER_TURN), None
    if unit == "raw-load":
        bad = (values != np.round(values)) | (values < 0) | (values > 2 * _LOAD_SIGN - 1)
        if bad.any():
            return values, int(np.flatnonzero(bad)[0])
        sign = np.where(values >= _LOAD_SIGN, -1.0, 1.0)
        return sign * np.where(values >= _LOAD_SIGN, values - _LOAD_SIGN, values) / _LOAD_FULL, None
    return values.copy(), None


def clipped_fraction(values: np.ndarray, signal: str) -> float:
    """Fraction of ``values`` (SI) outside the signal's physical bounds, which the envs clip."""
    if len(values) == 0:
        return 0.0
    lo, hi = SIGNAL_BOUNDS[signal]
    return float(np.mean((values < lo) | (values > hi)))


def suggest_unit(values: np.ndarray, signal: str) -> str:
    """The unit ``values`` (read as SI) were most likely logged in, as advice for a message."""
    quantity = _quantity(signal)
    lo, hi = float(np.min(values)), float(np.max(values))
    if quantity == "position" and lo >= 0 and hi <= _TICKS_PER_TURN - 1 and hi > 360:
        return "they look like Dynamixel ticks (0..4095): use the unit 'ticks'"
    if quantity in ("position", "velocity") and max(abs(lo), abs(hi)) <= 360:
        return "they look like degrees: use the unit 'deg'"
    if quantity == "load" and lo >= 0 and hi <= 2 * _LOAD_SIGN - 1:
        return "they look like raw Dynamixel load (0..2047): use the unit 'raw-load'"
    allowed = [u for u, quantities in UNITS.items() if quantity in quantities]
    return f"check its unit (allowed for a {quantity}: {', '.join(allowed)})"


def warn_out_of_bounds(df: pd.DataFrame, signals: Sequence[str], source: str) -> dict[str, float]:
    """Warn, per signal of ``df`` mostly outside its bounds, naming it and its likely unit.

    Args:
        df: A stream (SI units).
        signals: Its signals to check.
        source: What ``df`` is, for the message (e.g. its file name).

    Returns:
        Each signal's clipped fraction.
    """
    fractions = {}
    for signal in signals:
        values = df[signal].to_numpy(np.float64)
        fractions[signal] = fraction = clipped_fraction(values, signal)
        if fraction > CLIP_WARNING_FRACTION:
            lo, hi = SIGNAL_BOUNDS[signal]
            warnings.warn(
                f"{source}: {fraction:.0%} of {signal} is outside its physical bounds "
                f"[{lo:.3g}, {hi:.3g}] and will be clipped; {suggest_unit(values, signal)}",
                UserWarning,
                stacklevel=2,
            )
    return fractions
