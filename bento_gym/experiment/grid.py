"""A config's sweep expanded into runs: one :class:`RunSpec` per (coder, sensors, stream).

A run id says what the run is and is stable across sessions, so a results directory can be
resumed: e.g. ``skc__12d__K8000__eta0.025__seed3__stream2`` or
``tc__8d__tiles4__tilings16__mem65536__stream0``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

from bento_gym.experiment.config import ExperimentConfig, GVFConfig, RunOptions
from bento_gym.signals import SENSOR_SUBSETS

__all__ = ["REPRESENTATIONS", "RunSpec", "expand"]

REPRESENTATIONS: tuple[str, ...] = ("tc", "skc", "skc_real", "kanerva")
"""Values of the ``representation`` column."""


@dataclass(frozen=True)
class RunSpec:
    """One run: a coder on a sensor subset, learning the GVF on one stream."""

    representation: str
    """One of :data:`REPRESENTATIONS`."""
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
    seed: int = 0
    """Prototype seed (0 for tile coding, which has no random parts)."""
    tiles: int | None = None
    """Tile coding: tiles per dimension."""
    tilings: int | None = None
    """Tile coding: number of tilings."""
    memory: int | None = None
    """Tile coding: hashing memory size."""
    prototypes: int | None = None
    """Kanerva and selective Kanerva: number of prototypes."""
    eta: float | None = None
    """Selective Kanerva: activation ratio."""
    radius: float | None = None
    """Kanerva: activation radius."""

    @property
    def dims(self) -> int:
        """Number of observed signals."""
        return len(SENSOR_SUBSETS[self.sensors])

    @property
    def run_id(self) -> str:
        """A stable file-name-safe id naming every swept field."""
        if self.representation == "tc":
            coder = f"tiles{self.tiles}__tilings{self.tilings}__mem{self.memory}"
        elif self.representation == "kanerva":
            coder = f"K{self.prototypes}__r{self.radius:g}__seed{self.seed}"
        else:
            coder = f"K{self.prototypes}__eta{self.eta:g}__seed{self.seed}"
        return f"{self.representation}__{self.sensors}__{coder}__stream{self.stream}"

    @property
    def cost(self) -> float:
        """Rough relative cost, to start the expensive runs first (better load balance)."""
        if self.prototypes is not None:
            return float(self.prototypes * (self.dims + 2))
        return float(self.tilings * self.dims * 10)

    def fields(self) -> dict[str, Any]:
        """Every config field of the run, as the leading columns of its results row."""
        return {
            "run_id": self.run_id,
            "representation": self.representation,
            "sensors": self.sensors,
            "dims": self.dims,
            "stream": self.stream,
            "trials": self.trials,
            "seed": self.seed,
            "tiles": self.tiles,
            "tilings": self.tilings,
            "memory": self.memory,
            "prototypes": self.prototypes,
            "eta": self.eta,
            "radius": self.radius,
            "cumulant": self.gvf.cumulant,
            "gamma": self.gvf.gamma,
            "lambda": self.gvf.lam,
            "alpha": self.gvf.alpha,
            "alpha_per_active": self.gvf.alpha_per_active,
        }


def _coders(config: ExperimentConfig) -> list[dict[str, Any]]:
    coders: list[dict[str, Any]] = []
    tc = config.tile_coding
    if tc is not None:
        for tiles, tilings, memory in itertools.product(tc.tiles, tc.tilings, tc.memory):
            coders.append(
                {"representation": "tc", "tiles": tiles, "tilings": tilings, "memory": memory}
            )
    skc = config.selective_kanerva
    if skc is not None:
        for real, k, eta, seed in itertools.product(
            skc.real_valued, skc.prototypes, skc.eta, skc.seeds
        ):
            name = "skc_real" if real else "skc"
            coders.append({"representation": name, "prototypes": k, "eta": eta, "seed": seed})
    kan = config.kanerva
    if kan is not None:
        for k, radius, seed in itertools.product(kan.prototypes, kan.radius, kan.seeds):
            coders.append(
                {"representation": "kanerva", "prototypes": k, "radius": radius, "seed": seed}
            )
    return coders


def expand(config: ExperimentConfig) -> list[RunSpec]:
    """All runs of a config, in a fixed order (coder, then sensors, then stream).

    Args:
        config: A validated config.

    Returns:
        One spec per run; run ids are unique.
    """
    specs = [
        RunSpec(
            sensors=sensors,
            stream=stream,
            trials=config.streams.trials,
            gvf=config.gvf,
            options=config.run,
            **coder,
        )
        for coder in _coders(config)
        for sensors in config.sensors.subsets
        for stream in config.streams.seeds
    ]
    return specs
