"""The interface every coder offers, as a :class:`typing.Protocol`.

Callers that handle any coder use :meth:`Coder.features` and :meth:`Coder.features_batch`,
which always return ``(indices, values_or_None)`` — the two arguments a sparse learner takes —
so nobody branches on whether a coder returns a tuple or an array. ``encode``,
``encode_into`` and ``encode_batch`` keep each coder's own natural output.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Coder", "Indices"]

Indices = np.ndarray | tuple[np.ndarray, np.ndarray]
"""Active indices of a batch: (T, n_active) int64, or ragged ``(indices_flat, offsets)``."""


@runtime_checkable
class Coder(Protocol):
    """A feature coder: a box of inputs in, sparse active features out."""

    n_features: int
    """Length of the feature vector (indices lie in ``[0, n_features)``)."""
    n_active: int | None
    """Active features per observation, or None when the count varies (Kanerva)."""
    low: np.ndarray
    """Lower bound of each input dimension."""
    high: np.ndarray
    """Upper bound of each input dimension."""

    def encode(self, x: np.ndarray) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """The coder's own output for one observation (fresh arrays)."""
        ...

    def encode_into(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write one observation's active indices into ``out``; return the written indices."""
        ...

    def encode_batch(self, X: np.ndarray) -> Indices | tuple[np.ndarray, np.ndarray]:
        """The coder's own output for each row of ``X`` (T, d)."""
        ...

    def features(
        self, x: np.ndarray, out: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """``(indices, values or None)`` of one observation (into ``out`` when given)."""
        ...

    def features_batch(self, X: np.ndarray) -> tuple[Indices, np.ndarray | None]:
        """``(indices, values or None)`` of each row of ``X`` (T, d)."""
        ...

    def out_buffer(self) -> np.ndarray:
        """A buffer that :meth:`encode_into` and :meth:`features` accept as ``out``."""
        ...
