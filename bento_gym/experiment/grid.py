"""A config's sweep expanded into runs: one :class:`RunSpec` per (coder, sensors, stream, ...).

The sweep axes are the representations' tables, the sensor subsets, the input bounds, the
stream construction, the GVF's step sizes and the streams; every baseline of ``[baselines]``
adds one :class:`BaselineSpec` per (construction, stream).

A run id says what the run is and is stable across sessions, so a results directory can be
resumed: e.g. ``skc__12d__K8000__eta0.025__seed3__stream2`` or
``tc__8d__tiles4__tilings16__mem65536__stream0``; a non-default bounds or construction, and a
swept step size, add a part (``...__calibration__reshuffle__alpha0.3pa__stream0``), and so does
a Horde (``...__horde125-1a2b3c4d__stream0``: its size and a digest of its GVFs). A stream is
a seed, or for ``[streams] files`` the file's index in the list (its name is the row's
``stream_file``). The coder's
part of the id, its parameters and its cost come from its entry in
:data:`bento_gym.experiment.coders.REPRESENTATIONS`.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bento_gym.experiment.checks import as_tuple
from bento_gym.experiment.coders import REPRESENTATIONS, Representation, param_columns
from bento_gym.experiment.config import ExperimentConfig, GVFConfig, RunOptions
from bento_gym.experiment.gvfs import GVFEntry
from bento_gym.signals import resolve_sensors

__all__ = ["BaselineSpec", "RunSpec", "Spec", "expand", "grid_size"]


@dataclass(frozen=True)
class RunSpec:
    """One run: a coder on a sensor subset, learning the GVF on one stream."""

    representation: str
    """A name of :data:`~bento_gym.experiment.coders.REPRESENTATIONS`."""
    params: tuple[tuple[str, Any], ...]
    """The coder's parameters, as ``(name, value)`` pairs in the entry's order."""
    sensors: str
    """Name of the sensor subset (a key of :data:`bento_gym.SENSOR_SUBSETS`, or ``"custom"``)."""
    stream: int
    """Stream seed, or the index of the stream's file in ``[streams] files``."""
    trials: int
    """Trials in a simulated stream (0 for a file: it holds what was recorded)."""
    gvf: GVFConfig
    """The question and learner (one step size)."""
    options: RunOptions
    """Measurement options."""
    signals: tuple[str, ...] = ()
    """The observed signals (default: those of the built-in subset ``sensors``)."""
    bounds: str = "physical"
    """Where the coder's input bounds come from (``physical`` or ``calibration``)."""
    temperatures: bool = True
    """Whether the subset's temperature signals are observed."""
    construction: str = "sessions"
    """How the stream was built (:mod:`bento_gym.construction`)."""
    variant: str = ""
    """The step-size part of the run id when step sizes are swept, else ``""``."""
    calibration_seconds: float = 60.0
    """``calibration`` bounds: seconds at the stream's start that set them."""
    calibration_margin: float = 0.1
    """``calibration`` bounds: padding on each side, as a fraction of the range."""
    stream_file: str | None = None
    """The stream's file name, for a stream from ``[streams] files``."""
    gvfs: tuple[GVFEntry, ...] = ()
    """A Horde's questions, learned together instead of ``gvf`` (empty: the one ``gvf``)."""

    def __post_init__(self) -> None:
        if not self.signals:
            object.__setattr__(self, "signals", resolve_sensors(self.sensors))

    @property
    def stream_key(self) -> tuple[str, int]:
        """Which stream file the run learns on: ``(construction, seed)``."""
        return (self.construction, self.stream)

    @property
    def entry(self) -> Representation:
        """The representation's registry entry."""
        return REPRESENTATIONS[self.representation]

    @property
    def coder_params(self) -> dict[str, Any]:
        """The coder's parameters by name."""
        return dict(self.params)

    @property
    def dims(self) -> int:
        """Number of observed signals."""
        return len(self.signals)

    @property
    def run_id(self) -> str:
        """A stable file-name-safe id naming every swept field."""
        parts = [self.representation, self.sensors, self.entry.run_id(self.coder_params)]
        parts += _variant_parts(self)
        if self.gvfs:
            digest = hashlib.sha256(repr(self.gvfs).encode()).hexdigest()[:8]
            parts.append(f"horde{len(self.gvfs)}-{digest}")
        return "__".join([*parts, f"stream{self.stream}"])

    @property
    def cost(self) -> float:
        """Rough relative cost, to start the expensive runs first (better load balance)."""
        return self.entry.cost(self.coder_params, self.dims)

    def fields(self) -> dict[str, Any]:
        """Every config field of the run, as the leading columns of its results row."""
        params = self.coder_params
        coder = {name: params.get(name) for name in param_columns()}
        coder["seed"] = params.get("seed", 0)
        return {
            "run_id": self.run_id,
            "representation": self.representation,
            "sensors": self.sensors,
            "dims": self.dims,
            "stream": self.stream,
            **({"stream_file": self.stream_file} if self.stream_file is not None else {}),
            "trials": self.trials,
            "construction": self.construction,
            "bounds": self.bounds,
            "temperatures": self.temperatures,
            **coder,
            "cumulant": self.gvf.cumulant,
            "gamma": self.gvf.gamma,
            "lambda": self.gvf.lam,
            "alpha": self.gvf.alpha,
            "alpha_per_active": self.gvf.alpha_per_active,
        }


