"""representations: sparse feature coders (tile coding, Kanerva, selective Kanerva).

Every coder is a plain object with ``n_features``, ``n_active`` (None when the count varies),
``low``, ``high``, ``encode(x)`` and ``encode_batch(X)``; the Gymnasium wrappers put a coder
behind an env's Box observation space.
"""

from .kanerva import KanervaCoder, SelectiveKanervaCoder
from .tile_coding import IHT, TileCoder, tiles, tileswrap
from .wrappers import (
    KanervaCoding,
    RealValuedSelectiveKanervaCoding,
    SelectiveKanervaCoding,
    TileCoding,
)

__all__ = [  # noqa: RUF022 (grouped by kind, as in gymnasium.wrappers)
    # coders
    "KanervaCoder",
    "SelectiveKanervaCoder",
    "TileCoder",
    # tiles3 functional API
    "IHT",
    "tiles",
    "tileswrap",
    # Gymnasium wrappers
    "KanervaCoding",
    "RealValuedSelectiveKanervaCoding",
    "SelectiveKanervaCoding",
    "TileCoding",
]
