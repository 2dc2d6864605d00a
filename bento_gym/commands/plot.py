"""``bento-gym plot DIR``: redraw the figures and tables of a finished run from its results."""

from __future__ import annotations

import argparse

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("dir", help="results directory of `bento-gym run` (with results.parquet)")
    parser.add_argument("--title", default=None, help="figure title (default: the directory name)")


def main(args: argparse.Namespace) -> int:
    """Draw Fig. 4, the prediction trace, Table I and the best-configuration table."""
    from bento_gym.experiment import draw_all

    for path in draw_all(args.dir, title=args.title):
        print(f"wrote {path}")
    return 0
