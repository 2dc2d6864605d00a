"""Our coders' encode against the peers a user would otherwise pick, in the same process.

- SKC at the paper's best setting (12-D, K=8000, eta=0.025) against
  :class:`.peers.NumpySelectiveKanerva` on the same prototypes (target: >= 20x faster, <= 15 us).
- TC at 12-D, 16 tilings of 4 tiles against PyFixedReps' Rust tile coder with the same dims,
  tiles and tilings (target: >= 2x faster, <= 1.5 us), and against the plain-Python tiles3
  (:func:`representations.tile_coding.tiles`) with the same tilings, tile width and memory.

Each encode is one observation, cycling through seeded uniform observations; the speed-up is
the peer's median over ours.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
from representations.tile_coding import IHT
from representations.tile_coding import tiles as tiles3

from .peers import NumpySelectiveKanerva, pyfixedreps_tile_coder
from .timing import sample_ns, summarize_ns
from .workloads import kanerva_coder, observations, tile_coder

__all__ = ["SKC", "TC", "report", "run"]

SKC = {"dims": 12, "n_prototypes": 8000, "eta": 0.025}
TC = {"dims": 12, "tiles": 4, "tilings": 16}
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
    ours = kanerva_coder(dims, k, eta, seed)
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
    dims, tiles, tilings = TC["dims"], TC["tiles"], TC["tilings"]
    xs = observations(dims, 1024, seed)
    name = f"tc {dims}-D {tilings} tilings x {tiles} tiles"
    memory = tilings * tiles**dims
    try:
        rust_indices, memory = pyfixedreps_tile_coder(dims, tiles, tilings)
    except ModuleNotFoundError as exc:
        rust_indices, rust_error = None, str(exc)
    ours = _time(tile_coder(dims, tiles, tilings, memory).encode, xs, n)
    if rust_indices is None:
        rust = _row(name, ours, "PyFixedReps (Rust)", None, error=rust_error)
    else:
        rust = _row(
            name,
            ours,
            "PyFixedReps (Rust)",
            _time(rust_indices, xs, n),
            target_us=1.5,
            target_speedup=2.0,
        )
    iht = IHT(memory)
    plain = _row(
        name,
        ours,
        "plain-Python tiles3",
        _time(lambda x: tiles3(iht, tilings, (x * tiles).tolist()), xs, max(n // 10, 50)),
    )
    return [rust, plain]


def report(result: dict) -> str:
    """Our encode against each peer, as text (microseconds)."""
    lines = [
        "Encode, one observation, one core (us): ours against peers",
        f"{'coder':<34}{'ours':>9}{'peer':>24}{'peer us':>10}{'speed-up':>10}",
    ]
    for row in result["rows"]:
        peer = row["peer_result"]
        tail = (
            f"{peer['median_us']:>10.2f}{row['speedup']:>9.1f}x"
            if peer is not None
            else f"  not measured: {row.get('error', '')}"
        )
        lines.append(f"{row['name']:<34}{row['ours']['median_us']:>9.2f}{row['peer']:>24}{tail}")
    return "\n".join(lines)
