"""Experiment configs: TOML files in ``configs/`` loaded into frozen dataclasses.

A config has these tables (``[streams]`` and at least one representation table are required;
every other table and key has a default). Keys marked "may be a list" sweep their values:

* ``[experiment]``: ``name``, ``description``.
* ``[streams]``: ``seeds``, ``trials`` (per session), ``construction`` (``"sessions"`` or
  ``"reshuffle"``), ``session`` (the reshuffled session's seed), ``operator``
  (``"scripted"`` or ``"human"``), ``mode`` (the human's, ``"sequential"`` or ``"joystick"``);
  or ``files`` (recorded streams, Parquet or CSV, paths relative to the config file) with, for
  CSV logs, ``[streams.csv]``: the options of ``bento-gym import`` (``columns``, ``map``,
  ``units``, ``rate_hz``, ``resample_hz``, ``resample``; see :mod:`bento_gym.importing`).
* ``[sensors]``: ``subsets`` (``"2d"``, ``"8d"``, ``"12d"``, ``"all"`` or a name of
  ``[sensors.custom]``, a table of ``name = [signals]``), ``signals`` (a custom list of signal
  names: one more subset, named ``"custom"``; given alone, it is the only one), ``bounds``
  (``"physical"`` or ``"calibration"``), ``temperatures`` (keep them or not),
  ``calibration_seconds``, ``calibration_margin``.
* ``[gvf]``: the question and its learner: ``cumulant`` (a signal name), ``gamma``,
  ``lambda``, ``alpha``, ``alpha_per_active`` (the last two may be lists, swept).
* ``[[gvf]]`` tables and a ``[horde]`` generator instead: many questions, learned as one
  Horde (:mod:`bento_gym.experiment.gvfs`).
* ``[baselines]``: ``names`` (``persistence``, ``bias``, ``trial_lookup``), ``bin_seconds``.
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

import dataclasses
import difflib
import math
import tomllib
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from bento_gym.construction import CONSTRUCTIONS
from bento_gym.experiment.baselines import BASELINES
from bento_gym.experiment.checks import (
    Bad,
    as_tuple,
    boolean,
    choice,
    integer,
    ints,
    list_of,
    one_or_list,
    real,
    spec,
    text,
)
from bento_gym.experiment.coders import REPRESENTATIONS, tables
from bento_gym.experiment.gvfs import GVFEntry, HordeConfig, expand_horde
from bento_gym.human import MODES
from bento_gym.importing import ImportOptions, import_options
from bento_gym.operator import OPERATORS
from bento_gym.signals import SENSOR_SUBSETS, SIGNALS, resolve_sensors

__all__ = [
    "BOUNDS",
    "BUILTIN_SUBSETS",
    "CUSTOM",
    "BaselinesConfig",
    "ExperimentConfig",
    "ExperimentInfo",
    "GVFConfig",
    "RunOptions",
    "SensorsConfig",
    "StreamsConfig",
    "load_config",
    "parse_config",
]


BOUNDS: tuple[str, ...] = ("physical", "calibration")
"""Where the coders' input bounds come from (see :class:`SensorsConfig`)."""


@dataclass(frozen=True)
class ExperimentInfo:
    """What the experiment is (``[experiment]``)."""

    name: str = field(default="experiment", metadata=spec(text))
    """Short name, used in figure titles."""
    description: str = field(default="", metadata=spec(text))
    """Free text for the reader of the config."""


_CSV_KEYS = ("columns", "map", "units", "rate_hz", "resample_hz", "resample")


def _csv_options(v: Any) -> ImportOptions:
    """A ``[streams.csv]`` table: the options of ``bento-gym import``."""
    if not isinstance(v, dict):
        raise Bad(f"expected a table of {', '.join(_CSV_KEYS)}, got {v!r}")
    unknown = [k for k in v if k not in _CSV_KEYS]
    if unknown:
        raise Bad(f"unknown key {unknown[0]!r}; allowed: {', '.join(_CSV_KEYS)}")
    kwargs = {("mapping" if k == "map" else k): value for k, value in v.items()}
    try:
        return import_options(**kwargs)
    except (TypeError, ValueError) as exc:
        raise Bad(str(exc)) from None


