"""Value checks for experiment configs: each returns the checked value or raises :class:`Bad`.

A config table is a frozen dataclass whose fields carry their check in ``field(metadata=spec(
check))``; :mod:`bento_gym.experiment.config` runs the checks and turns a :class:`Bad` into a
one-line ``ValueError`` naming the file, the table and the key.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

__all__ = [
    "Bad",
    "Check",
    "as_tuple",
    "boolean",
    "choice",
    "integer",
    "ints",
    "list_of",
    "one_or_list",
    "real",
    "spec",
    "text",
]


class Bad(Exception):
    """A value failed its check; the message says what is allowed and what was given."""


Check = Callable[[Any], Any]


def spec(check: Check, toml_key: str | None = None) -> dict[str, Any]:
    """Field metadata: the check and, if it differs from the field name, the TOML key."""
    return {"check": check, "toml_key": toml_key}


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return (isinstance(v, int | float)) and not isinstance(v, bool)


def integer(lo: int) -> Check:
    """An int (not a bool) >= ``lo``."""

    def check(v: Any) -> int:
        if not _is_int(v) or v < lo:
            raise Bad(f"expected an int >= {lo}, got {v!r}")
        return v

    return check


def real(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> Check:
    """A finite number in the interval from ``lo`` to ``hi`` (open or closed at each end)."""
    interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"

    def check(v: Any) -> float:
        ok = _is_number(v) and math.isfinite(v)
        if ok:
            ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
        if not ok:
            raise Bad(f"expected a number in {interval}, got {v!r}")
        return float(v)

    return check


def boolean(v: Any) -> bool:
    """``true`` or ``false``."""
    if not isinstance(v, bool):
        raise Bad(f"expected true or false, got {v!r}")
    return v


def text(v: Any) -> str:
    """A string."""
    if not isinstance(v, str):
        raise Bad(f"expected a string, got {v!r}")
    return v


def choice(allowed: tuple[str, ...]) -> Check:
    """One of the ``allowed`` strings."""

    def check(v: Any) -> str:
        if v not in allowed:
            raise Bad(f"expected one of {', '.join(allowed)}, got {v!r}")
        return v

    return check


def list_of(item: Check, what: str) -> Check:
    """A non-empty list without duplicates whose items all pass ``item``."""

    def check(v: Any) -> tuple[Any, ...]:
        if not isinstance(v, list) or not v:
            raise Bad(f"expected a non-empty list of {what}, got {v!r}")
        try:
            out = tuple(item(x) for x in v)
        except Bad:
            raise Bad(f"expected a non-empty list of {what}, got {v!r}") from None
        if len(set(out)) != len(out):
            raise Bad(f"expected a list of {what} without duplicates, got {v!r}")
        return out

    return check


def ints(lo: int) -> Check:
    """A non-empty list of distinct ints >= ``lo``."""
    return list_of(integer(lo), f"ints >= {lo}")


def one_or_list(item: Check, what: str) -> Check:
    """One value passing ``item`` (kept as it is), or a list of them (a tuple, swept)."""
    many = list_of(item, what)

    def check(v: Any) -> Any:
        if isinstance(v, list):
            return many(v)
        try:
            return item(v)
        except Bad as exc:
            raise Bad(f"{exc} (or a list of {what})") from None

    return check


def as_tuple(v: Any) -> tuple[Any, ...]:
    """The values of a :func:`one_or_list` field as a tuple."""
    return v if isinstance(v, tuple) else (v,)
