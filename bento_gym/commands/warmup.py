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
    """Load the configs, then compile every unit of kernels their runs use."""
    from bento_gym.experiment import expand, load_config
    from bento_gym.experiment.warmup import COMPILING_MESSAGE, cold_units, warmup

    paths = args.configs or sorted(str(p) for p in Path("configs").glob("*.toml"))
    if not paths:
        raise ValueError("configs: none given and no configs/*.toml here; name a config file")
    configs = [load_config(p) for p in paths]
    cold = cold_units(s for config in configs for s in expand(config))
    print(COMPILING_MESSAGE if cold else "kernels cached; loading each unit")
    start = time.perf_counter()
    units = warmup(configs)
    print(f"{units} units of kernels ready for {len(paths)} configs "
          f"({len(cold)} compiled) in {time.perf_counter() - start:.1f} s")  # fmt: skip
    return 0
