"""What a user would otherwise pick, measured against our coders in the same run.

- :class:`NumpySelectiveKanerva`: selective Kanerva coding the way the paper author's public
  code does it — vectorised numpy Euclidean distances to every prototype, then
  ``np.argpartition`` for the ``c`` nearest. It is given our coder's prototype matrix, so it
  selects the same prototype set and the comparison is like with like.
- :class:`FaissSelectiveKanerva`: faiss' exact ``IndexFlatL2`` over the same prototypes (in the
  unit cube, float32) searched for the ``c`` nearest, on one thread; online (one query per
  call) and batched (many queries per call). PyPI ``faiss-cpu``, in the ``bench`` extra.
- :func:`pyfixedreps_tile_coder`: PyFixedReps' Rust tile coder (PyPI ``pyfixedreps-andnp``,
  installed by the ``bench`` extra). It tiles the unit cube into ``tiles**dims`` cells per tiling
  with no hashing, so the benchmark compares it with ours at the same dims, tiles and tilings.
- :func:`plain_tiles3`: the plain-Python tiles3 (:func:`representations.tile_coding.tiles`
  with an ``IHT``) on the unit cube, as a user of Sutton's reference calls it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from representations.tile_coding import IHT, tiles

__all__ = [
    "FaissSelectiveKanerva",
    "NumpySelectiveKanerva",
    "plain_tiles3",
    "pyfixedreps_tile_coder",
]


def _faiss() -> object:
    try:
        import faiss
    except ModuleNotFoundError as exc:
        raise ModuleNotFoundError(
            "the faiss peer needs the bench extra: pip install 'bento-gym[bench]'"
        ) from exc
    return faiss


class NumpySelectiveKanerva:
    """Selective Kanerva coding with numpy distances and ``np.argpartition``.

    Args:
        prototypes: (K, d) prototype matrix in the unit cube.
        low: (d,) lower bounds of the input box, scaled to 0.
        high: (d,) upper bounds of the input box, scaled to 1.
        eta: activation ratio; the ``floor(K * eta)`` nearest prototypes are active.
    """

    def __init__(
        self, prototypes: np.ndarray, low: np.ndarray, high: np.ndarray, eta: float
    ) -> None:
        prototypes = np.ascontiguousarray(prototypes, dtype=np.float64)
        if prototypes.ndim != 2 or prototypes.shape[0] < 1:
            raise ValueError(f"prototypes must be a non-empty (K, d) array, got {prototypes.shape}")
        self.prototypes = prototypes
        self.low = np.asarray(low, dtype=np.float64)
        self.span = np.asarray(high, dtype=np.float64) - self.low
        if self.low.shape != (prototypes.shape[1],) or not np.all(self.span > 0):
            raise ValueError("low and high must be (d,) arrays with high > low")
        self.n_active = int(np.floor(prototypes.shape[0] * eta))
        if not 1 <= self.n_active < prototypes.shape[0]:
            raise ValueError(f"eta must make 1 <= floor(K * eta) < K, got eta={eta}")

    @property
    def n_features(self) -> int:
        """Number of features (prototypes)."""
        return self.prototypes.shape[0]

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Indices (int64, unordered) of the ``n_active`` prototypes nearest to ``x``."""
        s = (np.asarray(x, dtype=np.float64) - self.low) / self.span
        distances = np.sqrt(np.sum((self.prototypes - s) ** 2, axis=1))
        return np.argpartition(distances, self.n_active)[: self.n_active]


class FaissSelectiveKanerva(NumpySelectiveKanerva):
    """Selective Kanerva coding with faiss' exact ``IndexFlatL2`` search for the ``c`` nearest.

    Same arguments as :class:`NumpySelectiveKanerva`. faiss runs on one thread
    (``faiss.omp_set_num_threads(1)``), as our coder does.

    Raises:
        ModuleNotFoundError: the ``bench`` extra (``faiss-cpu``) is not installed.
    """

    def __init__(
        self, prototypes: np.ndarray, low: np.ndarray, high: np.ndarray, eta: float
    ) -> None:
        super().__init__(prototypes, low, high, eta)
        faiss = _faiss()
        faiss.omp_set_num_threads(1)
        self.index = faiss.IndexFlatL2(self.prototypes.shape[1])
        self.index.add(np.ascontiguousarray(self.prototypes, dtype=np.float32))

    def _scaled(self, X: np.ndarray) -> np.ndarray:
        u = np.clip((np.asarray(X, dtype=np.float64) - self.low) / self.span, 0.0, 1.0)
        return np.ascontiguousarray(u, dtype=np.float32)

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Indices (int64, nearest first) of the ``n_active`` prototypes nearest to ``x``."""
        return self.index.search(self._scaled(x)[None, :], self.n_active)[1][0]

    def encode_batch(self, X: np.ndarray) -> np.ndarray:
        """Indices (T, n_active) of the nearest prototypes of each row of ``X`` (T, d)."""
        return self.index.search(self._scaled(X), self.n_active)[1]


def pyfixedreps_tile_coder(dims: int, tiles: int, tilings: int) -> tuple[Callable, int]:
    """PyFixedReps' tile coder on the unit cube: ``(get_indices, n_features)``.

    Args:
        dims: number of input dimensions.
        tiles: tiles per dimension of each tiling.
        tilings: number of tilings.

    Returns:
        Its ``get_indices(x)`` (one index per tiling) and its number of features,
        ``tilings * tiles**dims``.

    Raises:
        ModuleNotFoundError: the ``bench`` extra is not installed.
    """
    try:
        from PyFixedReps import TileCoder, TileCoderConfig
    except ModuleNotFoundError as exc:
        raise ModuleNotFoundError(
            "the PyFixedReps peer needs the bench extra: pip install 'bento-gym[bench]'"
        ) from exc
    coder = TileCoder(
        TileCoderConfig(tiles=tiles, tilings=tilings, dims=dims, input_ranges=[(0.0, 1.0)] * dims)
    )
    return coder.get_indices, int(coder.features())


def plain_tiles3(memory: int, tilings: int, tiles_per_dim: int) -> Callable:
    """tiles3 on the unit cube with a fresh ``IHT(memory)``: ``encode(x) -> list[int]``.

    The floats are scaled to tile units, ``x * tiles_per_dim``, as tiles3 expects; the indices
    then equal those of ``TileCoder(..., tiles_per_dim, tilings, memory=memory)``.
    """
    iht = IHT(memory)

    def encode(x: np.ndarray) -> list[int]:
        return tiles(iht, tilings, (x * tiles_per_dim).tolist())

    return encode
