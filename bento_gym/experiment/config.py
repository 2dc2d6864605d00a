"""Experiment configs: TOML files in ``configs/`` loaded into frozen dataclasses.

A config has these tables (``[streams]`` and at least one representation table are required;
every other table and key has a default):

* ``[experiment]``: ``name``, ``description``.
* ``[streams]``: ``seeds`` (one simulated session per seed), ``trials`` (per session).
* ``[sensors]``: ``subsets``, names from :data:`bento_gym.SENSOR_SUBSETS` (``"2d"``, ...).
* ``[gvf]``: the question and its learner: ``cumulant`` (a signal name), ``gamma``,
  ``lambda``, ``alpha``, ``alpha_per_active``.
* one table per representation, lists swept as a product, declared with the representation
  in :mod:`bento_gym.experiment.coders`: ``[tile_coding]`` (``tiles``, ``tilings``,
  ``memory``), ``[selective_kanerva]`` (``prototypes``, ``eta``, ``seeds``, ``real_valued``),
  ``[kanerva]`` (``prototypes``, ``radius``, ``seeds``).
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
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from bento_gym.experiment.checks import (
    Bad,
    boolean,
    choice,
    integer,
    ints,
    list_of,
    real,
    spec,
    text,
)
from bento_gym.experiment.coders import REPRESENTATIONS, tables
from bento_gym.signals import SENSOR_SUBSETS, SIGNALS

__all__ = [
    "ExperimentConfig",
    "ExperimentInfo",
    "GVFConfig",
    "RunOptions",
    "SensorsConfig",
    "StreamsConfig",
    "load_config",
    "parse_config",
]


@dataclass(frozen=True)
class ExperimentInfo:
    """What the experiment is (``[experiment]``)."""

    name: str = field(default="experiment", metadata=spec(text))
    """Short name, used in figure titles."""
    description: str = field(default="", metadata=spec(text))
    """Free text for the reader of the config."""


@dataclass(frozen=True)
class StreamsConfig:
    """The simulated sorting sessions learned on (``[streams]``)."""

    seeds: tuple[int, ...] = field(default=(0,), metadata=spec(ints(0)))
    """Stream seeds: each is one shuffled session of the scripted operator, simulated once."""
    trials: int = field(default=90, metadata=spec(integer(1)))
    """Sorting trials per session (the paper: 90, about 16 minutes at 30 Hz)."""


@dataclass(frozen=True)
class SensorsConfig:
    """The observed sensor subsets (``[sensors]``)."""

    subsets: tuple[str, ...] = field(
        default=("2d", "8d", "12d"),
        metadata=spec(
            list_of(choice(tuple(SENSOR_SUBSETS)), "names from " + ", ".join(SENSOR_SUBSETS))
        ),
    )
    """Names of :data:`bento_gym.SENSOR_SUBSETS`, one sweep axis."""


@dataclass(frozen=True)
class GVFConfig:
    """The GVF question and its true online TD(lambda) learner (``[gvf]``)."""

    cumulant: str = field(default="shoulder_position", metadata=spec(choice(SIGNALS)))
    """Signal whose discounted future is predicted (any of :data:`bento_gym.SIGNALS`)."""
    gamma: float = field(default=0.9, metadata=spec(real(0.0, 1.0, hi_open=True)))
    """Constant continuation; 1 / (1 - gamma) steps is the time scale (0.9: 10 steps)."""
    lam: float = field(default=0.99, metadata=spec(real(0.0, 1.0), toml_key="lambda"))
    """Trace decay lambda (TOML key ``lambda``)."""
    alpha: float = field(default=0.001, metadata=spec(real(0.0, 1.0, lo_open=True)))
    """Step size (the paper's raw 0.001, not divided by the active count unless asked)."""
    alpha_per_active: bool = field(default=False, metadata=spec(boolean))
    """Divide ``alpha`` by the number of active features."""


@dataclass(frozen=True)
class RunOptions:
    """How each run is measured and what it writes (``[run]``)."""

    timing_steps: int = field(default=2000, metadata=spec(integer(1)))
    """Online steps (encode one observation + one learner step) timed per run."""
    timing_warmup: int = field(default=100, metadata=spec(integer(0)))
    """Online steps run untimed before the timed ones."""
    eval_fraction: float = field(default=0.1, metadata=spec(real(0.0, 1.0, lo_open=True)))
    """Fraction of the stream, at its end, on which the MAE is measured (the paper: 10%)."""
    trace_seconds: float = field(default=30.0, metadata=spec(real(0.0, math.inf, True)))
    """Seconds at the end of each stream kept as a prediction trace for the figure."""
    log_predictions: bool = field(default=False, metadata=spec(boolean))
    """Also write every run's whole per-step prediction log to ``DIR/logs/``."""


def _sections() -> dict[str, tuple[type, bool]]:
    """Every table a config may have -> (its dataclass, whether it is required)."""
    return {
        "experiment": (ExperimentInfo, False),
        "streams": (StreamsConfig, True),
        "sensors": (SensorsConfig, False),
        "gvf": (GVFConfig, False),
        **{table: (cls, False) for table, cls in tables().items()},
        "run": (RunOptions, False),
    }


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
    tables: Mapping[str, Any] = field(default_factory=dict)
    """Representation tables present, by table name (``"tile_coding"``, ...), each its sweep
    (see :func:`bento_gym.experiment.coders.tables`)."""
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
        except Bad as exc:
            raise ValueError(f"{where}.{key}: {exc}") from None
    return cls(**kwargs)


def _check_consistency(source: str, tables: Mapping[str, Any]) -> None:
    for entry in REPRESENTATIONS.values():
        if entry.check is not None and entry.table in tables:
            try:
                entry.check(tables[entry.table])
            except Bad as exc:
                raise ValueError(f"{source}: [{entry.table}].{exc}") from None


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
    known = _sections()
    for name in data:
        if name not in known:
            allowed = list(known)
            raise ValueError(
                f"{source}: [{name}]: unknown table{_suggest(name, allowed)}; "
                f"allowed: {', '.join(allowed)}"
            )
    sections = {}
    for name, (cls, required) in known.items():
        if name in data:
            sections[name] = _build_section(source, name, cls, data[name])
        elif required:
            raise ValueError(f"{source}: [{name}]: missing (required)")
    present = {name: sections.pop(name) for name in tables() if name in sections}
    if not present:
        raise ValueError(
            f"{source}: no representation table; expected at least one of "
            + ", ".join(f"[{n}]" for n in tables())
        )
    _check_consistency(source, present)
    config = ExperimentConfig(**sections, tables=present)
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
