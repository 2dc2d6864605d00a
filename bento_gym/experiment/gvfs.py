"""Many GVFs in a config: ``[[gvf]]`` entries and a ``[horde]`` generator, checked and named.

A config asks one question with a ``[gvf]`` table (:class:`~bento_gym.experiment.config.
GVFConfig`, the one-learner path), or many with an array of ``[[gvf]]`` tables and/or a
``[horde]`` table; the many are learned together as one :class:`agents.Horde`
(:mod:`bento_gym.experiment.horde`):

* ``[[gvf]]``: ``name``, ``cumulant``, ``gamma``, ``lambda``, ``alpha``, ``alpha_per_active``,
  ``log`` (write this GVF's whole per-step prediction log to ``DIR/logs/``).
* ``[horde]``: ``signals`` (``"all"`` or a list of names) x ``gammas`` or ``seconds``
  (time scales, ``gamma = 1 - 1 / (30 * seconds)`` at the arm's 30 Hz) x ``lambdas``, with
  one ``alpha`` and ``alpha_per_active``: one GVF per combination, named
  ``shoulder_position@g0.9`` (``@1s`` for time scales; ``@l0.9`` added when lambdas are
  swept). ``"all"`` is every signal and, on a human operator's stream, its ``switch`` events.

Bad input (a duplicate name, a signal the stream does not have, a gamma outside [0, 1)) is
refused before anything runs, naming the entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from bento_gym.arm import CONTROL_HZ
from bento_gym.experiment.checks import (
    Bad,
    boolean,
    list_of,
    real,
    spec,
    text,
)
from bento_gym.signals import SIGNALS
from bento_gym.streams import OPERATOR_COLUMNS

__all__ = ["GVFEntry", "HordeConfig", "cumulants", "expand_horde", "gamma_of_seconds"]


def cumulants(operator: str) -> tuple[str, ...]:
    """The signals a GVF may predict on an ``operator``'s streams (a human adds its events)."""
    return (*SIGNALS, *OPERATOR_COLUMNS) if operator == "human" else SIGNALS


def gamma_of_seconds(seconds: float) -> float:
    """The continuation whose time scale ``1 / (1 - gamma)`` steps is ``seconds`` at 30 Hz."""
    return 1.0 - 1.0 / (CONTROL_HZ * seconds)


_gamma = real(0.0, 1.0, hi_open=True)
_unit = real(0.0, 1.0)
_alpha = real(0.0, 1.0, lo_open=True)
_seconds = real(1.0 / CONTROL_HZ, math.inf)


def _name(v: Any) -> str:
    name = text(v)
    if not name:
        raise Bad("expected a non-empty string")
    return name


@dataclass(frozen=True)
class GVFEntry:
    """One named question of a Horde and its learner (a ``[[gvf]]`` table)."""

    name: str = field(metadata=spec(_name))
    """Unique label of the question (the ``gvf`` column of its results row)."""
    cumulant: str = field(metadata=spec(text))
    """Signal whose discounted future is predicted (checked against the stream's operator)."""
    gamma: float = field(metadata=spec(_gamma))
    """Constant continuation in [0, 1)."""
    lam: float = field(default=0.99, metadata=spec(_unit, toml_key="lambda"))
    """Trace decay lambda (TOML key ``lambda``)."""
    alpha: float = field(default=0.001, metadata=spec(_alpha))
    """Step size."""
    alpha_per_active: bool = field(default=False, metadata=spec(boolean))
    """Divide ``alpha`` by the number of active features."""
    log: bool = field(default=False, metadata=spec(boolean))
    """Write this GVF's whole per-step prediction log (opt in: a Horde's would be huge)."""


def _signals(v: Any) -> str | tuple[str, ...]:
    if v == "all":
        return "all"
    if isinstance(v, str):
        raise Bad(f'expected "all" or a list of signal names, got {v!r}')
    return list_of(text, "signal names")(v)


