"""``bento-gym run CONFIG --out DIR``: run a config's grid, then draw its figures and tables.

Local runs spread over the cores (``--jobs``); ``--backend dask --scheduler ADDR`` runs the
same tasks on a running Dask cluster. Running the same command again resumes: finished runs
are skipped. See :mod:`bento_gym.experiment.runner` for the layout of ``DIR``.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["configure", "main"]


def configure(parser: argparse.ArgumentParser) -> None:
    """Add this subcommand's arguments to ``parser``."""
    parser.add_argument("config", help="experiment config (TOML), e.g. configs/quickstart.toml")
    parser.add_argument("--out", required=True, help="results directory (reuse it to resume)")
    parser.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    parser.add_argument(
        "--backend",
        choices=("local", "dask"),
        default="local",
        help="where the runs execute: local processes (default) or a Dask cluster (--scheduler)",
    )
    parser.add_argument("--scheduler", default=None, help="Dask scheduler, tcp://HOST:PORT")
    parser.add_argument(
        "--streams-dir", default=None, help="cache of simulated streams (default: OUT/streams)"
    )
    parser.add_argument(
        "--memory-gib",
        type=float,
        default=None,
        help="refuse runs estimated to need more (default: half the machine's RAM)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip figures and tables")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    """Load and check the config, run its grid into ``--out``, draw the figures."""
    from bento_gym.experiment import load_config, run_experiment

    config = load_config(args.config)
    results = run_experiment(
        config,
        args.out,
        jobs=args.jobs,
        backend=args.backend,
        scheduler=args.scheduler,
        progress=not args.quiet,
        streams_dir=args.streams_dir,
        memory_gib=args.memory_gib,
    )
    runs = results["run_id"].nunique()
    each = f" of {len(results) // runs} GVFs each" if "gvf" in results.columns else ""
    failed = int(results["failed"].sum())
    diverged = int(results["diverged"].sum())
    print(f"{runs} runs{each} ({diverged} diverged, {failed} failed) -> {args.out}")
    if not args.no_figures:
        from bento_gym.experiment import draw_all

        for path in draw_all(args.out, title=config.experiment.name):
            print(f"wrote {path}", file=sys.stderr if args.quiet else sys.stdout)
    return 0
