"""Our coders' encode against peers and against measured compute floors, in one process.

- SKC at the paper's best setting (12-D, K=8000, eta=0.025), online (one observation per
  call) against :class:`.peers.NumpySelectiveKanerva` (target >= 30x) and faiss'
  ``IndexFlatL2`` one query at a time (target >= 10x), all on the same prototypes; batched
  (``encode_batch``) against faiss batched. Our batch must be >= 2x faster per observation
  than our online encode, and our online encode within 3x of its floor (:mod:`.floors`).
- TC at 12-D, 16 tilings of 4 tiles: without hashing and with uniform offsets against
  PyFixedReps' Rust tile coder, which tiles the cube the same way (target >= 2x); hashed into
  2**20 features against the plain-Python tiles3 (same indices). Each also against its floor.

Online encodes cycle through seeded uniform observations; every ratio is between medians
measured in this run, so it carries across machines better than the microseconds do.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from bento_gym.timing import sample_ns, summarize_ns
from representations import SelectiveKanervaCoder, TileCoder

from .cpu import cpu_target, describe
from .floors import skc_floor_us, tc_floor_us
from .peers import (
    FaissSelectiveKanerva,
    NumpySelectiveKanerva,
    plain_tiles3,
    pyfixedreps_tile_coder,
)
from .workloads import observations

__all__ = ["SKC", "TC", "report", "run"]

SKC = {"dims": 12, "n_prototypes": 8000, "eta": 0.025}
TC = {"dims": 12, "tiles": 4, "tilings": 16, "memory": 2**20}
STEPS = 20_000
QUICK_STEPS = 300
BATCH = 8192
QUICK_BATCH = 512
CHUNK = 128
"""Rows per ``encode_batch`` call (and per floor call): many queries, still a short call."""
TARGETS = {"numpy": 30.0, "faiss online": 10.0, "pyfixedreps": 2.0, "batch": 2.0, "floor": 3.0}


def _time(encode: Callable[[np.ndarray], object], xs: np.ndarray, n: int) -> dict[str, float]:
    rows = itertools.cycle(list(xs))
    return summarize_ns(sample_ns(lambda: encode(next(rows)), n=n, warmup=20))


def _time_batch(encode_batch: Callable[[np.ndarray], object], X: np.ndarray) -> dict[str, float]:
    """Per-observation summary of ``encode_batch`` over the chunks of ``CHUNK`` rows of ``X``.

    Short calls, like the online ones: the median then drops the calls the OS preempted on a
    shared machine, which one long call could not.
    """
    chunks = itertools.cycle([X[i : i + CHUNK] for i in range(0, len(X) - CHUNK + 1, CHUNK)])
    summary = summarize_ns(sample_ns(lambda: encode_batch(next(chunks)), n=len(X) // CHUNK))
    return {**summary, **{k: summary[k] / CHUNK for k in ("median_us", "p99_us", "max_us")}}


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


def _floor(name: str, ours_us: float, floor_us: float, **extra: object) -> dict:
    return {
        "name": name,
        "ours_us": ours_us,
        "floor_us": floor_us,
        "over_floor": ours_us / floor_us,
        **extra,
    }


def run(quick: bool = False, seed: int = 0) -> dict:
    """Encode times of our SKC and TC, their peers and their floors, and the ratios."""
    n = QUICK_STEPS if quick else STEPS
    batch = QUICK_BATCH if quick else BATCH
    skc = _skc(n, batch, seed)
    tc = _tc(n, batch, seed)
    return {
        "cpu": cpu_target(),
        "rows": skc["rows"] + tc["rows"],
        "floors": skc["floors"] + tc["floors"],
        "batch": skc["batch"],
    }


def _skc(n: int, batch: int, seed: int) -> dict:
    dims, k, eta = SKC["dims"], SKC["n_prototypes"], SKC["eta"]
    xs = observations(dims, 1024, seed)
    X = observations(dims, batch, seed + 1)
    low, high = np.zeros(dims), np.ones(dims)
    ours = SelectiveKanervaCoder(low, high, k, eta, seed)
    name = f"skc {dims}-D K={k} eta={eta}"
    online = _time(ours.encode, xs, n)
    batched = _time_batch(ours.encode_batch, X)
    numpy_peer = NumpySelectiveKanerva(ours.prototypes, low, high, eta)
    rows = [
        _row(
            name,
            online,
            "numpy argpartition SKC",
            _time(numpy_peer.encode, xs, max(n // 10, 50)),
            target_speedup=TARGETS["numpy"],
        )
    ]
    try:
        faiss_peer = FaissSelectiveKanerva(ours.prototypes, low, high, eta)
    except ModuleNotFoundError as exc:
        rows.append(_row(name, online, "faiss IndexFlatL2 online", None, error=str(exc)))
        rows.append(_row(f"{name} batch", batched, "faiss IndexFlatL2 batch", None))
    else:
        rows.append(
            _row(
                name,
                online,
                "faiss IndexFlatL2 online",
                _time(faiss_peer.encode, xs, max(n // 10, 50)),
                target_speedup=TARGETS["faiss online"],
            )
        )
        rows.append(
            _row(
                f"{name} batch",
                batched,
                "faiss IndexFlatL2 batch",
                _time_batch(faiss_peer.encode_batch, X),
            )
        )
    floor_us = skc_floor_us(ours, X, CHUNK)
    floors = [
        _floor(name, online["median_us"], floor_us, target=TARGETS["floor"]),
        _floor(f"{name} batch", batched["median_us"], floor_us),
    ]
    speedup = online["median_us"] / batched["median_us"]
    batch_row = {
        "name": name,
        "online_us": online["median_us"],
        "batch_us": batched["median_us"],
        "batch_rows": CHUNK,
        "speedup": speedup,
        "target": TARGETS["batch"],
    }
    return {"rows": rows, "floors": floors, "batch": batch_row}


def _tc(n: int, batch: int, seed: int) -> dict:
    dims, tiles, tilings, memory = TC["dims"], TC["tiles"], TC["tilings"], TC["memory"]
    xs = observations(dims, 1024, seed)
    X = observations(dims, batch, seed + 1)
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
            target_speedup=TARGETS["pyfixedreps"],
        )
    except ModuleNotFoundError as exc:
        rust = _row(dense_name, ours_dense, "PyFixedReps (Rust)", None, error=str(exc))
    # tiles3 with an IHT computes exactly what our default coder (hashing="table") does.
    hashed = TileCoder(low, high, tiles, tilings, memory=memory)
    hashed_name = f"{name} hashed into {memory}"
    ours_hashed = _time(hashed.encode, xs, n)
    plain = _row(
        hashed_name,
        ours_hashed,
        "plain-Python tiles3",
        _time(plain_tiles3(memory, tilings, tiles), xs, max(n // 10, 50)),
    )
    floors = [
        _floor(dense_name, ours_dense["median_us"], tc_floor_us(dense, X, CHUNK)),
        _floor(hashed_name, ours_hashed["median_us"], tc_floor_us(hashed, X, CHUNK)),
    ]
    return {"rows": [rust, plain], "floors": floors}


def report(result: dict) -> str:
    """Our encode against each peer and each floor, as text (microseconds)."""
    lines = [
        describe(result["cpu"]),
        "Encode, one core (us per observation): ours against peers",
        f"{'coder':<42}{'ours':>9}{'peer':>26}{'peer us':>10}{'speed-up':>10}",
    ]
    for row in result["rows"]:
        peer = row["peer_result"]
        tail = (
            f"{peer['median_us']:>10.2f}{row['speedup']:>9.1f}x"
            if peer is not None
            else f"  not measured: {row.get('error', '')}"
        )
        lines.append(f"{row['name']:<42}{row['ours']['median_us']:>9.2f}{row['peer']:>26}{tail}")
    lines.append(
        f"{'ours against the compute floor':<42}{'ours':>9}{'floor':>10}{'ours/floor':>12}"
    )
    for row in result["floors"]:
        lines.append(
            f"{row['name']:<42}{row['ours_us']:>9.2f}{row['floor_us']:>10.2f}"
            f"{row['over_floor']:>11.1f}x"
        )
    b = result["batch"]
    lines.append(
        f"{b['name']}: encode_batch of {b['batch_rows']} rows {b['batch_us']:.2f} us per"
        f" observation, online {b['online_us']:.2f} us: {b['speedup']:.1f}x"
    )
    return "\n".join(lines)
