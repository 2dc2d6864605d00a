"""A config's sweep expanded into runs: one :class:`RunSpec` per (coder, sensors, stream).

A run id says what the run is and is stable across sessions, so a results directory can be
resumed: e.g. ``skc__12d__K8000__eta0.025__seed3__stream2`` or
``tc__8d__tiles4__tilings16__mem65536__stream0``. The coder's part of the id, its parameters
and its cost come from its entry in :data:`bento_gym.experiment.coders.REPRESENTATIONS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bento_gym.experiment.coders import REPRESENTATIONS, Representation, param_columns
from bento_gym.experiment.config import ExperimentConfig, GVFConfig, RunOptions
from bento_gym.signals import SENSOR_SUBSETS

__all__ = ["RunSpec", "expand", "grid_size"]


@dataclass(frozen=True)
class RunSpec:
    """One run: a coder on a sensor subset, learning the GVF on one stream."""

    representation: str
    """A name of :data:`~bento_gym.experiment.coders.REPRESENTATIONS`."""
    params: tuple[tuple[str, Any], ...]
    """The coder's parameters, as ``(name, value)`` pairs in the entry's order."""
    sensors: str
    """Name of the sensor subset (a key of :data:`bento_gym.SENSOR_SUBSETS`)."""
    stream: int
    """Stream seed."""
    trials: int
    """Trials in the stream."""
    gvf: GVFConfig
    """The question and learner."""
    options: RunOptions
    """Measurement options."""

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
        return len(SENSOR_SUBSETS[self.sensors])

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
            "trials": self.trials,
            **coder,
            "cumulant": self.gvf.cumulant,
            "gamma": self.gvf.gamma,
            "lambda": self.gvf.lam,
            "alpha": self.gvf.alpha,
            "alpha_per_active": self.gvf.alpha_per_active,
        }


def grid_size(config: ExperimentConfig) -> int:
    """Number of runs of a config, counted without building them (instant for any grid)."""
    per_subset_and_stream = sum(
        sum(1 for _ in entry.expand(config.tables[entry.table]))
        for entry in REPRESENTATIONS.values()
        if entry.table in config.tables
    )
    return per_subset_and_stream * len(config.sensors.subsets) * len(config.streams.seeds)


def expand(config: ExperimentConfig) -> list[RunSpec]:
    """All runs of a config, in a fixed order (coder, then sensors, then stream).

    Args:
        config: A validated config.

    Returns:
        One spec per run; run ids are unique.

    Raises:
        ValueError: Two distinct runs would get one id (naming both).
    """
    specs = [
        RunSpec(
            representation=entry.name,
            params=tuple(params.items()),
            sensors=sensors,
            stream=stream,
            trials=config.streams.trials,
            gvf=config.gvf,
            options=config.run,
        )
        for entry in REPRESENTATIONS.values()
        if entry.table in config.tables
        for params in entry.expand(config.tables[entry.table])
        for sensors in config.sensors.subsets
        for stream in config.streams.seeds
    ]
    seen: dict[str, RunSpec] = {}
    for spec in specs:
        other = seen.setdefault(spec.run_id, spec)
        if other is not spec:
            raise ValueError(
                f"run id {spec.run_id!r} is shared by {other.representation} {other.coder_params} "
                f"and {spec.representation} {spec.coder_params}; their rows would overwrite "
                "each other"
            )
    return specs