@dataclass(frozen=True)
class StreamsConfig:
    """The sorting sessions learned on (``[streams]``): simulated by seed, or files."""

    seeds: tuple[int, ...] = field(default=(0,), metadata=spec(ints(0)))
    """Stream seeds: with ``construction = "sessions"`` each is one simulated session; with
    ``"reshuffle"`` each draws an order of the one session's trials."""
    trials: int = field(default=90, metadata=spec(integer(1)))
    """Sorting trials per session (the paper: 90, about 16 minutes at 30 Hz)."""
    construction: str | tuple[str, ...] = field(
        default="sessions",
        metadata=spec(one_or_list(choice(CONSTRUCTIONS), "names from " + ", ".join(CONSTRUCTIONS))),
    )
    """How streams are built (:mod:`bento_gym.construction`): ``"sessions"`` (one simulated
    session per seed) or ``"reshuffle"`` (the paper's: one session's trials reordered per
    seed); a list sweeps both."""
    session: int = field(default=0, metadata=spec(integer(0)))
    """``reshuffle``: seed of the one simulated session whose trials every stream reorders."""
    operator: str = field(default="scripted", metadata=spec(choice(OPERATORS)))
    """Who does the trials: ``"scripted"`` (the paper's routine) or ``"human"``."""
    mode: str = field(default="sequential", metadata=spec(choice(MODES)))
    """The human operator's control mode, ``"sequential"`` or ``"joystick"`` (else unused)."""
    files: tuple[str, ...] = field(default=(), metadata=spec(list_of(text, "file paths")))
    """Recorded streams instead of seeds, one stream each (absolute once loaded)."""
    dataset: str = field(default="", metadata=spec(text))
    """A shipped dataset (:mod:`bento_gym.dataset`, e.g. ``"paper_icorr2017"``) whose sessions
    replace simulation: the same streams, bit for bit, on every machine."""
    csv: ImportOptions = field(default=ImportOptions(), metadata=spec(_csv_options))
    """How CSV files of ``files`` are imported (``[streams.csv]``)."""


def _custom_subsets(v: Any) -> dict[str, tuple[str, ...]]:
    if not isinstance(v, dict):
        raise Bad(f"expected a table of name = [signal names], got {v!r}")
    out = {}
    for name, signals in v.items():
        if name in (*BUILTIN_SUBSETS, CUSTOM):
            raise Bad(f"{name!r} is a reserved subset name; choose another name")
        out[name] = list_of(choice(SIGNALS), "signal names")(signals)
    return out


BUILTIN_SUBSETS: tuple[str, ...] = (*SENSOR_SUBSETS, "all")
"""Subset names every config knows: the paper's three and ``"all"`` (every signal)."""

CUSTOM = "custom"
"""The name of the subset ``[sensors] signals`` defines."""


@dataclass(frozen=True)
class SensorsConfig:
    """The observed sensor subsets and their preprocessing (``[sensors]``)."""

    subsets: tuple[str, ...] = field(
        default=("2d", "8d", "12d"), metadata=spec(list_of(text, "subset names"))
    )
    """One sweep axis: names from :data:`bento_gym.SENSOR_SUBSETS`, ``"all"``, or keys of
    ``custom``."""
    custom: dict[str, tuple[str, ...]] = field(default_factory=dict, metadata=spec(_custom_subsets))
    """Subsets of one's own: ``[sensors.custom]`` with ``name = ["signal", ...]``."""
    bounds: str | tuple[str, ...] = field(
        default="physical",
        metadata=spec(one_or_list(choice(BOUNDS), "names from " + ", ".join(BOUNDS))),
    )
    """Input bounds of the coders: ``"physical"`` (the servos' limits) or ``"calibration"``
    (what the stream covers in its first ``calibration_seconds``, padded); a list sweeps."""
    temperatures: bool | tuple[bool, ...] = field(
        default=True, metadata=spec(one_or_list(boolean, "booleans"))
    )
    """Keep the servo temperatures in each subset (``false`` drops them: over a session they
    drift like a clock); a list sweeps both."""
    calibration_seconds: float = field(
        default=60.0, metadata=spec(real(0.0, math.inf, lo_open=True))
    )
    """``calibration``: seconds at the start of each stream whose min and max set the bounds."""
    calibration_margin: float = field(default=0.1, metadata=spec(real(0.0, 10.0)))
    """``calibration``: padding on each side, as a fraction of the calibration range."""
    signals: tuple[str, ...] = field(
        default=(), metadata=spec(list_of(choice(SIGNALS), "signal names"))
    )
    """A custom subset of signal names, swept as the subset ``"custom"``."""

    def sets(self) -> dict[str, tuple[str, ...]]:
        """Every swept subset: its name -> its signals (temperatures included)."""
        named = {name: self.subset_signals(name) for name in self.subsets}
        return named | ({CUSTOM: self.signals} if self.signals else {})

    def subset_signals(self, subset: str, temperatures: bool = True) -> tuple[str, ...]:
        """The signal names of a subset (built-in or custom), without temperatures if asked."""
        if subset == CUSTOM and self.signals:
            names = self.signals
        elif subset in self.custom:
            names = self.custom[subset]
        else:
            names = resolve_sensors(subset)
        return names if temperatures else tuple(n for n in names if not _is_temperature(n))


def _is_temperature(name: str) -> bool:
    return name.endswith("_temperature")


