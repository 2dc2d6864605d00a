"""``bento-gym simulate``: record the paper's shuffled sorting sessions as Parquet streams.

``bento-gym simulate --streams 5 --out DIR [--trials 90] [--seed-base 0] [--jobs N]`` writes
``DIR/stream_seed{seed}_trials{trials}.parquet`` for seeds ``seed-base .. seed-base+streams-1``,
simulated in parallel processes; files already simulated by the same model are reused.

``bento-gym simulate --verify [--dataset NAME]`` instead re-simulates the canonical streams
shipped with the package (default ``paper_icorr2017``) and prints, per stream, whether this
machine reproduces them bit for bit, and where the first difference is if not (exit status 1).
"""

from __future__ import annotations

import argparse
import time

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("--streams", type=int, default=5, help="number of streams (default 5)")
    parser.add_argument("--out", default=None, help="directory of the Parquet files")
    parser.add_argument("--trials", type=int, default=90, help="trials per stream (default 90)")
    parser.add_argument("--seed-base", type=int, default=0, help="seed of the first stream")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    parser.add_argument(
        "--verify",
        action="store_true",
        help="re-simulate the canonical dataset and say whether this machine reproduces it",
    )
    parser.add_argument(
        "--dataset", default="paper_icorr2017", help="dataset to --verify (default paper_icorr2017)"
    )


def _verify(name: str) -> int:
    from bento_gym.dataset import load_dataset, verify

    dataset = load_dataset(name)
    print(
        f"dataset {dataset.name} version {dataset.version} (checksum {dataset.checksum[:16]}, "
        f"model {dataset.model_version}): re-simulating {len(dataset.streams)} streams"
    )
    failed = 0
    for stream in dataset.streams:  # one at a time, so each line prints when it is known
        [result] = verify(name, seeds=[stream.seed])
        what = f"stream seed {result.seed} ({result.trials} trials)"
        if result.reproduced:
            print(f"{what}: reproduced bit for bit")
        else:
            failed += 1
            print(f"{what}: DIFFERS, first at {result.difference}")
    print("this machine reproduces the dataset" if not failed else f"{failed} stream(s) differ")
    return 1 if failed else 0


def main(args: argparse.Namespace) -> int:
    """Simulate the streams and print one line per file (or verify the canonical dataset)."""
    if args.verify:
        return _verify(args.dataset)
    if args.out is None:
        raise ValueError("--out is required (unless --verify)")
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
