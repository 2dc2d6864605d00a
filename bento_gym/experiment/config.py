"""Experiment configs: TOML files in ``configs/`` loaded into frozen dataclasses.

A config has these tables (``[streams]`` and at least one representation table are required;
every other table and key has a default):

* ``[experiment]``: ``name``, ``description``.
* ``[streams]``: ``seeds`` (one simulated session per seed), ``trials`` (per session),
  ``operator`` (``"scripted"`` or ``"human"``), ``mode`` (the human's, ``"sequential"`` or
  ``"joystick"``).
* ``[sensors]``: ``subsets``, names from :data:`bento_gym.SENSOR_SUBSETS` (``"2d"``, ...).
* ``[gvf]``: the question and its learner: ``cumulant`` (a signal name), ``gamma``,
  ``lambda``, ``alpha``, ``alpha_per_active``.
* ``[tile_coding]``: lists ``tiles``, ``tilings``, ``memory`` swept as a product.
* ``[selective_kanerva]``: lists ``prototypes``, ``eta``, ``seeds``, ``real_valued``.
* ``[kanerva]``: lists ``prototypes``, ``radius``, ``seeds``.
* ``[run]``: ``timing_steps``, ``timing_warmup``, ``eval_fraction``, ``trace_seconds``,
  ``log_predictions``.

:func:`load_config` rejects an unknown table or key, a wrong type or an impossible value
before anything runs, with a one-line ``ValueError`` naming the file, the key and what is
allowed. Nothing in a config is executed: values are plain TOML data, checked one by one.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from bento_gym.human import MODES
from bento_gym.operator import OPERATORS
from bento_gym.signals import SENSOR_SUBSETS, SIGNALS

__all__ = [
    "ExperimentConfig",
    "ExperimentInfo",
    "GVFConfig",
    "KanervaConfig",
    "RunOptions",
    "SelectiveKanervaConfig",
    "SensorsConfig",
    "StreamsConfig",
    "TileCodingConfig",
    "load_config",
    "parse_config",
]


class _Bad(Exception):
    """A value failed its check; the message says what is allowed and what was given."""


Check = Callable[[Any], Any]


def _spec(check: Check, toml_key: str | None = None) -> dict[str, Any]:
    return {"check": check, "toml_key": toml_key}


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return (isinstance(v, int | float)) and not isinstance(v, bool)


def _integer(lo: int) -> Check:
    def check(v: Any) -> int:
        if not _is_int(v) or v < lo:
            raise _Bad(f"expected an int >= {lo}, got {v!r}")
        return v

    return check


def _real(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> Check:
    interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"

    def check(v: Any) -> float:
        ok = _is_number(v) and math.isfinite(v)
        if ok:
            ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
        if not ok:
            raise _Bad(f"expected a number in {interval}, got {v!r}")
        return float(v)

    return check


def _boolean(v: Any) -> bool:
    if not isinstance(v, bool):
        raise _Bad(f"expected true or false, got {v!r}")
    return v


def _text(v: Any) -> str:
    if not isinstance(v, str):
        raise _Bad(f"expected a string, got {v!r}")
    return v


def _choice(allowed: tuple[str, ...]) -> Check:
    def check(v: Any) -> str:
        if v not in allowed:
            raise _Bad(f"expected one of {', '.join(allowed)}, got {v!r}")
        return v

    return check


def _list_of(item: Check, what: str) -> Check:
    """A non-empty list without duplicates whose items all pass ``item``."""

    def check(v: Any) -> tuple[Any, ...]:
        if not isinstance(v, list) or not v:
            raise _Bad(f"expected a non-empty list of {what}, got {v!r}")
        try:
            out = tuple(item(x) for x in v)
        except _Bad:
            raise _Bad(f"expected a non-empty list of {what}, got {v!r}") from None
        if len(set(out)) != len(out):
            raise _Bad(f"expected a list of {what} without duplicates, got {v!r}")
        return out

    return check


def _ints(lo: int) -> Check:
    return _list_of(_integer(lo), f"ints >= {lo}")


@dataclass(frozen=True)
class ExperimentInfo:
    """What the experiment is (``[experiment]``)."""

    name: str = field(default="experiment", metadata=_spec(_text))
    """Short name, used in figure titles."""
    description: str = field(default="", metadata=_spec(_text))
    """Free text for the reader of the config."""


@dataclass(frozen=True)
class StreamsConfig:
    """The simulated sorting sessions learned on (``[streams]``)."""

    seeds: tuple[int, ...] = field(default=(0,), metadata=_spec(_ints(0)))
    """Stream seeds: each is one shuffled session of the operator, simulated once."""
    trials: int = field(default=90, metadata=_spec(_integer(1)))
    """Sorting trials per session (the paper: 90, about 16 minutes at 30 Hz)."""
    operator: str = field(default="scripted", metadata=_spec(_choice(OPERATORS)))
    """Who does the trials: ``"scripted"`` (the paper's routine) or ``"human"``."""
    mode: str = field(default="sequential", metadata=_spec(_choice(MODES)))
    """The human operator's control mode, ``"sequential"`` or ``"joystick"`` (else unused)."""


@dataclass(frozen=True)
class SensorsConfig:
    """The observed sensor subsets (``[sensors]``)."""

    subsets: tuple[str, ...] = field(
        default=("2d", "8d", "12d"),
        metadata=_spec(
            _list_of(_choice(tuple(SENSOR_SUBSETS)), "names from " + ", ".join(SENSOR_SUBSETS))
        ),
    )
    """Names of :data:`bento_gym.SENSOR_SUBSETS`, one sweep axis."""


@dataclass(frozen=True)
class GVFConfig:
    """The GVF question and its true online TD(lambda) learner (``[gvf]``)."""

    cumulant: str = field(default="shoulder_position", metadata=_spec(_choice(SIGNALS)))
    """Signal whose discounted future is predicted (any of :data:`bento_gym.SIGNALS`)."""
    gamma: float = field(default=0.9, metadata=_spec(_real(0.0, 1.0, hi_open=True)))
    """Constant continuation; 1 / (1 - gamma) steps is the time scale (0.9: 10 steps)."""
    lam: float = field(default=0.99, metadata=_spec(_real(0.0, 1.0), toml_key="lambda"))
    """Trace decay lambda (TOML key ``lambda``)."""
    alpha: float = field(default=0.001, metadata=_spec(_real(0.0, 1.0, lo_open=True)))
    """Step size (the paper's raw 0.001, not divided by the active count unless asked)."""
    alpha_per_active: bool = field(default=False, metadata=_spec(_boolean))
    """Divide ``alpha`` by the number of active features."""


@dataclass(frozen=True)
class TileCodingConfig:
    """Tile coding configurations, the product of the lists (``[tile_coding]``)."""

    tiles: tuple[int, ...] = field(metadata=_spec(_ints(1)))
    """Tiles per dimension of each tiling."""
    tilings: tuple[int, ...] = field(metadata=_spec(_ints(1)))
    """Number of offset tilings (the active count)."""
    memory: tuple[int, ...] = field(metadata=_spec(_ints(1)))
    """Hashing memory sizes (features); a tiling with fewer tiles than this is not hashed."""


@dataclass(frozen=True)
class SelectiveKanervaConfig:
    """Selective Kanerva coding configurations (``[selective_kanerva]``)."""

    prototypes: tuple[int, ...] = field(metadata=_spec(_ints(1)))
    """Numbers of prototypes K (= features)."""
    eta: tuple[float, ...] = field(
        default=(0.025,),
        metadata=_spec(_list_of(_real(0.0, 1.0, True, True), "numbers in (0, 1)")),
    )
    """Activation ratios: the floor(K * eta) nearest prototypes are active."""
    seeds: tuple[int, ...] = field(default=(0,), metadata=_spec(_ints(0)))
    """Prototype seeds."""
    real_valued: tuple[bool, ...] = field(
        default=(False,), metadata=_spec(_list_of(_boolean, "booleans"))
    )
    """Binary features, or real-valued ones linear in rank (1 for the nearest, 1/c the c-th)."""


@dataclass(frozen=True)
class KanervaConfig:
    """Kanerva coding configurations (``[kanerva]``)."""

    prototypes: tuple[int, ...] = field(metadata=_spec(_ints(1)))
    """Numbers of prototypes K (= features)."""
    radius: tuple[float, ...] = field(
        metadata=_spec(_list_of(_real(0.0, math.inf, lo_open=True), "numbers > 0"))
    )
    """Activation radii in the unit cube's Euclidean metric."""
    seeds: tuple[int, ...] = field(default=(0,), metadata=_spec(_ints(0)))
    """Prototype seeds."""


@dataclass(frozen=True)
class RunOptions:
    """How each run is measured and what it writes (``[run]``)."""

    timing_steps: int = field(default=2000, metadata=_spec(_integer(1)))
    """Online steps (encode one observation + one learner step) timed per run."""
    timing_warmup: int = field(default=100, metadata=_spec(_integer(0)))
    """Online steps run untimed before the timed ones."""
    eval_fraction: float = field(default=0.1, metadata=_spec(_real(0.0, 1.0, lo_open=True)))
    """Fraction of the stream, at its end, on which the MAE is measured (the paper: 10%)."""
    trace_seconds: float = field(default=30.0, metadata=_spec(_real(0.0, math.inf, True)))
    """Seconds at the end of each stream kept as a prediction trace for the figure."""
    log_predictions: bool = field(default=False, metadata=_spec(_boolean))
    """Also write every run's whole per-step prediction log to ``DIR/logs/``."""


_SECTIONS: dict[str, tuple[type, bool]] = {
    "experiment": (ExperimentInfo, False),
    "streams": (StreamsConfig, True),
    "sensors": (SensorsConfig, False),
    "gvf": (GVFConfig, False),
    "tile_coding": (TileCodingConfig, False),
    "selective_kanerva": (SelectiveKanervaConfig, False),
    "kanerva": (KanervaConfig, False),
    "run": (RunOptions, False),
}
_REPRESENTATIONS = ("tile_coding", "selective_kanerva", "kanerva")


@dataclass(frozen=True)
class ExperimentConfig:
    """A whole experiment: streams x sensor subsets x representation sweeps, one GVF."""

    streams: StreamsConfig
    """The sessions learned on."""
    experiment: ExperimentInfo = ExperimentInfo()
    """Name and description."""
    sensors: SensorsConfig = SensorsConfig()
    """Observed sensor subsets."""
    gvf: GVFConfig = GVFConfig()
    """The question and learner."""
    tile_coding: TileCodingConfig | None = None
    """Tile coding sweep, if any."""
    selective_kanerva: SelectiveKanervaConfig | None = None
    """Selective Kanerva sweep, if any."""
    kanerva: KanervaConfig | None = None
    """Kanerva sweep, if any."""
    run: RunOptions = RunOptions()
    """Measurement options."""


def _suggest(key: str, allowed: list[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _build_section(source: str, name: str, cls: type, table: Any) -> Any:
    where = f"{source}: [{name}]"
    if not isinstance(table, dict):
        raise ValueError(f"{where}: expected a table, got {table!r}")
    specs = {f.metadata["toml_key"] or f.name: f for f in fields(cls)}
    for key in table:
        if key not in specs:
            allowed = list(specs)
            raise ValueError(
                f"{where}.{key}: unknown key{_suggest(key, allowed)}; allowed: {', '.join(allowed)}"
            )
    kwargs = {}
    for key, f in specs.items():
        if key not in table:
            if f.default is MISSING:
                raise ValueError(f"{where}.{key}: missing (required)")
            continue
        try:
            kwargs[f.name] = f.metadata["check"](table[key])
        except _Bad as exc:
            raise ValueError(f"{where}.{key}: {exc}") from None
    return cls(**kwargs)


def _check_consistency(source: str, config: ExperimentConfig) -> None:
    skc = config.selective_kanerva
    if skc is not None:
        k, eta = min(skc.prototypes), min(skc.eta)
        if math.floor(k * eta) < 1:
            raise ValueError(
                f"{source}: [selective_kanerva].eta: floor(prototypes * eta) must be >= 1 "
                f"for every pair, got prototypes={k}, eta={eta:g}"
            )


def parse_config(data: Mapping[str, Any], source: str = "<config>") -> ExperimentConfig:
    """Check a parsed TOML document and build the config.

    Args:
        data: The document, as :func:`tomllib.loads` returns it.
        source: Name used in error messages (normally the file path).

    Returns:
        The validated config.

    Raises:
        ValueError: One line naming ``source``, the table and key, and what is allowed.
    """
    for name in data:
        if name not in _SECTIONS:
            allowed = list(_SECTIONS)
            raise ValueError(
                f"{source}: [{name}]: unknown table{_suggest(name, allowed)}; "
                f"allowed: {', '.join(allowed)}"
            )
    sections = {}
    for name, (cls, required) in _SECTIONS.items():
        if name in data:
            sections[name] = _build_section(source, name, cls, data[name])
        elif required:
            raise ValueError(f"{source}: [{name}]: missing (required)")
    if not any(name in sections for name in _REPRESENTATIONS):
        raise ValueError(
            f"{source}: no representation table; expected at least one of "
            + ", ".join(f"[{n}]" for n in _REPRESENTATIONS)
        )
    config = ExperimentConfig(**sections)
    _check_consistency(source, config)
    return config


def load_config(path: str | Path) -> ExperimentConfig:
    """Read and check a TOML experiment config.

    Args:
        path: The ``.toml`` file.

    Returns:
        The validated config.

    Raises:
        FileNotFoundError: The file does not exist.
        ValueError: The file is not valid TOML, or a table, key or value is not allowed
            (one line naming the file, the key and what is allowed).
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    return parse_config(data, source=str(path))
