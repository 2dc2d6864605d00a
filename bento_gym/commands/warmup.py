"""``bento-gym warmup [CONFIG ...]``: compile every kernel the configs use, ahead of a sweep.

numba caches the compiled kernels on disk, so later runs (in any process) start at once; see
:mod:`bento_gym.experiment.warmup`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument(
        "configs",
        nargs="*",
        help="experiment configs (TOML) whose kernels to compile (default: configs/*.toml)",
    )


def main(args: argparse.Namespace) -> int:
    """Load the configs, then run one run of each kind of each on a short stream."""
    from bento_gym.experiment import load_config
    from bento_gym.experiment.warmup import COMPILING_MESSAGE, kernels_cached, warmup

    paths = args.configs or sorted(str(p) for p in Path("configs").glob("*.toml"))
    if not paths:
        raise ValueError("configs: none given and no configs/*.toml here; name a config file")
    configs = [load_config(p) for p in paths]
    print(COMPILING_MESSAGE if not kernels_cached() else "kernels cached; checking each kind")
    start = time.perf_counter()
    kinds = warmup(configs)
    print(f"{kinds} kinds of run warmed up for {len(paths)} configs in "
          f"{time.perf_counter() - start:.1f} s")  # fmt: skip
    return 0