def _step_sizes(v: Any) -> tuple[tuple[float, bool], ...]:
    if not isinstance(v, list) or not v or not all(isinstance(x, dict) for x in v):
        raise Bad(f"expected a non-empty list of {{ alpha = ..., per_active = ... }}, got {v!r}")
    out = []
    for item in v:
        unknown = [k for k in item if k not in ("alpha", "per_active")]
        if unknown or "alpha" not in item:
            raise Bad(f"each step size needs alpha (and may have per_active), got {item!r}")
        out.append(
            (real(0.0, 1.0, lo_open=True)(item["alpha"]), boolean(item.get("per_active", False)))
        )
    if len(set(out)) != len(out):
        raise Bad(f"expected distinct step sizes, got {v!r}")
    return tuple(out)


@dataclass(frozen=True)
class GVFConfig:
    """The GVF question and its true online TD(lambda) learner (``[gvf]``).

    ``alpha`` and ``alpha_per_active`` may be lists in a config: their product is swept
    (:meth:`variants`); a run's own ``GVFConfig`` holds one value of each.
    """

    cumulant: str = field(default="shoulder_position", metadata=spec(choice(SIGNALS)))
    """Signal whose discounted future is predicted (any of :data:`bento_gym.SIGNALS`)."""
    gamma: float = field(default=0.9, metadata=spec(real(0.0, 1.0, hi_open=True)))
    """Constant continuation; 1 / (1 - gamma) steps is the time scale (0.9: 10 steps)."""
    lam: float = field(default=0.99, metadata=spec(real(0.0, 1.0), toml_key="lambda"))
    """Trace decay lambda (TOML key ``lambda``)."""
    alpha: float | tuple[float, ...] = field(
        default=0.001,
        metadata=spec(one_or_list(real(0.0, 1.0, lo_open=True), "numbers in (0, 1]")),
    )
    """Step size (the paper's raw 0.001, not divided by the active count unless asked)."""
    alpha_per_active: bool | tuple[bool, ...] = field(
        default=False, metadata=spec(one_or_list(boolean, "booleans"))
    )
    """Divide ``alpha`` by the number of active features."""
    step_sizes: tuple[tuple[float, bool], ...] = field(default=(), metadata=spec(_step_sizes))
    """Step sizes swept as given, instead of the product of ``alpha`` x ``alpha_per_active``:
    a list of ``{ alpha = ..., per_active = true|false }`` tables."""

    def variants(self) -> list[tuple[str, GVFConfig]]:
        """One ``(tag, gvf)`` per swept step size; the tag is ``""`` when nothing is swept."""
        alphas, per_active = as_tuple(self.alpha), as_tuple(self.alpha_per_active)
        pairs = list(self.step_sizes) or [(a, p) for p in per_active for a in alphas]
        swept = len(pairs) > 1
        return [
            (
                f"alpha{a!r}{'pa' if p else ''}" if swept else "",
                dataclasses.replace(self, alpha=a, alpha_per_active=p, step_sizes=()),
            )
            for a, p in pairs
        ]


def _baseline_names(v: Any) -> tuple[str, ...]:
    return list_of(choice(tuple(BASELINES)), "names from " + ", ".join(BASELINES))(v)


@dataclass(frozen=True)
class BaselinesConfig:
    """Predictors without a coder, scored like every run (``[baselines]``)."""

    names: tuple[str, ...] = field(default=tuple(BASELINES), metadata=spec(_baseline_names))
    """Which of :data:`bento_gym.experiment.baselines.BASELINES` to run on every stream."""
    bin_seconds: float = field(default=0.5, metadata=spec(real(0.0, math.inf, lo_open=True)))
    """``trial_lookup``: width of its time-in-trial bins."""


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
        "horde": (HordeConfig, False),
        "baselines": (BaselinesConfig, False),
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
    baselines: BaselinesConfig | None = None
    """Baselines run on every stream, if any."""
    tables: Mapping[str, Any] = field(default_factory=dict)
    """Representation tables present, by table name (``"tile_coding"``, ...), each its sweep
    (see :func:`bento_gym.experiment.coders.tables`)."""
    run: RunOptions = RunOptions()
    """Measurement options."""
    gvfs: tuple[GVFEntry, ...] = ()
    """The questions of ``[[gvf]]`` and ``[horde]``, learned as one Horde; empty: ``gvf``."""


