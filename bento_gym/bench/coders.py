"""Our coders' encode against the peers a user would otherwise pick, in the same process.

- SKC at the paper's best setting (12-D, K=8000, eta=0.025) against
  :class:`.peers.NumpySelectiveKanerva` on the same prototypes (target: >= 20x faster, <= 15 us).
- TC at 12-D, 16 tilings of 4 tiles (target: <= 1.5 us): without hashing and with uniform
  offsets against PyFixedReps' Rust tile coder, which tiles the cube the same way (target:
  >= 2x faster); hashed into 2**20 features against the plain-Python tiles3
  (:func:`representations.tile_coding.tiles` with an ``IHT``), which gives the same indices.

Each encode is one observation, cycling through seeded uniform observations; the speed-up is
the peer's median over ours.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from bento_gym.timing import sample_ns, summarize_ns
from representations import SelectiveKanervaCoder, TileCoder

from .peers import NumpySelectiveKanerva, plain_tiles3, pyfixedreps_tile_coder
from .workloads import observations

__all__ = ["SKC", "TC", "report", "run"]

SKC = {"dims": 12, "n_prototypes": 8000, "eta": 0.025}
TC = {"dims": 12, "tiles": 4, "tilings": 16, "memory": 2**20}
STEPS = 20_000
QUICK_STEPS = 300


def _time(encode: Callable[[np.ndarray], object], xs: np.ndarray, n: int) -> dict[str, float]:
    rows = itertools.cycle(list(xs))
    return summarize_ns(sample_ns(lambda: encode(next(rows)), n=n, warmup=20))


def _row(name: str, ours: dict, peer: str, peer_summary: dict | None, **extra: object) -> dict:
    speedup = None if peer_summary is None else peer_summary["median_us"] / ours["median_us"]
    return {
        "name": name,
        "ours": ours,
        "peer": peer,
        "peer_result": peer_summary,
        "speedup": speedup,
        **extra,
    }


def run(quick: bool = False, seed: int = 0) -> dict:
    """Encode time of our SKC and TC and of their peers; speed-ups of ours over each."""
    n = QUICK_STEPS if quick else STEPS
    return {"rows": [_skc_row(n, seed), *_tc_rows(n, seed)]}


def _skc_row(n: int, seed: int) -> dict:
    dims, k, eta = SKC["dims"], SKC["n_prototypes"], SKC["eta"]
    xs = observations(dims, 1024, seed)
    ours = SelectiveKanervaCoder(np.zeros(dims), np.ones(dims), k, eta, seed)
    peer = NumpySelectiveKanerva(ours.prototypes, np.zeros(dims), np.ones(dims), eta)
    return _row(
        f"skc {dims}-D K={k} eta={eta}",
        _time(ours.encode, xs, n),
        "numpy argpartition SKC",
        _time(peer.encode, xs, max(n // 10, 50)),
        target_us=15.0,
        target_speedup=20.0,
    )


def _tc_rows(n: int, seed: int) -> list[dict]:
    dims, tiles, tilings, memory = TC["dims"], TC["tiles"], TC["tilings"], TC["memory"]
    xs = observations(dims, 1024, seed)
    # PyFixedReps has no hashing and shifts every tiling along the diagonal: compare it with
    # our dense coder with uniform offsets, which tiles the cube the same way.
    low, high = np.zeros(dims), np.ones(dims)
    dense = TileCoder(low, high, tiles, tilings, memory=None, offsets="uniform")
    name = f"tc {dims}-D {tilings}x{tiles} tiles"
    dense_name = f"{name} dense, uniform"
    ours_dense = _time(dense.encode, xs, n)
    try:
        rust_indices, _ = pyfixedreps_tile_coder(dims, tiles, tilings)
        rust = _row(
            dense_name,
            ours_dense,
            "PyFixedReps (Rust)",
            _time(rust_indices, xs, n),
            target_us=1.5,
            target_speedup=2.0,
        )
    except ModuleNotFoundError as exc:
        rust = _row(dense_name, ours_dense, "PyFixedReps (Rust)", None, error=str(exc))
    # tiles3 with an IHT computes exactly what our default coder (hashing="table") does.
    hashed = TileCoder(low, high, tiles, tilings, memory=memory)
    plain = _row(
        f"{name} hashed into {memory}",
        _time(hashed.encode, xs, n),
        "plain-Python tiles3",
        _time(plain_tiles3(memory, tilings, tiles), xs, max(n // 10, 50)),
        target_us=1.5,
    )
    return [rust, plain]


def report(result: dict) -> str:
    """Our encode against each peer, as text (microseconds)."""
    lines = [
        "Encode, one observation, one core (us): ours against peers",
        f"{'coder':<42}{'ours':>9}{'peer':>24}{'peer us':>10}{'speed-up':>10}",
    ]
    for row in result["rows"]:
        peer = row["peer_result"]
        tail = (
            f"{peer['median_us']:>10.2f}{row['speedup']:>9.1f}x"
            if peer is not None
            else f"  not measured: {row.get('error', '')}"
        )
        lines.append(f"{row['name']:<42}{row['ours']['median_us']:>9.2f}{row['peer']:>24}{tail}")
    return "\n".join(lines)
