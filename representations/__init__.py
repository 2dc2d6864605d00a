"""representations: sparse feature coders (tile coding, Kanerva, selective Kanerva).

Every coder is a plain object (no Gymnasium needed) with:

- ``n_features`` (length of the feature vector), ``n_active`` (active count, or None for
  ``KanervaCoder`` whose count varies), ``low`` and ``high`` (the input box);
- ``encode(x)``: fresh int64 active indices for one observation (``(indices, values)`` for a
  real-valued ``SelectiveKanervaCoder``);
- ``encode_batch(X)``: (T, n_active) int64 for a (T, d) stream (real-valued: ``(indices,
  values)`` both (T, c); Kanerva: ragged ``(indices_flat, offsets)`` with T + 1 offsets);
- ``encode_into(x, out)``: writes into ``out`` (from ``out_buffer()``) without allocating;
- ``features(x, out=None)`` and ``features_batch(X)``: always ``(indices, values_or_None)``,
  the learner's two arguments, whatever the coder (:class:`representations.protocol.Coder`).

Inputs outside the box (and +-inf) are clipped to it; NaN and a wrong length raise
``ValueError``. Coders own scratch buffers: one coder must not be used from two threads at
once. The Gymnasium wrappers put a coder behind an env's Box observation space.
"""

from .kanerva import KanervaCoder, SelectiveKanervaCoder
from .protocol import Coder
from .tile_coding import IHT, TileCoder, tiles, tileswrap
from .wrappers import (
    KanervaCoding,
    RealValuedSelectiveKanervaCoding,
    SelectiveKanervaCoding,
    TileCoding,
)

__all__ = [  # noqa: RUF022 (grouped by kind, as in gymnasium.wrappers)
    # coders
    "Coder",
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
