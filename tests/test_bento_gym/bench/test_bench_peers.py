"""The benchmark's peers compute what our coders compute, so their ratios compare like with like."""

import sys

import numpy as np
import pytest
from references.tiles3 import splitmix64

from bento_gym.bench import floors, peers
from representations import SelectiveKanervaCoder, TileCoder


def _nearest_by_sort(prototypes, u, c):
    """Reference: the c prototypes with the smallest Euclidean distance, by a full sort."""
    p = np.asarray(prototypes, dtype=np.float64)
    d2 = [sum((p[k, i] - u[i]) ** 2 for i in range(u.size)) for k in range(p.shape[0])]
    return set(np.argsort(d2, kind="stable")[:c].tolist())


@pytest.mark.parametrize(("dims", "k", "eta"), [(2, 1000, 0.025), (12, 8000, 0.025), (5, 300, 0.1)])
def test_numpy_skc_selects_our_prototype_set(dims, k, eta):
    rng = np.random.default_rng(dims)
    low, high = -rng.random(dims) * 3, rng.random(dims) * 2 + 0.5
    ours = SelectiveKanervaCoder(low, high, k, eta, seed=7)
    peer = peers.NumpySelectiveKanerva(ours.prototypes, low, high, eta)
    assert peer.n_features == ours.n_features and peer.n_active == ours.n_active
    for x in low + rng.random((20, dims)) * (high - low):
        got = peer.encode(x)
        assert got.dtype == np.int64 and got.shape == (ours.n_active,)
        assert set(got.tolist()) == set(ours.encode(x).tolist())


def test_numpy_skc_matches_a_full_sort():
    rng = np.random.default_rng(1)
    prototypes = rng.random((400, 3))
    peer = peers.NumpySelectiveKanerva(prototypes, np.zeros(3), np.full(3, 2.0), 0.05)
    for x in rng.random((10, 3)) * 2:
        assert set(peer.encode(x).tolist()) == _nearest_by_sort(prototypes, x / 2, 20)


def test_numpy_skc_rejects_bad_arguments():
    with pytest.raises(ValueError, match="prototypes"):
        peers.NumpySelectiveKanerva(np.zeros(5), np.zeros(1), np.ones(1), 0.5)
    with pytest.raises(ValueError, match="low and high"):
        peers.NumpySelectiveKanerva(np.zeros((5, 2)), np.zeros(2), np.zeros(2), 0.5)
    with pytest.raises(ValueError, match="eta"):
        peers.NumpySelectiveKanerva(np.zeros((5, 2)), np.zeros(2), np.ones(2), 0.01)


def test_plain_tiles3_gives_our_hashed_tile_indices():
    dims, tiles, tilings, memory = 12, 4, 16, 2**14
    ours = TileCoder(np.zeros(dims), np.ones(dims), tiles, tilings, memory=memory)
    plain = peers.plain_tiles3(memory, tilings, tiles)
    xs = np.random.default_rng(2).random((300, dims))
    xs[::7] = xs[0]  # revisits: both must return the stored indices again
    for x in xs:
        assert plain(x) == ours.encode(x).tolist()