def _variant_parts(spec: RunSpec | BaselineSpec) -> list[str]:
    parts = [spec.bounds] if spec.bounds != "physical" else []
    if not spec.temperatures:
        parts.append("notemp")
    if spec.construction != "sessions":
        parts.append(spec.construction)
    return parts + ([spec.variant] if spec.variant else [])


@dataclass(frozen=True)
class BaselineSpec:
    """One baseline on one stream (see :mod:`bento_gym.experiment.baselines`)."""

    name: str
    """A name of :data:`~bento_gym.experiment.baselines.BASELINES`."""
    stream: int
    """Stream seed."""
    trials: int
    """Trials in the stream."""
    gvf: GVFConfig
    """The question (and, for ``bias``, the learner: one step size)."""
    options: RunOptions
    """Measurement options (the evaluation fraction)."""
    bin_seconds: float
    """``trial_lookup``: width of the time-in-trial bins."""
    construction: str = "sessions"
    """How the stream was built."""
    variant: str = ""
    """The step-size part of the run id when step sizes are swept, else ``""``."""
    stream_file: str | None = None
    """The stream's file name, for a stream from ``[streams] files``."""
    bounds: str = "physical"
    """Not used by baselines; kept so ids and columns line up with the coders' runs."""
    temperatures: bool = True
    """Not used by baselines (see ``bounds``)."""

    @property
    def representation(self) -> str:
        """The baseline's name, as the ``representation`` column."""
        return self.name

    @property
    def stream_key(self) -> tuple[str, int]:
        """Which stream file the baseline predicts: ``(construction, seed)``."""
        return (self.construction, self.stream)

    @property
    def run_id(self) -> str:
        """A stable file-name-safe id: ``baseline__<name>__...__stream<seed>``."""
        return "__".join(["baseline", self.name, *_variant_parts(self), f"stream{self.stream}"])

    @property
    def cost(self) -> float:
        """Baselines are cheap: run them last."""
        return 0.0

    def fields(self) -> dict[str, Any]:
        """The leading columns of its results row (coder fields null, ``baseline`` true)."""
        return {
            "run_id": self.run_id,
            "representation": self.name,
            "sensors": "none",
            "dims": 0,
            "stream": self.stream,
            "trials": self.trials,
            **({"stream_file": self.stream_file} if self.stream_file is not None else {}),
            "construction": self.construction,
            "bounds": self.bounds,
            "temperatures": self.temperatures,
            **{name: None for name in param_columns()},
            "seed": 0,
            "cumulant": self.gvf.cumulant,
            "gamma": self.gvf.gamma,
            "lambda": self.gvf.lam,
            "alpha": self.gvf.alpha,
            "alpha_per_active": self.gvf.alpha_per_active,
        }


