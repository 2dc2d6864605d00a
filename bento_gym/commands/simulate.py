"""``bento-gym simulate``: record the paper's shuffled sorting sessions as Parquet streams.

``bento-gym simulate --streams 5 --out DIR [--trials 90] [--seed-base 0] [--jobs N]`` writes
``DIR/stream_seed{seed}_trials{trials}.parquet`` for seeds ``seed-base .. seed-base+streams-1``,
simulated in parallel processes; files already simulated by the same model are reused.
"""

from __future__ import annotations

import argparse
import time

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("--streams", type=int, default=5, help="number of streams (default 5)")
    parser.add_argument("--out", required=True, help="directory of the Parquet files")
    parser.add_argument("--trials", type=int, default=90, help="trials per stream (default 90)")
    parser.add_argument("--seed-base", type=int, default=0, help="seed of the first stream")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")


def main(args: argparse.Namespace) -> int:
    """Simulate the streams and print one line per file."""
    if args.streams < 1:
        raise ValueError(f"--streams must be >= 1, got {args.streams}")
    if args.trials < 1:
        raise ValueError(f"--trials must be >= 1, got {args.trials}")
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    from bento_gym.recording import simulate_streams
    from bento_gym.streams import read_stream

    seeds = range(args.seed_base, args.seed_base + args.streams)
    start = time.perf_counter()
    paths = simulate_streams(seeds, args.trials, args.out, jobs=args.jobs)
    for path in paths:
        df = read_stream(path)
        landed = df.attrs.get("landed", [])
        objects = df.groupby("trial", sort=True)["object"].first().tolist()
        success = sum(a == b for a, b in zip(landed, objects, strict=False))
        print(
            f"{path}: {df['trial'].nunique()} trials, {df['time'].iloc[-1] / 60:.1f} min, "
            f"{success}/{len(objects)} objects in their bins"
        )
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0
