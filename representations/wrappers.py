"""Gymnasium observation wrappers that replace a Box observation by its sparse features.

Each wrapper takes the bounds from the wrapped env's Box observation space (``TypeError`` for
another space, ``ValueError`` for infinite bounds), builds its coder, records its constructor
arguments and sets an observation space that describes the output exactly:

============================== ==================================================================
wrapper                        observation and space
============================== ==================================================================
``TileCoding``                 int64 (tilings,): ``Box(0, n_features - 1, (tilings,), int64)``
``KanervaCoding``              ascending int64, any length: ``Sequence(Discrete(K), stack=True)``
``SelectiveKanervaCoding``     ascending int64 (c,): ``Box(0, K - 1, (c,), int64)``
``RealValuedSelective...``     ``{"indices": Box(0, K - 1, (c,), int64),
                               "values": Box(1 / c, 1, (c,), float64)}`` as a ``Dict``
============================== ==================================================================

The inner env's ``info`` passes through unchanged; the coder is available as ``coder``.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._validation import bounds_from_box
from .kanerva import KanervaCoder, SelectiveKanervaCoder
from .tile_coding import TileCoder

__all__ = [
    "KanervaCoding",
    "RealValuedSelectiveKanervaCoding",
    "SelectiveKanervaCoding",
    "TileCoding",
]


def _index_box(n_features: int, count: int) -> spaces.Box:
    return spaces.Box(0, n_features - 1, shape=(count,), dtype=np.int64)


class TileCoding(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Observation -> the active tile of each tiling (see ``TileCoder``)."""

    def __init__(
        self,
        env: gym.Env,
        tiles: int | Sequence[int],
        tilings: int,
        memory: int | None = None,
        hashing: str = "table",
        wrap: bool | Sequence[bool] = False,
        offsets: str = "asymmetric",
    ) -> None:
        """Wrap ``env``; the arguments after it are those of ``TileCoder``."""
        low, high = bounds_from_box(env.observation_space, "TileCoding")
        coder = TileCoder(low, high, tiles, tilings, memory, hashing, wrap, offsets)
        gym.utils.RecordConstructorArgs.__init__(
            self,
            tiles=tiles,
            tilings=tilings,
            memory=memory,
            hashing=hashing,
            wrap=wrap,
            offsets=offsets,
        )
        gym.ObservationWrapper.__init__(self, env)
        self.coder = coder
        self.observation_space = _index_box(coder.n_features, coder.n_active)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Encode one observation."""
        return self.coder.encode(np.ravel(observation))


class KanervaCoding(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Observation -> the prototypes within ``radius`` (see ``KanervaCoder``)."""

    def __init__(self, env: gym.Env, n_prototypes: int, radius: float, seed: int) -> None:
        """Wrap ``env``; the arguments after it are those of ``KanervaCoder``."""
        low, high = bounds_from_box(env.observation_space, "KanervaCoding")
        coder = KanervaCoder(low, high, n_prototypes, radius, seed)
        gym.utils.RecordConstructorArgs.__init__(
            self, n_prototypes=n_prototypes, radius=radius, seed=seed
        )
        gym.ObservationWrapper.__init__(self, env)
        self.coder = coder
        self.observation_space = spaces.Sequence(spaces.Discrete(coder.n_features), stack=True)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Encode one observation."""
        return self.coder.encode(np.ravel(observation))


class SelectiveKanervaCoding(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Observation -> the ``floor(K * eta)`` nearest prototypes (see ``SelectiveKanervaCoder``)."""

    def __init__(
        self, env: gym.Env, n_prototypes: int, eta: float, seed: int, precision: str = "float32"
    ) -> None:
        """Wrap ``env``; the arguments after it are those of ``SelectiveKanervaCoder``."""
        low, high = bounds_from_box(env.observation_space, "SelectiveKanervaCoding")
        coder = SelectiveKanervaCoder(low, high, n_prototypes, eta, seed, precision=precision)
        gym.utils.RecordConstructorArgs.__init__(
            self, n_prototypes=n_prototypes, eta=eta, seed=seed, precision=precision
        )
        gym.ObservationWrapper.__init__(self, env)
        self.coder = coder
        self.observation_space = _index_box(coder.n_features, coder.n_active)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """Encode one observation."""
        return self.coder.encode(np.ravel(observation))


class RealValuedSelectiveKanervaCoding(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Observation -> ``{"indices", "values"}`` of the nearest prototypes, ranked by distance."""

    def __init__(
        self, env: gym.Env, n_prototypes: int, eta: float, seed: int, precision: str = "float32"
    ) -> None:
        """Wrap ``env``; the arguments after it are those of ``SelectiveKanervaCoder``."""
        low, high = bounds_from_box(env.observation_space, "RealValuedSelectiveKanervaCoding")
        coder = SelectiveKanervaCoder(low, high, n_prototypes, eta, seed, True, precision)
        gym.utils.RecordConstructorArgs.__init__(
            self, n_prototypes=n_prototypes, eta=eta, seed=seed, precision=precision
        )
        gym.ObservationWrapper.__init__(self, env)
        self.coder = coder
        c = coder.n_active
        self.observation_space = spaces.Dict(
            {
                "indices": _index_box(coder.n_features, c),
                "values": spaces.Box(1.0 / c, 1.0, shape=(c,), dtype=np.float64),
            }
        )

    def observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        """Encode one observation."""
        indices, values = self.coder.encode(np.ravel(observation))
        return {"indices": indices, "values": values}