Spec = RunSpec | BaselineSpec
"""Any run of a grid: a coder's or a baseline's."""


def grid_size(config: ExperimentConfig) -> int:
    """Number of runs of a config, counted without building them (instant for any grid)."""
    sensors, streams = config.sensors, config.streams
    n_streams = len(streams.files) or len(streams.seeds)
    per_subset_and_stream = sum(
        sum(1 for _ in entry.expand(config.tables[entry.table]))
        for entry in REPRESENTATIONS.values()
        if entry.table in config.tables
    )
    axes = (
        len(sensors.subsets)
        * len(as_tuple(sensors.bounds))
        * len(as_tuple(sensors.temperatures))
        * len(as_tuple(streams.construction))
        * len(config.gvf.variants())
        * n_streams
    )
    baselines = 0
    if config.baselines is not None:
        per_stream = sum(
            len(config.gvf.variants()) if name == "bias" else 1 for name in config.baselines.names
        )
        baselines = per_stream * len(as_tuple(streams.construction)) * n_streams
    return per_subset_and_stream * axes + baselines


def _describe(spec: Spec) -> str:
    params = getattr(spec, "coder_params", {})
    return f"{spec.representation} {params}" if params else spec.representation


def expand(config: ExperimentConfig) -> list[Spec]:
    """All runs of a config, in a fixed order.

    Coders first (by representation, parameters, sensors, bounds, construction, step size,
    stream), then the baselines.

    Args:
        config: A validated config.

    Returns:
        One spec per run; run ids are unique.

    Raises:
        ValueError: Two distinct runs would get one id (naming both).
    """
    sensors = config.sensors
    constructions = as_tuple(config.streams.construction)
    variants = config.gvf.variants()
    files = [Path(f).name for f in config.streams.files]
    streams = [(i, name) for i, name in enumerate(files)] or [
        (seed, None) for seed in config.streams.seeds
    ]
    specs: list[Spec] = [
        RunSpec(
            representation=entry.name,
            params=tuple(params.items()),
            sensors=subset,
            stream=stream,
            trials=0 if files else config.streams.trials,
            gvf=gvf,
            options=config.run,
            signals=sensors.subset_signals(subset, temperatures),
            bounds=bounds,
            temperatures=temperatures,
            construction=construction,
            variant=tag,
            calibration_seconds=sensors.calibration_seconds,
            calibration_margin=sensors.calibration_margin,
            stream_file=name,
            gvfs=config.gvfs,
        )
        for entry in REPRESENTATIONS.values()
        if entry.table in config.tables
        for params in entry.expand(config.tables[entry.table])
        for subset in sensors.sets()
        for bounds in as_tuple(sensors.bounds)
        for temperatures in as_tuple(sensors.temperatures)
        for construction in constructions
        for tag, gvf in variants
        for stream, name in streams
    ]
    if config.baselines is not None:
        specs += [
            BaselineSpec(
                name=name,
                stream=stream,
                trials=0 if files else config.streams.trials,
                gvf=gvf,
                options=config.run,
                bin_seconds=config.baselines.bin_seconds,
                construction=construction,
                variant=tag if name == "bias" else "",
                stream_file=file,
            )
            for name in config.baselines.names
            for construction in constructions
            for tag, gvf in (variants if name == "bias" else variants[:1])
            for stream, file in streams
        ]
    seen: dict[str, Spec] = {}
    for spec in specs:
        other = seen.setdefault(spec.run_id, spec)
        if other is not spec:
            raise ValueError(
                f"run id {spec.run_id!r} is shared by {_describe(other)} and {_describe(spec)}; "
                "their rows would overwrite each other"
            )
    return specs