def test_pyfixedreps_tiles_the_cube_like_our_dense_uniform_coder():
    dims, tiles, tilings = 12, 4, 16
    rust, n_features = peers.pyfixedreps_tile_coder(dims, tiles, tilings)
    assert n_features == tilings * tiles**dims
    ours = TileCoder(np.zeros(dims), np.ones(dims), tiles, tilings, memory=None, offsets="uniform")
    radix = tiles + 1  # ours keeps one more tile per dimension for the offset top edge
    # away from the top edge (where PyFixedReps clips and ours does not) the cells agree
    xs = np.random.default_rng(3).random((500, dims)) * (1 - 1 / tiles)
    for x in xs:
        theirs, mine = np.asarray(rust(x), dtype=np.int64), ours.encode(x)
        assert theirs.shape == mine.shape == (tilings,)
        t = np.arange(tilings)
        np.testing.assert_array_equal(theirs // tiles**dims, t)
        np.testing.assert_array_equal(mine // radix**dims, t)
        # PyFixedReps: dimension 0 is the least significant digit; ours: row-major
        their_cells = (theirs[:, None] % tiles**dims) // tiles ** np.arange(dims) % tiles
        my_cells = np.stack(np.unravel_index(mine % radix**dims, (radix,) * dims), axis=1)
        np.testing.assert_array_equal(their_cells, my_cells)
        # and the cells are those of the definition: floor(x * tiles + t / tilings)
        np.testing.assert_array_equal(
            my_cells, np.floor(x[None, :] * tiles + t[:, None] / tilings).astype(np.int64)
        )


def test_pyfixedreps_missing_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "PyFixedReps", None)
    with pytest.raises(ModuleNotFoundError, match=r"bento-gym\[bench\]"):
        peers.pyfixedreps_tile_coder(2, 4, 4)


def _exact_d2(prototypes, u):
    p = np.asarray(prototypes, dtype=np.float64)
    return ((p - u) ** 2).sum(axis=1)


def _same_set_ties_aside(got, expected, d2, rel=1e-5):
    """Equal sets, except members whose distance ties the c-th distance (to float32 rounding)."""
    kth = np.sort(d2)[len(expected) - 1]
    differ = set(got) ^ set(expected)
    return all(abs(d2[i] - kth) <= rel * kth for i in differ) and len(set(got)) == len(expected)


@pytest.mark.parametrize(("dims", "k", "eta"), [(2, 1000, 0.025), (12, 8000, 0.025), (5, 300, 0.1)])
def test_faiss_skc_selects_our_prototype_set(dims, k, eta):
    rng = np.random.default_rng(10 + dims)
    low, high = -rng.random(dims) * 3, rng.random(dims) * 2 + 0.5
    ours = SelectiveKanervaCoder(low, high, k, eta, seed=3)
    peer = peers.FaissSelectiveKanerva(ours.prototypes, low, high, eta)
    X = low + rng.random((40, dims)) * (high - low)
    batch = peer.encode_batch(X)
    assert batch.shape == (40, ours.c)
    for x, row in zip(X, batch, strict=True):
        expected = ours.encode(x).tolist()
        d2 = _exact_d2(ours.prototypes, ours.scale(x))
        online = peer.encode(x)
        assert online.shape == (ours.c,)
        assert _same_set_ties_aside(online.tolist(), expected, d2)
        assert _same_set_ties_aside(row.tolist(), expected, d2)


def test_faiss_missing_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "faiss", None)
    with pytest.raises(ModuleNotFoundError, match=r"bento-gym\[bench\]"):
        peers.FaissSelectiveKanerva(np.zeros((5, 2)), np.zeros(2), np.ones(2), 0.5)


def test_skc_floor_computes_every_distance_of_the_same_prototypes():
    coder = SelectiveKanervaCoder(np.zeros(12), np.ones(12), 5000, 0.025, seed=1)
    X = np.random.default_rng(4).random((3, 12))
    dist = np.empty(coder.n_features, dtype=np.float32)
    u = np.empty(12, dtype=np.float32)
    out = coder.out_buffer()
    floors._skc_floor(X, coder._fparams, coder._protos, coder.n_features, dist, u, out)
    # float32 sums in dimension order, as the coder documents: the last row's distances
    p, v = coder.prototypes, X[-1].astype(np.float32)
    ref = np.zeros(coder.n_features, dtype=np.float32)
    for j in range(12):
        ref += (p[:, j] - v[j]) ** 2
    np.testing.assert_array_equal(dist, ref)
    np.testing.assert_array_equal(out, np.arange(coder.c) + 2)
    assert floors.skc_floor_us(coder, X, chunk=3) > 0


@pytest.mark.parametrize("memory", [None, 2**12])
def test_tc_floor_is_the_coordinate_and_hash_arithmetic(memory):
    coder = TileCoder(np.zeros(4), np.ones(4), 3, 8, memory=memory)
    X = np.random.default_rng(5).random((6, 4))
    out = coder.out_buffer()
    table = np.zeros(2, dtype=np.int64)
    mode = floors.MODE_DENSE if memory is None else floors.MODE_MODULAR
    floors._tc_floor(X, coder._fparams, coder._geom, table, mode, memory or 0, out)
    dense = TileCoder(np.zeros(4), np.ones(4), 3, 8).encode(X[-1]).tolist()
    expected = dense if memory is None else [splitmix64(k) % memory for k in dense]
    assert out.tolist() == expected
    assert floors.tc_floor_us(coder, X, chunk=2) > 0
