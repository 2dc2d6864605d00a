"""A config's sweep expanded into runs: one :class:`RunSpec` per (coder, sensors, stream).

A run id says what the run is and is stable across sessions, so a results directory can be
resumed: e.g. ``skc__12d__K8000__eta0.025__seed3__stream2`` or
``tc__8d__tiles4__tilings16__mem65536__stream0``. A stream is a seed, or for ``[streams]
files`` the file's index in the list (its name is the row's ``stream_file``). The coder's
part of the id, its parameters and its cost come from its entry in
:data:`bento_gym.experiment.coders.REPRESENTATIONS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bento_gym.experiment.coders import REPRESENTATIONS, Representation, param_columns
from bento_gym.experiment.config import CUSTOM, ExperimentConfig, GVFConfig, RunOptions
from bento_gym.signals import SENSOR_SUBSETS

__all__ = ["RunSpec", "expand"]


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
    """The question and learner."""
    options: RunOptions
    """Measurement options."""
    stream_file: str | None = None
    """The stream's file name, for a stream from ``[streams] files``."""
    custom: tuple[str, ...] = ()
    """The signals of a custom subset (``[sensors] signals``); empty for a named one."""

    @property
    def signals(self) -> tuple[str, ...]:
        """The observed signals."""
        return self.custom or SENSOR_SUBSETS[self.sensors]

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
        coder = self.entry.run_id(self.coder_params)
        return f"{self.representation}__{self.sensors}__{coder}__stream{self.stream}"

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
            **coder,
            "cumulant": self.gvf.cumulant,
            "gamma": self.gvf.gamma,
            "lambda": self.gvf.lam,
            "alpha": self.gvf.alpha,
            "alpha_per_active": self.gvf.alpha_per_active,
        }


def expand(config: ExperimentConfig) -> list[RunSpec]:
    """All runs of a config, in a fixed order (coder, then sensors, then stream).

    Args:
        config: A validated config.

    Returns:
        One spec per run; run ids are unique.
    """
    files = [Path(f).name for f in config.streams.files]
    streams = [(i, name) for i, name in enumerate(files)] or [
        (seed, None) for seed in config.streams.seeds
    ]
    return [
        RunSpec(
            representation=entry.name,
            params=tuple(params.items()),
            sensors=sensors,
            stream=stream,
            trials=0 if files else config.streams.trials,
            gvf=config.gvf,
            options=config.run,
            stream_file=name,
            custom=signals if sensors == CUSTOM else (),
        )
        for entry in REPRESENTATIONS.values()
        if entry.table in config.tables
        for params in entry.expand(config.tables[entry.table])
        for sensors, signals in config.sensors.sets().items()
        for stream, name in streams
    ]
