"""``bento-gym plot DIR``: redraw the figures and tables of a finished run from its results."""

from __future__ import annotations

import argparse

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("dir", help="results directory of `bento-gym run` (with results.parquet)")
    parser.add_argument("--title", default=None, help="figure title (default: the directory name)")
    parser.add_argument(
        "--x",
        choices=("features", "touched"),
        default="features",
        help="Fig. 4's x axis: the number of features (default) or the distinct features "
        "touched in the stream",
    )
    parser.add_argument(
        "--mae",
        choices=("raw", "normalised"),
        default="raw",
        help="Fig. 4's error: MAE in the return's units (default) or divided by the range of "
        "the realised return",
    )
    parser.add_argument(
        "--by",
        choices=("coder", "dims"),
        default="coder",
        help="Fig. 4's layout: one pair of panels with every dimension (default) or one pair "
        "per dimension",
    )


def main(args: argparse.Namespace) -> int:
    """Draw Fig. 4, the prediction trace, Table I, the best configurations and the verdicts."""
    from bento_gym.experiment import draw_all

    x = {"features": "n_features", "touched": "features_touched"}[args.x]
    metric = {"raw": "mae", "normalised": "mae_normalised"}[args.mae]
    for path in draw_all(args.dir, title=args.title, x=x, metric=metric, by=args.by):
        print(f"wrote {path}")
    return 0