def _suggest(key: str, allowed: list[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _build_section(source: str, name: str, cls: type, table: Any, where: str = "") -> Any:
    where = where or f"{source}: [{name}]"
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
            if f.default is MISSING and f.default_factory is MISSING:
                raise ValueError(f"{where}.{key}: missing (required)")
            continue
        try:
            kwargs[f.name] = f.metadata["check"](table[key])
        except Bad as exc:
            raise ValueError(f"{where}.{key}: {exc}") from None
    return cls(**kwargs)


def _check_subsets(source: str, sensors: SensorsConfig) -> None:
    known = (*BUILTIN_SUBSETS, *sensors.custom)
    for name in sensors.subsets:
        if name not in known:
            raise ValueError(
                f"{source}: [sensors].subsets: unknown subset {name!r}{_suggest(name, list(known))}"
                f"; allowed: {', '.join(known)} (add your own in [sensors.custom])"
            )
        no_temperatures = False in as_tuple(sensors.temperatures)
        if no_temperatures and not sensors.subset_signals(name, temperatures=False):
            raise ValueError(
                f"{source}: [sensors].temperatures: false leaves subset {name!r} without signals"
            )


def _check_consistency(source: str, tables: Mapping[str, Any]) -> None:
    for entry in REPRESENTATIONS.values():
        if entry.check is not None and entry.table in tables:
            try:
                entry.check(tables[entry.table])
            except Bad as exc:
                raise ValueError(f"{source}: [{entry.table}].{exc}") from None


def _check_dataset(source: str, streams: StreamsConfig) -> None:
    """The dataset must hold the config's sessions: its seeds, trial count and operator."""
    from bento_gym.dataset import load_dataset

    try:
        dataset = load_dataset(streams.dataset)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: [streams].dataset: {exc}") from None
    have = {s.seed: s.trials for s in dataset.streams}
    needed = set(streams.seeds)
    if "reshuffle" in as_tuple(streams.construction):
        needed.add(streams.session)
    missing = sorted(s for s in needed if have.get(s) != streams.trials)
    if missing or streams.operator != "scripted":
        raise ValueError(
            f"{source}: [streams].dataset: {streams.dataset!r} holds scripted sessions of seeds "
            f"{sorted(have)} with {sorted(set(have.values()))} trials; seeds {missing} with "
            f"{streams.trials} trials ({streams.operator}) are not in it"
        )


def _resolve_streams(
    source: str, table: Mapping[str, Any], streams: StreamsConfig, base: Path
) -> StreamsConfig:
    if streams.dataset:
        _check_dataset(source, streams)
    if not streams.files:
        if "csv" in table:
            raise ValueError(f"{source}: [streams].csv: only with files")
        return streams
    if streams.dataset:
        raise ValueError(f"{source}: [streams].dataset: give a dataset or files, not both")
    for key in ("seeds", "trials"):
        if key in table:
            raise ValueError(
                f"{source}: [streams].{key}: give seeds (simulated) or files, not both"
            )
    files = []
    for name in streams.files:
        path = (base / name).resolve()
        if not path.is_file():
            what = "is a directory" if path.is_dir() else "does not exist"
            raise ValueError(f"{source}: [streams].files: {name!r} {what} ({path})")
        files.append(str(path))
    if len({Path(f).name for f in files}) != len(files):
        raise ValueError(f"{source}: [streams].files: two files share a name: {streams.files}")
    return replace(streams, seeds=(), files=tuple(files))


def _resolve_sensors(table: Mapping[str, Any], sensors: SensorsConfig) -> SensorsConfig:
    if sensors.signals and "subsets" not in table:
        return replace(sensors, subsets=())
    return sensors


def parse_config(
    data: Mapping[str, Any], source: str = "<config>", base: str | Path | None = None
) -> ExperimentConfig:
    """Check a parsed TOML document and build the config.

    Args:
        data: The document, as :func:`tomllib.loads` returns it.
        source: Name used in error messages (normally the file path).
        base: The folder ``[streams] files`` are relative to (default: the current one).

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
    entries = ()
    if isinstance(data.get("gvf"), list):  # [[gvf]]: an array of tables
        if not data["gvf"]:
            raise ValueError(f"{source}: [[gvf]]: expected at least one table, got []")
        entries = tuple(
            _build_section(source, "gvf", GVFEntry, table, f"{source}: [[gvf]] #{i + 1}")
            for i, table in enumerate(data["gvf"])
        )
        data = {name: table for name, table in data.items() if name != "gvf"}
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
    sections["streams"] = _resolve_streams(
        source, data["streams"], sections["streams"], Path(base or ".")
    )
    if "sensors" in sections:
        sections["sensors"] = _resolve_sensors(data["sensors"], sections["sensors"])
    horde = sections.pop("horde", None)
    operator = sections["streams"].operator
    gvfs = expand_horde(entries, horde, operator, source)
    if gvfs and "gvf" in sections:
        raise ValueError(f"{source}: [gvf]: one question or a Horde ([horde]), not both")
    if gvfs and "baselines" in sections:
        raise ValueError(f"{source}: [baselines]: not yet supported with [[gvf]] / [horde]")
    config = ExperimentConfig(**sections, tables=present, gvfs=gvfs)
    _check_subsets(source, config.sensors)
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
    return parse_config(data, source=str(path), base=path.parent)