@dataclass(frozen=True)
class HordeConfig:
    """A generator of GVFs: every signal at several time scales (``[horde]``)."""

    signals: str | tuple[str, ...] = field(default="all", metadata=spec(_signals))
    """``"all"`` or a list of signal names (checked against the stream's operator)."""
    gammas: tuple[float, ...] = field(
        default=(), metadata=spec(list_of(_gamma, "numbers in [0, 1)"))
    )
    """Continuations, each in [0, 1) (give these or ``seconds``)."""
    seconds: tuple[float, ...] = field(
        default=(), metadata=spec(list_of(_seconds, f"seconds >= 1/{CONTROL_HZ:g}"))
    )
    """Time scales in seconds, each ``gamma = 1 - 1 / (30 * seconds)`` (or give ``gammas``)."""
    lambdas: tuple[float, ...] = field(
        default=(0.99,), metadata=spec(list_of(_unit, "numbers in [0, 1]"))
    )
    """Trace decays; each GVF is asked at every one."""
    alpha: float = field(default=0.001, metadata=spec(_alpha))
    """Step size of every generated GVF."""
    alpha_per_active: bool = field(default=False, metadata=spec(boolean))
    """Divide ``alpha`` by the number of active features."""

    def entries(self, operator: str) -> tuple[GVFEntry, ...]:
        """The generated GVFs, signal-major (every time scale of a signal together).

        Raises:
            Bad: Neither or both of ``gammas`` and ``seconds``, or an unknown signal.
        """
        if bool(self.gammas) == bool(self.seconds):
            raise Bad("gammas / seconds: give exactly one of them (a list of time scales)")
        allowed = cumulants(operator)
        signals = self.signals
        if signals == "all":
            signals = (*SIGNALS, "switch") if operator == "human" else SIGNALS
        for s in signals:
            if s not in allowed:
                _unknown(s, allowed, operator)
        if self.gammas:
            scales = [(g, f"g{g:g}") for g in self.gammas]
        else:
            scales = [(gamma_of_seconds(s), f"{s:g}s") for s in self.seconds]
        lam_tag = len(self.lambdas) > 1
        return tuple(
            GVFEntry(
                name=f"{s}@{tag}" + (f"@l{lam:g}" if lam_tag else ""),
                cumulant=s,
                gamma=g,
                lam=lam,
                alpha=self.alpha,
                alpha_per_active=self.alpha_per_active,
            )
            for s in signals
            for g, tag in scales
            for lam in self.lambdas
        )


def _unknown(signal: str, allowed: tuple[str, ...], operator: str) -> None:
    hint = f" ({signal} needs operator human)" if signal in OPERATOR_COLUMNS else ""
    raise Bad(f"signals: unknown signal {signal!r}{hint}; allowed: {', '.join(allowed)}")


def expand_horde(
    entries: tuple[GVFEntry, ...], horde: HordeConfig | None, operator: str, source: str
) -> tuple[GVFEntry, ...]:
    """Every GVF of a config: the ``[[gvf]]`` entries, then those ``[horde]`` generates.

    Args:
        entries: The ``[[gvf]]`` tables, each already checked on its own.
        horde: The ``[horde]`` table, if any.
        operator: ``[streams].operator`` (which signals the streams have).
        source: Name used in error messages (normally the file path).

    Returns:
        The GVFs, in order; names are unique.

    Raises:
        ValueError: One line naming the entry: an unknown cumulant or signal, neither or both
            of ``gammas`` and ``seconds``, or a duplicate name.
    """
    allowed = cumulants(operator)
    for i, entry in enumerate(entries):
        if entry.cumulant not in allowed:
            try:
                _unknown(entry.cumulant, allowed, operator)
            except Bad as exc:
                where = f"{source}: [[gvf]] #{i + 1} ({entry.name!r}).cumulant"
                raise ValueError(f"{where}: {str(exc).removeprefix('signals: ')}") from None
    generated: tuple[GVFEntry, ...] = ()
    if horde is not None:
        try:
            generated = horde.entries(operator)
        except Bad as exc:
            raise ValueError(f"{source}: [horde].{exc}") from None
    seen: dict[str, str] = {}
    for i, entry in enumerate(entries):
        where = f"[[gvf]] #{i + 1}"
        if entry.name in seen:
            raise ValueError(
                f"{source}: {where}.name: duplicate GVF name {entry.name!r} "
                f"(also {seen[entry.name]})"
            )
        seen[entry.name] = where
    for entry in generated:
        if entry.name in seen:
            raise ValueError(
                f"{source}: [horde]: generates GVF {entry.name!r}, already named by "
                f"{seen[entry.name]}; rename that entry"
            )
        seen[entry.name] = "[horde]"
    return (*entries, *generated)
